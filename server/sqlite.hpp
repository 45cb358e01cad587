// A thin RAII layer over SQLite's C API: a connection, cached prepared statements (SQL text
// is never built from values: every value is bound) and BEGIN IMMEDIATE transactions.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace server::sqlite {

class Error : public std::runtime_error {
 public:
  Error(const std::string& what, int code) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

// Bytes bound as a BLOB (serialized messages); every other string binds as TEXT, so that it
// compares equal to SQL text literals.
struct Blob {
  std::string_view bytes;
};

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds parameters 1..n in order; clears earlier bindings and resets the statement first.
  template <typename... Values>
  Statement& bind(const Values&... values) {
    reset();
    int index = 0;
    (bind_one(++index, values), ...);
    return *this;
  }
  bool step();   // true while a row is available
  void reset();  // ends a read early, releasing its snapshot
  void run();    // steps to completion, expecting no rows

  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  std::string text(int column) const;  // also reads blobs
  std::optional<double> optional_real(int column) const;

 private:
  void bind_one(int index, std::int64_t value);
  void bind_one(int index, int value) { bind_one(index, static_cast<std::int64_t>(value)); }
  void bind_one(int index, bool value) { bind_one(index, static_cast<std::int64_t>(value)); }
  void bind_one(int index, double value);
  void bind_one(int index, std::string_view value);
  void bind_one(int index, const std::string& value) { bind_one(index, std::string_view(value)); }
  void bind_one(int index, const char* value) { bind_one(index, std::string_view(value)); }
  void bind_one(int index, Blob value);
  void bind_one(int index, std::nullopt_t);
  template <typename T>
  void bind_one(int index, const std::optional<T>& value) {
    if (value) {
      bind_one(index, *value);
    } else {
      bind_one(index, std::nullopt);
    }
  }

  sqlite3* db_;
  sqlite3_stmt* statement_ = nullptr;
};

class Database {
 public:
  explicit Database(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void execute(const std::string& sql);        // one or more statements, no parameters, no rows
  Statement& prepare(const std::string& sql);  // cached: prepared once per connection
  std::int64_t last_insert_rowid() const;
  int changes() const;
  // False once a transaction has ended, including when SQLite rolled it back by itself after an
  // error (a full disk, an I/O error) rather than when asked to.
  bool in_transaction() const;
  // Resets every cached statement, so that none keeps a read snapshot past a transaction.
  void reset_statements();

 private:
  sqlite3* db_ = nullptr;
  std::map<std::string, std::unique_ptr<Statement>> statements_;
};

// BEGIN IMMEDIATE on construction (the write lock up front, so no read-then-write race and no
// deadlock between two writers); ROLLBACK unless commit() was called.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool open_ = true;
};

// PRAGMA integrity_check of a database file, opened read-only (nothing of a store is set up or
// migrated): "ok", SQLite's list of problems, or "cannot open". For checks from outside a
// running server: after a crash, in tests and benchmarks.
std::string integrity_check_file(const std::string& path);

}  // namespace server::sqlite
