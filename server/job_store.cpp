#include "job_store.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "sqlite.hpp"
#include "store_migrations.hpp"
#include "text/number_text.hpp"
#include "wire/enum_text.hpp"
#include "wire/rpc.hpp"
#include "wire/text_enums.hpp"

namespace server {
namespace {

using hopper::v1::Event;
using hopper::v1::Job;
using hopper::v1::Sweep;
namespace v1 = hopper::v1;

std::string deterministic_bytes(const google::protobuf::Message& message) {
  std::string bytes;
  google::protobuf::io::StringOutputStream stream(&bytes);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  coded.Trim();
  return bytes;
}

JobState state_from_name(const std::string& name) {
  for (JobState s : {v1::QUEUED, v1::RUNNING, v1::SUCCEEDED, v1::FAILED, v1::CANCELLED, v1::DEAD,
                     v1::HELD, v1::SKIPPED}) {
    if (name == job_state_name(s)) return s;
  }
  throw StoreError(StoreError::Code::internal, "unknown job state '" + name + "' in the database");
}

// The phase as the jobs' and checkpoints' columns keep it: its text, empty before the first step.
std::string phase_column(v1::Phase phase) {
  return phase == v1::PHASE_UNSPECIFIED ? std::string() : wire::enum_text(phase);
}
v1::Phase phase_of_column(const std::string& text) {
  return wire::enum_from_text<v1::Phase>(text).value_or(v1::PHASE_UNSPECIFIED);
}

// A SELECT list and its readers from one list of names: a reader asks for a column by its name
// (kJobColumns["jobs.state"]), found when the code compiles, so a list changed without its
// readers does not compile.
template <std::size_t N>
struct SelectList {
  std::array<std::string_view, N> names;
  consteval int operator[](std::string_view name) const {
    for (std::size_t i = 0; i < N; ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    throw "a column the SELECT list does not name";
  }
  std::string sql() const {
    std::string list;
    for (std::string_view name : names) list += (list.empty() ? "" : ", ") + std::string(name);
    return list;
  }
};

constexpr SelectList<15> kJobColumns{
    {"jobs.id", "jobs.sweep_id", "jobs.job_index", "jobs.parameters", "jobs.state", "jobs.attempts",
     "jobs.scene_hash", "jobs.worker", "jobs.last_error", "jobs.discharged_fraction", "jobs.phase",
     "jobs.created_at", "jobs.updated_at", "jobs.cancel_requested", "jobs.from_cache"}};

Job job_from_row(const sqlite::Statement& row) {
  constexpr const auto& c = kJobColumns;
  Job job;
  // The job's own values (parameters and scene values), stored as a Job holding only them.
  job.ParseFromString(row.text(c["jobs.parameters"]));
  job.set_job_id(row.integer(c["jobs.id"]));
  job.set_sweep_id(row.integer(c["jobs.sweep_id"]));
  job.set_index(static_cast<int>(row.integer(c["jobs.job_index"])));
  job.set_state(state_from_name(row.text(c["jobs.state"])));
  job.set_attempts(static_cast<int>(row.integer(c["jobs.attempts"])));
  job.set_scene_hash(row.text(c["jobs.scene_hash"]));
  job.set_worker(row.text(c["jobs.worker"]));
  job.set_last_error(row.text(c["jobs.last_error"]));
  job.set_discharged_fraction(row.real(c["jobs.discharged_fraction"]));
  job.set_phase(phase_of_column(row.text(c["jobs.phase"])));
  job.set_created_at(row.real(c["jobs.created_at"]));
  job.set_updated_at(row.real(c["jobs.updated_at"]));
  job.set_cancel_requested(row.integer(c["jobs.cancel_requested"]) != 0);
  job.set_from_cache(row.integer(c["jobs.from_cache"]) != 0);
  return job;
}

// What the store knows of the job a lease names.
struct LeasedJob {
  std::int64_t sweep_id = 0;
  int attempts = 0;
  bool cancel_requested = false;
  std::string worker;
  std::string scene_hash = {};
  std::string run_hash = {};
};

// A result a job can take without running: a run of its own scene (copied), or a run that
// differs from its scene only in the steady window (read over the job's window).
struct Reuse {
  std::int64_t source_job_id = 0;
  bool read_over_own_window = false;
};

// Before the file is opened: a store without the solver's and the fits' rules would fail only
// when a sweep first needed them.
const StoreOptions& require_rules(const StoreOptions& options) {
  if (!options.rules) throw std::invalid_argument("the job store needs its result rules");
  return options;
}

// SQLite opens a file it cannot write and fails only at the first write, with "unable to open
// database file"; the store needs to write the file and, beside it, its WAL and shared-memory
// files. Say which, up front.
const StoreOptions& require_writable_location(const StoreOptions& options) {
  const std::filesystem::path file(options.path);
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  const auto refuse = [&](const std::string& what) {
    throw std::runtime_error(options.path + ": " + what + " (" + std::strerror(errno) +
                             "); the job store writes the database and, beside it, its -wal and "
                             "-shm files");
  };
  if (::access(folder.c_str(), W_OK | X_OK) != 0) refuse("cannot write in " + folder.string());
  if (::access(file.c_str(), F_OK) == 0 && ::access(file.c_str(), W_OK) != 0) {
    refuse("the database file is not writable");
  }
  return options;
}

}  // namespace

int job_store_schema_version() {
  return static_cast<int>(store_migrations().size());
}

struct JobStore::Impl {
  StoreOptions options;
  sqlite::Database db;
  std::mutex mutex;
  std::vector<TransitionRecord> uncommitted;  // transitions of the open transaction (its group)

  // Group commit. SQLite has one writer and a commit costs a WAL fsync at full durability, so
  // calls that arrive while another holds the store share its transaction: each runs inside a
  // savepoint of the open transaction (a call that throws rolls back only its own work), and the
  // last of them, the one that finds nobody waiting behind it, commits for all. No call returns
  // before the commit that holds its work is durable; if that commit fails, every call of the
  // group fails with its error, and the transitions of the group are never announced.
  struct Group {
    bool ended = false;
    std::exception_ptr failure;  // of the group's commit, or of SQLite rolling it back
  };
  static constexpr int kMaxGroupCalls = 32;  // bounds the wait of the group's first call
  std::atomic<int> arriving{0};              // calls waiting for the store's lock
  std::shared_ptr<Group> open_group;         // null between transactions
  int open_group_calls = 0;
  std::condition_variable group_ended;

  // Runs one store method's work as one transaction, or as its part of a group's (above).
  template <class Work>
  auto transact(Work&& work) -> decltype(work()) {
    using Result = decltype(work());
    arriving.fetch_add(1);
    std::unique_lock lock(mutex);
    arriving.fetch_sub(1);
    if (!open_group) {
      db.execute("BEGIN IMMEDIATE");
      open_group = std::make_shared<Group>();
      open_group_calls = 0;
    }
    const std::shared_ptr<Group> group = open_group;
    ++open_group_calls;
    const std::size_t announced_before = uncommitted.size();
    std::exception_ptr own_failure;
    std::conditional_t<std::is_void_v<Result>, bool, std::optional<Result>> result{};
    try {
      db.execute("SAVEPOINT store_call");
      if constexpr (std::is_void_v<Result>) {
        work();
      } else {
        result.emplace(work());
      }
      db.reset_statements();
      db.execute("RELEASE store_call");
    } catch (...) {
      own_failure = std::current_exception();
      undo_call(group, announced_before, own_failure);
    }
    if (!group->ended && arriving.load() > 0 && open_group_calls < kMaxGroupCalls) {
      group_ended.wait(lock, [&] { return group->ended; });
    } else if (!group->ended) {
      commit_group(group);
    }
    if (own_failure) std::rethrow_exception(own_failure);
    if (group->failure) std::rethrow_exception(group->failure);
    if constexpr (!std::is_void_v<Result>) return std::move(*result);
  }

  // Rolls back one call's work; when that cannot be done alone (SQLite already rolled back the
  // whole transaction after a full disk or an I/O error), the group ends with the call's failure.
  void undo_call(const std::shared_ptr<Group>& group, std::size_t announced_before,
                 const std::exception_ptr& failure) {
    db.reset_statements();
    try {
      if (db.in_transaction()) {
        db.execute("ROLLBACK TO store_call");
        db.execute("RELEASE store_call");
        uncommitted.erase(uncommitted.begin() + static_cast<std::ptrdiff_t>(announced_before),
                          uncommitted.end());
        return;
      }
    } catch (const sqlite::Error&) {
      roll_back_group();
    }
    end_group(group, failure);
  }

  void commit_group(const std::shared_ptr<Group>& group) {
    std::exception_ptr failure;
    try {
      db.reset_statements();
      db.execute("COMMIT");
    } catch (const sqlite::Error&) {
      failure = std::current_exception();
      roll_back_group();
    }
    if (!failure && options.on_transition) {
      for (const TransitionRecord& record : uncommitted) options.on_transition(record);
    }
    end_group(group, failure);
  }

  void roll_back_group() {
    if (!db.in_transaction()) return;
    try {
      db.execute("ROLLBACK");
    } catch (const sqlite::Error&) {
      // The next BEGIN reports the connection's state; the calls of this group already fail.
    }
  }

  void end_group(const std::shared_ptr<Group>& group, std::exception_ptr failure) {
    uncommitted.clear();
    group->failure = std::move(failure);
    group->ended = true;
    open_group.reset();
    group_ended.notify_all();
  }

  explicit Impl(const StoreOptions& o) : options(o), db(o.path) {}

  void append_event(std::int64_t sweep_id, std::int64_t job_id, Event event, double now) {
    event.set_sweep_id(sweep_id);
    event.set_job_id(job_id);
    event.set_at(now);
    db.prepare("INSERT INTO events(sweep_id, job_id, payload) VALUES (?, ?, ?)")
        .bind(sweep_id, job_id, sqlite::Blob{event.SerializeAsString()})
        .run();
  }

  // The earliest job whose run, with this server's solver version, answers this scene: one of the
  // scene itself, or else one of the same run (`run_hash`) that kept its discharge events.
  std::optional<Reuse> reusable_result(const std::string& scene_hash, const std::string& run_hash) {
    sqlite::Statement& same_scene = db.prepare(
        "SELECT job_id FROM results WHERE scene_hash = ? AND solver_version = ? "
        "AND job_id = source_job_id ORDER BY job_id LIMIT 1");
    same_scene.bind(scene_hash, options.solver_version);
    std::optional<Reuse> reuse;
    if (same_scene.step()) reuse = Reuse{same_scene.integer(0), false};
    same_scene.reset();
    if (reuse) return reuse;
    sqlite::Statement& same_run = db.prepare(
        "SELECT job_id FROM results WHERE run_hash = ? AND solver_version = ? "
        "AND job_id = source_job_id AND discharge_events IS NOT NULL ORDER BY job_id LIMIT 1");
    same_run.bind(run_hash, options.solver_version);
    if (same_run.step()) reuse = Reuse{same_run.integer(0), true};
    same_run.reset();
    return reuse;
  }
  bool has_table(const char* name) {
    sqlite::Statement& tables =
        db.prepare("SELECT COUNT(*) FROM sqlite_schema WHERE type = 'table' AND name = ?");
    tables.bind(std::string(name));
    tables.step();
    const bool found = tables.integer(0) != 0;
    tables.reset();
    return found;
  }
  // Rewrites a blob column row by row, for the migrations' data steps, a batch at a time so that
  // a large file is not held in memory: `select` reads rows whose key (its first column) is above
  // its one parameter, in key order, at most kBatch of them; `convert` gives a row's new bytes, or
  // nothing to leave it; `update` binds the bytes, then the key.
  template <class Convert>
  void rewrite_rows(const char* select, const char* update, Convert convert) {
    static constexpr int kBatch = 1000;
    std::int64_t after = std::numeric_limits<std::int64_t>::min();
    for (int read = kBatch; read == kBatch;) {
      std::vector<std::pair<std::int64_t, std::string>> rewritten;
      sqlite::Statement& rows =
          db.prepare(std::string(select) + " LIMIT " + std::to_string(kBatch));
      rows.bind(after);
      for (read = 0; rows.step(); ++read) {
        after = rows.integer(0);
        if (std::optional<std::string> bytes = convert(rows)) {
          rewritten.emplace_back(after, std::move(*bytes));
        }
      }
      rows.reset();
      for (const auto& [key, bytes] : rewritten) {
        db.prepare(update).bind(sqlite::Blob{bytes}, key).run();
      }
    }
  }

  // Gives the jobs stored before schema 10 their scene values (SceneValues), from their stored
  // scenes, and drops migration 9 -> 10's marker. A scene that no longer parses leaves its job
  // without them: the fits then name the job instead of guessing its values.
  void fill_scene_values() {
    if (!has_table("scene_values_missing")) return;
    rewrite_rows("SELECT id, parameters, scene FROM jobs WHERE id > ? ORDER BY id",
                 "UPDATE jobs SET parameters = ? WHERE id = ?",
                 [&](const sqlite::Statement& row) -> std::optional<std::string> {
                   v1::Scene scene;
                   scene.ParseFromString(row.text(2));
                   const std::optional<v1::SceneValues> values = options.rules->scene_values(scene);
                   if (!values) return std::nullopt;
                   Job own_values;
                   own_values.ParseFromString(row.text(1));
                   *own_values.mutable_values() = *values;
                   return own_values.SerializeAsString();
                 });
    db.execute("DROP TABLE scene_values_missing");
  }

  // Rewrites the summaries and events schema 10 stored with text where the enums now stand
  // (wire/text_enums.hpp), and drops migration 10 -> 11's marker.
  void convert_text_enums() {
    if (!has_table("enums_as_text")) return;
    rewrite_rows("SELECT job_id, summary FROM results WHERE job_id > ? ORDER BY job_id",
                 "UPDATE results SET summary = ? WHERE job_id = ?",
                 [](const sqlite::Statement& row) -> std::optional<std::string> {
                   v1::RunSummary summary;
                   summary.ParseFromString(row.text(1));
                   if (!wire::upgrade_text_enums(summary)) return std::nullopt;
                   return deterministic_bytes(summary);
                 });
    rewrite_rows(
        "SELECT cursor, payload FROM events WHERE cursor > ? ORDER BY cursor",
        "UPDATE events SET payload = ? WHERE cursor = ?",
        [](const sqlite::Statement& row) -> std::optional<std::string> {
          v1::Event event;
          event.ParseFromString(row.text(1));
          const bool upgraded =
              (event.has_sample() && wire::upgrade_text_enums(*event.mutable_sample())) ||
              (event.has_checkpoint() && event.checkpoint().has_checkpoint() &&
               wire::upgrade_text_enums(*event.mutable_checkpoint()->mutable_checkpoint()));
          if (!upgraded) return std::nullopt;
          return event.SerializeAsString();
        });
    db.execute("DROP TABLE enums_as_text");
  }

  // The source's run read over the job's own steady window: the source's summary with the rate
  // read again from the stored discharge events, under the job's scene hash.
  void read_result(std::int64_t job_id, std::int64_t source_job_id) {
    sqlite::Statement& job = db.prepare("SELECT scene FROM jobs WHERE id = ?");
    job.bind(job_id);
    job.step();
    v1::Scene scene;
    scene.ParseFromString(job.text(0));
    job.reset();
    sqlite::Statement& source =
        db.prepare("SELECT summary, discharge_events FROM results WHERE job_id = ?");
    source.bind(source_job_id);
    source.step();
    v1::RunSummary source_summary;
    v1::DischargeEvents events;
    source_summary.ParseFromString(source.text(0));
    events.ParseFromString(source.text(1));
    source.reset();
    const std::optional<v1::RunSummary> summary =
        options.rules->read_over_window(scene, std::move(source_summary), events);
    if (!summary) {
      throw StoreError(StoreError::Code::internal,
                       "the stored scene of job " + std::to_string(job_id) + " no longer parses");
    }
    db.prepare(
          "INSERT INTO results(job_id, source_job_id, scene_hash, run_hash, solver_version, "
          "worker_host, attempt, started_at, finished_at, summary) SELECT ?, source_job_id, "
          "(SELECT scene_hash FROM jobs WHERE id = ?), run_hash, solver_version, worker_host, "
          "attempt, started_at, finished_at, ? FROM results WHERE job_id = ?")
        .bind(job_id, job_id, sqlite::Blob{deterministic_bytes(*summary)}, source_job_id)
        .run();
  }
  void copy_result(std::int64_t job_id, std::int64_t source_job_id) {
    db.prepare(
          "INSERT INTO results(job_id, source_job_id, scene_hash, run_hash, solver_version, "
          "worker_host, attempt, started_at, finished_at, summary) SELECT ?, source_job_id, "
          "scene_hash, run_hash, solver_version, worker_host, attempt, started_at, finished_at, "
          "summary FROM results WHERE job_id = ?")
        .bind(job_id, source_job_id)
        .run();
  }
  // The job (new or queued) takes its result from the run of `reuse.source_job_id`.
  void take_result(std::int64_t job_id, const Reuse& reuse) {
    if (reuse.read_over_own_window) {
      read_result(job_id, reuse.source_job_id);
    } else {
      copy_result(job_id, reuse.source_job_id);
    }
  }
  static std::string reused_result_note(const Reuse& reuse) {
    const std::string source = std::to_string(reuse.source_job_id);
    return reuse.read_over_own_window
               ? "read the run of job " + source + " over this scene's steady window"
               : "reused the result of job " + source;
  }
  // A queued job takes the result of another job's run.
  void settle_from_result(std::int64_t job_id, std::int64_t sweep_id, int attempts,
                          const Reuse& reuse, double now) {
    take_result(job_id, reuse);
    db.prepare("UPDATE jobs SET from_cache = 1 WHERE id = ?").bind(job_id).run();
    move({.job_id = job_id,
          .sweep_id = sweep_id,
          .from = v1::QUEUED,
          .to = v1::SUCCEEDED,
          .attempt = attempts,
          .note = reused_result_note(reuse)},
         now);
  }

  // The one place a job changes state (the trigger checks the transition), with its event. A
  // running job holds a lease (lease_id, expires_at); every other state holds none.
  struct NewLease {
    std::string id;
    double expires_at;
  };
  struct Move {
    std::int64_t job_id = 0;
    std::int64_t sweep_id = 0;
    JobState from = v1::JOB_STATE_UNSPECIFIED;
    JobState to = v1::JOB_STATE_UNSPECIFIED;
    int attempt = 0;
    std::string worker = {};
    std::string error = {};  // why, kept as the job's last_error too
    std::string note = {};   // said by the event alone (a reuse; a held seed released or skipped)
    std::optional<NewLease> lease = std::nullopt;  // granted by a move to running
  };
  void move(const Move& m, double now) {
    sqlite::Statement& update = db.prepare(
        "UPDATE jobs SET state = ?, last_error = CASE WHEN ? = '' THEN last_error ELSE ? END, "
        "lease_id = ?, lease_expires_at = ?, updated_at = ? WHERE id = ? AND state = ?");
    if (m.lease) {
      update.bind(job_state_name(m.to), m.error, m.error, m.lease->id, m.lease->expires_at, now,
                  m.job_id, job_state_name(m.from));
    } else {
      update.bind(job_state_name(m.to), m.error, m.error, std::nullopt, std::nullopt, now, m.job_id,
                  job_state_name(m.from));
    }
    update.run();
    if (db.changes() != 1) {
      throw StoreError(StoreError::Code::internal,
                       "job " + std::to_string(m.job_id) + " was not " + job_state_name(m.from));
    }
    const std::string& said = m.error.empty() ? m.note : m.error;
    Event event;
    auto* transition = event.mutable_transition();
    transition->set_from(m.from);
    transition->set_to(m.to);
    transition->set_attempt(m.attempt);
    transition->set_worker(m.worker);
    transition->set_error(said);
    append_event(m.sweep_id, m.job_id, std::move(event), now);
    uncommitted.push_back({m.job_id, m.sweep_id, m.from, m.to, m.attempt, m.worker, said});
    if (is_terminal(m.to)) {
      db.prepare("DELETE FROM checkpoints WHERE job_id = ?").bind(m.job_id).run();
      if (m.from != v1::HELD) judge_replicates_after(m.job_id, m.sweep_id, now);
    }
  }

  // A leased job's attempt ends: the job moves from running to `to`, and its lease goes.
  void end_lease(std::int64_t job_id, const LeasedJob& job, JobState to, const std::string& error,
                 double now) {
    move({.job_id = job_id,
          .sweep_id = job.sweep_id,
          .from = v1::RUNNING,
          .to = to,
          .attempt = job.attempts,
          .worker = job.worker,
          .error = error},
         now);
  }

  // Replicates by precision. A point is judged when none of its seeds is queued or running any
  // more: after the transition that ended its last one, in the same transaction, so that a
  // point's seeds are released or skipped exactly once, whatever crashes. Judging can end more
  // seeds (a released seed that takes an earlier result); their points wait in this list, so
  // that judging never nests.
  struct PointToJudge {
    std::int64_t sweep_id;
    int point;
    std::int64_t ended_job_id;
  };
  std::vector<PointToJudge> points_to_judge;
  bool judging = false;

  void judge_replicates_after(std::int64_t job_id, std::int64_t sweep_id, double now) {
    sqlite::Statement& row = db.prepare("SELECT replicate_point FROM jobs WHERE id = ?");
    row.bind(job_id);
    row.step();
    const bool replicate = !row.is_null(0);
    const auto point = static_cast<int>(row.integer(0));
    row.reset();
    if (replicate) judge_points({{sweep_id, point, job_id}}, now);
  }

  void judge_points(std::vector<PointToJudge> points, double now) {
    points_to_judge.insert(points_to_judge.end(), points.begin(), points.end());
    if (judging) return;
    judging = true;
    try {
      while (!points_to_judge.empty()) {
        const PointToJudge next = points_to_judge.back();
        points_to_judge.pop_back();
        judge_point(next, now);
      }
    } catch (...) {
      points_to_judge.clear();
      judging = false;
      throw;
    }
    judging = false;
  }

  void judge_point(const PointToJudge& at, double now) {
    sqlite::Statement& judged = db.prepare(
        "SELECT p.outcome, s.cancel_requested, s.spec FROM replicate_points p "
        "JOIN sweeps s ON s.id = p.sweep_id WHERE p.sweep_id = ? AND p.point = ?");
    judged.bind(at.sweep_id, at.point);
    judged.step();
    const v1::ReplicatesOutcome judged_outcome = replicates_outcome_of(judged.text(0));
    const bool cancelled = judged.integer(1) != 0;
    v1::SweepSpec spec;
    spec.ParseFromString(judged.text(2));
    judged.reset();
    // A point that was decided by its rule has no seed left to end; a stopped one (its sweep
    // cancelled) can, a seed that was running then: its figures are brought up to date below,
    // its outcome not.
    const bool stopped =
        judged_outcome == v1::STOPPED || (cancelled && judged_outcome == v1::PENDING);
    if (judged_outcome != v1::PENDING && !stopped) return;

    struct Held {
      std::int64_t id;
      std::string scene_hash, run_hash;
      bool forced;
    };
    std::vector<Held> held;
    std::vector<double> rates;
    int ended = 0;
    sqlite::Statement& seeds = db.prepare(
        "SELECT jobs.state, jobs.id, jobs.scene_hash, jobs.run_hash, jobs.forced, r.summary "
        "FROM jobs LEFT JOIN results r ON r.job_id = jobs.id "
        "WHERE jobs.sweep_id = ? AND jobs.replicate_point = ? ORDER BY jobs.job_index");
    seeds.bind(at.sweep_id, at.point);
    bool open = false;
    while (seeds.step()) {
      const JobState state = state_from_name(seeds.text(0));
      if (state == v1::HELD) {
        held.push_back({seeds.integer(1), seeds.text(2), seeds.text(3), seeds.integer(4) != 0});
      } else if (!is_terminal(state)) {
        open = true;
      } else if (state != v1::SKIPPED) {
        ++ended;
        if (state == v1::SUCCEEDED) {
          v1::RunSummary summary;
          summary.ParseFromString(seeds.text(5));
          // The fits leave jammed runs out by default (fit.proto); so does the interval.
          if (summary.status() == v1::RUN_STATUS_COMPLETED && summary.has_discharge_rate_kg_s()) {
            rates.push_back(summary.discharge_rate_kg_s());
          }
        }
      }
    }
    seeds.reset();
    if (open) return;

    const v1::Replicates& asked = spec.replicates();
    const ReplicatesReview review = options.rules->review_replicates(rates, ended, asked);
    v1::ReplicatesOutcome outcome = stopped ? v1::STOPPED : review.outcome;
    if (outcome == v1::PENDING && held.empty()) outcome = v1::MAX_REACHED;
    db.prepare(
          "UPDATE replicate_points SET outcome = ?, seeds_ended = ?, rates = ?, mean_rate_kg_s = "
          "?, relative_ci95 = ? WHERE sweep_id = ? AND point = ?")
        .bind(wire::replicates_outcome_name(outcome), ended, static_cast<int>(rates.size()),
              review.mean_rate_kg_s, review.relative_ci95, at.sweep_id, at.point)
        .run();
    if (stopped) return;
    const auto released =
        outcome == v1::PENDING
            ? std::min<std::size_t>(held.size(), static_cast<std::size_t>(review.more_runs))
            : 0;
    const v1::ReplicatePoint judged_point = replicate_point(at.sweep_id, at.point);
    Event event;
    v1::ReplicatesDecision* decision = event.mutable_replicates();
    *decision->mutable_point() = judged_point;
    decision->set_seeds_added(static_cast<int>(released));
    decision->set_target_relative_ci95(asked.until_relative_ci95());
    append_event(at.sweep_id, at.ended_job_id, std::move(event), now);

    const std::string why = replicates_note(judged_point, asked.until_relative_ci95());
    for (std::size_t i = 0; i < held.size(); ++i) {
      if (i < released) {
        move({.job_id = held[i].id,
              .sweep_id = at.sweep_id,
              .from = v1::HELD,
              .to = v1::QUEUED,
              .note = "needed: " + why},
             now);
      } else if (outcome != v1::PENDING) {
        move({.job_id = held[i].id,
              .sweep_id = at.sweep_id,
              .from = v1::HELD,
              .to = v1::SKIPPED,
              .note = "not needed: " + why},
             now);
      }
    }
    // A released seed whose scene already ran elsewhere takes that result now, as a queued job
    // would at its lease; its point is then judged again (above).
    for (std::size_t i = 0; i < released; ++i) {
      if (held[i].forced) continue;
      if (const auto reuse = reusable_result(held[i].scene_hash, held[i].run_hash)) {
        settle_from_result(held[i].id, at.sweep_id, 0, *reuse, now);
      }
    }
  }

  static v1::ReplicatesOutcome replicates_outcome_of(const std::string& name) {
    for (v1::ReplicatesOutcome o :
         {v1::PENDING, v1::REACHED, v1::MAX_REACHED, v1::STOPPED, v1::NO_RATE}) {
      if (name == wire::replicates_outcome_name(o)) return o;
    }
    throw StoreError(StoreError::Code::internal,
                     "unknown replicates outcome '" + name + "' in the database");
  }
  static std::string replicates_note(const v1::ReplicatePoint& point, double target) {
    std::string note = std::to_string(point.seeds_ended()) + " seeds ended, " +
                       std::to_string(point.rates()) + " with a rate";
    if (point.has_relative_ci95()) {
      note += "; the 95% interval of the mean is +-" +
              text::significant(100 * point.relative_ci95(), 3) + "%";
    }
    return note + " (target +-" + text::significant(100 * target, 3) + "%)";
  }

  v1::ReplicatePoint replicate_point(std::int64_t sweep_id, int point) {
    sqlite::Statement& row =
        db.prepare(std::string(kReplicatePointColumns) + "WHERE sweep_id = ? AND point = ?");
    row.bind(sweep_id, point);
    row.step();
    v1::ReplicatePoint p = replicate_point_from_row(row);
    row.reset();
    return p;
  }
  // The columns replicate_point_from_row reads, in its order.
  static constexpr const char* kReplicatePointColumns =
      "SELECT point, parameters, outcome, seeds_ended, rates, mean_rate_kg_s, relative_ci95 "
      "FROM replicate_points ";
  static v1::ReplicatePoint replicate_point_from_row(const sqlite::Statement& row) {
    v1::ReplicatePoint p;
    Job parameters;
    parameters.ParseFromString(row.text(1));
    p.set_point(static_cast<int>(row.integer(0)));
    *p.mutable_parameters() = parameters.parameters();
    p.set_outcome(replicates_outcome_of(row.text(2)));
    p.set_seeds_ended(static_cast<int>(row.integer(3)));
    p.set_rates(static_cast<int>(row.integer(4)));
    if (const auto mean = row.optional_real(5)) p.set_mean_rate_kg_s(*mean);
    if (const auto width = row.optional_real(6)) p.set_relative_ci95(*width);
    return p;
  }
  std::vector<v1::ReplicatePoint> replicate_points(std::int64_t sweep_id) {
    std::vector<v1::ReplicatePoint> points;
    sqlite::Statement& rows =
        db.prepare(std::string(kReplicatePointColumns) + "WHERE sweep_id = ? ORDER BY point");
    rows.bind(sweep_id);
    while (rows.step()) points.push_back(replicate_point_from_row(rows));
    return points;
  }

  std::optional<v1::CheckpointInfo> checkpoint_info(std::int64_t job_id) {
    sqlite::Statement& row = db.prepare(
        "SELECT length(state), phase, time_s, step, attempt FROM checkpoints WHERE job_id = ?");
    row.bind(job_id);
    std::optional<v1::CheckpointInfo> info;
    if (row.step()) {
      info.emplace();
      info->set_size_bytes(row.integer(0));
      info->set_phase(phase_of_column(row.text(1)));
      info->set_time_s(row.real(2));
      info->set_step(row.integer(3));
      info->set_attempt(static_cast<int>(row.integer(4)));
    }
    row.reset();
    return info;
  }
  void append_checkpoint_event(const LeasedJob& job, std::int64_t job_id,
                               v1::CheckpointEvent::Kind kind, const v1::CheckpointInfo& info,
                               const std::string& refusal, double now) {
    Event event;
    v1::CheckpointEvent* checkpoint = event.mutable_checkpoint();
    checkpoint->set_kind(kind);
    *checkpoint->mutable_checkpoint() = info;
    checkpoint->set_attempt(job.attempts);
    checkpoint->set_refusal(refusal);
    append_event(job.sweep_id, job_id, std::move(event), now);
  }

  // The job a lease names, if the lease is its current one.
  LeasedJob check_lease(const v1::Lease& lease) {
    sqlite::Statement& row = db.prepare(
        "SELECT sweep_id, state, lease_id, attempts, cancel_requested, worker, scene_hash, "
        "run_hash FROM jobs WHERE id = ?");
    row.bind(lease.job_id());
    if (!row.step()) {
      throw StoreError(StoreError::Code::not_found, "no job " + std::to_string(lease.job_id()));
    }
    const JobState state = state_from_name(row.text(1));
    if (state != v1::RUNNING || row.text(2) != lease.lease_id()) {
      throw StoreError(StoreError::Code::failed_precondition,
                       "lease " + lease.lease_id() + " is not the current lease of job " +
                           std::to_string(lease.job_id()) + " (the job is " +
                           job_state_name(state) +
                           (state == v1::RUNNING ? " under another lease)" : ")"));
    }
    LeasedJob job{row.integer(0),      static_cast<int>(row.integer(3)),
                  row.integer(4) != 0, row.text(5),
                  row.text(6),         row.text(7)};
    row.reset();
    return job;
  }

  int expire(double now) {
    std::vector<std::pair<std::int64_t, LeasedJob>> expired;  // job id, what its lease held
    sqlite::Statement& rows = db.prepare(
        "SELECT id, sweep_id, attempts, cancel_requested, worker FROM jobs "
        "WHERE state = 'running' AND lease_expires_at < ?");
    rows.bind(now);
    while (rows.step()) {
      expired.emplace_back(rows.integer(0), LeasedJob{.sweep_id = rows.integer(1),
                                                      .attempts = static_cast<int>(rows.integer(2)),
                                                      .cancel_requested = rows.integer(3) != 0,
                                                      .worker = rows.text(4)});
    }
    for (const auto& [job_id, job] : expired) {
      JobState to = v1::QUEUED;
      if (job.cancel_requested) {
        to = v1::CANCELLED;
      } else if (job.attempts >= options.max_attempts) {
        to = v1::DEAD;
      }
      end_lease(job_id, job, to,
                "the lease of worker " + job.worker + " expired (attempt " +
                    std::to_string(job.attempts) + ")",
                now);
    }
    return static_cast<int>(expired.size());
  }

  Sweep sweep(std::int64_t sweep_id) {
    sqlite::Statement& row = db.prepare(
        "SELECT name, request_id, created_at, job_count, cancel_requested, spec FROM sweeps "
        "WHERE id = ?");
    row.bind(sweep_id);
    if (!row.step()) {
      throw StoreError(StoreError::Code::not_found, "no sweep " + std::to_string(sweep_id));
    }
    Sweep s;
    s.set_sweep_id(sweep_id);
    s.set_name(row.text(0));
    s.set_request_id(row.text(1));
    s.set_created_at(row.real(2));
    s.set_jobs(static_cast<int>(row.integer(3)));
    s.set_cancel_requested(row.integer(4) != 0);
    s.mutable_spec()->ParseFromString(row.text(5));
    row.reset();
    sqlite::Statement& counts =
        db.prepare("SELECT state, COUNT(*) FROM jobs WHERE sweep_id = ? GROUP BY state");
    counts.bind(sweep_id);
    int terminal = 0;
    std::map<int, int> by_state;
    while (counts.step()) {
      const JobState state = state_from_name(counts.text(0));
      by_state[state] = static_cast<int>(counts.integer(1));
      if (is_terminal(state)) terminal += static_cast<int>(counts.integer(1));
    }
    for (const auto& [state, jobs] : by_state) {
      auto* count = s.add_counts();
      count->set_state(static_cast<JobState>(state));
      count->set_jobs(jobs);
    }
    s.set_finished(terminal == s.jobs());
    for (v1::ReplicatePoint& point : replicate_points(sweep_id)) {
      *s.add_replicate_points() = std::move(point);
    }
    return s;
  }

  // The events of one sweep or one job (`column`: sweep_id or job_id, each indexed with the
  // cursor) after the cursor, oldest first, at most `limit`.
  std::vector<Event> events(const char* column, std::int64_t id, std::int64_t after_cursor,
                            int limit) {
    std::vector<Event> found;
    sqlite::Statement& rows = db.prepare(std::string("SELECT cursor, payload FROM events WHERE ") +
                                         column + " = ? AND cursor > ? ORDER BY cursor LIMIT ?");
    rows.bind(id, after_cursor, limit);
    while (rows.step()) {
      Event event;
      event.ParseFromString(rows.text(1));
      event.set_cursor(rows.integer(0));
      found.push_back(std::move(event));
    }
    return found;
  }

  Job job(std::int64_t job_id) {
    sqlite::Statement& row = db.prepare("SELECT " + kJobColumns.sql() + " FROM jobs WHERE id = ?");
    row.bind(job_id);
    if (!row.step()) {
      throw StoreError(StoreError::Code::not_found, "no job " + std::to_string(job_id));
    }
    Job j = job_from_row(row);
    row.reset();
    return j;
  }

  void cancel_queued_or_flag(std::int64_t job_id, std::int64_t sweep_id, JobState state,
                             int attempts, double now) {
    if (state == v1::QUEUED || state == v1::HELD) {
      move({.job_id = job_id,
            .sweep_id = sweep_id,
            .from = state,
            .to = v1::CANCELLED,
            .attempt = attempts,
            .error = "cancelled by a client"},
           now);
    } else if (state == v1::RUNNING) {
      db.prepare("UPDATE jobs SET cancel_requested = 1, updated_at = ? WHERE id = ?")
          .bind(now, job_id)
          .run();
    }
  }
};

JobStore::JobStore(const StoreOptions& options)
    : impl_(std::make_unique<Impl>(require_rules(require_writable_location(options)))) {
  auto& db = impl_->db;
  db.execute("PRAGMA busy_timeout = " + std::to_string(options.busy_timeout_ms));
  const std::vector<std::string>& all = store_migrations();
  // Checked before anything is written, so that a refused file is left exactly as it was (the
  // journal mode below is stored in the file).
  const auto check_version = [&] {
    sqlite::Statement& version_row = db.prepare("PRAGMA user_version");
    version_row.bind();
    version_row.step();
    const auto version = static_cast<std::size_t>(version_row.integer(0));
    version_row.reset();
    if (version > all.size()) {
      throw std::runtime_error(options.path + " has schema version " + std::to_string(version) +
                               ", newer than this hopper-server's " + std::to_string(all.size()) +
                               "; run a newer hopper-server");
    }
    if (version == 0) {
      sqlite::Statement& tables = db.prepare("SELECT COUNT(*) FROM sqlite_schema");
      tables.bind();
      tables.step();
      const bool empty = tables.integer(0) == 0;
      tables.reset();
      if (!empty) {
        throw std::runtime_error(options.path +
                                 " is an SQLite database, but not a hopper job store");
      }
    }
    return version;
  };
  check_version();
  db.execute("PRAGMA journal_mode = WAL");
  db.execute(options.durability == Durability::full ? "PRAGMA synchronous = FULL"
                                                    : "PRAGMA synchronous = NORMAL");
  db.execute("PRAGMA foreign_keys = ON");
  sqlite::Transaction transaction(db);
  const std::size_t version = check_version();  // again, under the write lock
  for (std::size_t v = version; v < all.size(); ++v) db.execute(all[v]);
  impl_->fill_scene_values();
  impl_->convert_text_enums();
  db.execute("PRAGMA user_version = " + std::to_string(all.size()));
  transaction.commit();
}

JobStore::~JobStore() = default;

const StoreOptions& JobStore::options() const {
  return impl_->options;
}

SubmitOutcome JobStore::submit_sweep(const std::string& request_id, const v1::SweepSpec& spec,
                                     const std::vector<wire::NewJob>& jobs, bool force,
                                     double now) {
  auto& db = impl_->db;
  const std::string spec_bytes = deterministic_bytes(spec);
  const std::string spec_hash = wire::sha256_hex(spec_bytes + (force ? "\1" : "\0"));
  return impl_->transact([&]() -> SubmitOutcome {
    sqlite::Statement& existing =
        db.prepare("SELECT id, spec_hash, job_count FROM sweeps WHERE request_id = ?");
    existing.bind(request_id);
    if (existing.step()) {
      if (existing.text(1) != spec_hash) {
        throw StoreError(StoreError::Code::already_exists,
                         "request id '" + request_id + "' was used for sweep " +
                             std::to_string(existing.integer(0)) + " with a different sweep");
      }
      SubmitOutcome outcome{existing.integer(0), static_cast<int>(existing.integer(2)), 0, true};
      existing.reset();
      sqlite::Statement& cached =
          db.prepare("SELECT COUNT(*) FROM jobs WHERE sweep_id = ? AND from_cache = 1");
      cached.bind(outcome.sweep_id);
      cached.step();
      outcome.from_cache = static_cast<int>(cached.integer(0));
      return outcome;
    }
    db.prepare(
          "INSERT INTO sweeps(request_id, spec_hash, name, spec, job_count, created_at) "
          "VALUES (?, ?, ?, ?, ?, ?)")
        .bind(request_id, spec_hash, spec.name(), sqlite::Blob{spec_bytes},
              static_cast<int>(jobs.size()), now)
        .run();
    SubmitOutcome outcome;
    outcome.sweep_id = db.last_insert_rowid();
    outcome.jobs = static_cast<int>(jobs.size());
    std::vector<Impl::PointToJudge> first_seeds;  // by point
    for (const wire::NewJob& expanded : jobs) {
      Job own_values;  // the parameters column: what job_from_row reads first
      for (const auto& [key, value] : expanded.parameters) {
        auto* p = own_values.add_parameters();
        p->set_key(key);
        p->set_value(value);
      }
      *own_values.mutable_values() = expanded.values;
      std::optional<Reuse> source;
      if (!force && !expanded.held) {
        source = impl_->reusable_result(expanded.scene_hash, expanded.run_hash);
      }
      const JobState state = source ? v1::SUCCEEDED : expanded.held ? v1::HELD : v1::QUEUED;
      db.prepare(
            "INSERT INTO jobs(sweep_id, job_index, parameters, scene, scene_hash, run_hash, state, "
            "from_cache, forced, replicate_point, created_at, updated_at) "
            "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
          .bind(outcome.sweep_id, expanded.index, sqlite::Blob{own_values.SerializeAsString()},
                sqlite::Blob{expanded.scene.SerializeAsString()}, expanded.scene_hash,
                expanded.run_hash, job_state_name(state), source.has_value(), force,
                expanded.replicate_point, now, now)
          .run();
      const std::int64_t job_id = db.last_insert_rowid();
      if (source) {
        impl_->take_result(job_id, *source);
        ++outcome.from_cache;
      }
      // Seeds vary slowest: the first `points` jobs are each point's first seed, and name the
      // point by their parameters but the seed (the first).
      if (expanded.replicate_point &&
          static_cast<std::size_t>(*expanded.replicate_point) == first_seeds.size()) {
        Job point_parameters;
        *point_parameters.mutable_parameters() = own_values.parameters();
        point_parameters.mutable_parameters()->erase(
            point_parameters.mutable_parameters()->begin());
        db.prepare(
              "INSERT INTO replicate_points(sweep_id, point, parameters, outcome) "
              "VALUES (?, ?, ?, 'pending')")
            .bind(outcome.sweep_id, *expanded.replicate_point,
                  sqlite::Blob{point_parameters.SerializeAsString()})
            .run();
        first_seeds.push_back({outcome.sweep_id, *expanded.replicate_point, job_id});
      }
      Event event;
      auto* transition = event.mutable_transition();
      transition->set_from(v1::JOB_STATE_UNSPECIFIED);
      transition->set_to(state);
      if (source) transition->set_error(Impl::reused_result_note(*source));
      impl_->append_event(outcome.sweep_id, job_id, std::move(event), now);
    }
    // A point whose first seeds all took earlier results is judged at once.
    impl_->judge_points(std::move(first_seeds), now);
    return outcome;
  });
}

Sweep JobStore::get_sweep(std::int64_t sweep_id) {
  return impl_->transact([&]() -> Sweep {
    Sweep s = impl_->sweep(sweep_id);
    return s;
  });
}

std::vector<Sweep> JobStore::list_sweeps(int limit) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> std::vector<Sweep> {
    std::vector<std::int64_t> ids;
    sqlite::Statement& rows = db.prepare("SELECT id FROM sweeps ORDER BY id DESC LIMIT ?");
    rows.bind(limit);
    while (rows.step()) ids.push_back(rows.integer(0));
    std::vector<Sweep> sweeps;
    for (std::int64_t id : ids) sweeps.push_back(impl_->sweep(id));
    return sweeps;
  });
}

std::vector<Job> JobStore::list_jobs(std::int64_t sweep_id) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> std::vector<Job> {
    impl_->sweep(sweep_id);  // not_found
    std::vector<Job> jobs;
    sqlite::Statement& rows = db.prepare("SELECT " + kJobColumns.sql() +
                                         " FROM jobs WHERE sweep_id = ? ORDER BY job_index");
    rows.bind(sweep_id);
    while (rows.step()) jobs.push_back(job_from_row(rows));
    return jobs;
  });
}

Job JobStore::get_job(std::int64_t job_id) {
  return impl_->transact([&]() -> Job {
    Job j = impl_->job(job_id);
    return j;
  });
}

namespace {

// A job joined with its result and its scene, as results() and job_result() read it.
// A job joined with its result and its scene, as results() and job_result() read it: the job's
// columns, then these.
constexpr SelectList<10> kResultColumns{
    {"r.source_job_id", "r.scene_hash", "r.solver_version", "r.worker_host", "r.attempt",
     "r.started_at", "r.finished_at", "r.summary", "r.job_id IS NOT NULL", "jobs.scene"}};
std::string job_result_select() {
  return "SELECT " + kJobColumns.sql() + ", " + kResultColumns.sql() +
         " FROM jobs LEFT JOIN results r ON r.job_id = jobs.id ";
}

v1::JobResult job_result_from_row(const sqlite::Statement& row) {
  constexpr int after = static_cast<int>(kJobColumns.names.size());
  constexpr const auto& c = kResultColumns;
  v1::JobResult entry;
  *entry.mutable_job() = job_from_row(row);
  entry.mutable_scene()->ParseFromString(row.text(after + c["jobs.scene"]));
  if (row.integer(after + c["r.job_id IS NOT NULL"]) != 0) {
    v1::Result* result = entry.mutable_result();
    result->set_job_id(entry.job().job_id());
    result->set_source_job_id(row.integer(after + c["r.source_job_id"]));
    result->set_scene_hash(row.text(after + c["r.scene_hash"]));
    result->set_solver_version(row.text(after + c["r.solver_version"]));
    result->set_worker_host(row.text(after + c["r.worker_host"]));
    result->set_attempt(static_cast<int>(row.integer(after + c["r.attempt"])));
    result->set_started_at(row.real(after + c["r.started_at"]));
    result->set_finished_at(row.real(after + c["r.finished_at"]));
    result->mutable_summary()->ParseFromString(row.text(after + c["r.summary"]));
  }
  return entry;
}

}  // namespace

std::vector<v1::JobResult> JobStore::results(std::int64_t sweep_id, int offset, int limit) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> std::vector<v1::JobResult> {
    impl_->sweep(sweep_id);  // not_found
    std::vector<v1::JobResult> out;
    sqlite::Statement& rows = db.prepare(
        job_result_select() + "WHERE jobs.sweep_id = ? ORDER BY job_index LIMIT ? OFFSET ?");
    rows.bind(sweep_id, limit > 0 ? limit : -1, offset);
    while (rows.step()) out.push_back(job_result_from_row(rows));
    return out;
  });
}

v1::JobResult JobStore::job_result(std::int64_t job_id) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> v1::JobResult {
    sqlite::Statement& row = db.prepare(job_result_select() + "WHERE jobs.id = ?");
    row.bind(job_id);
    if (!row.step()) {
      throw StoreError(StoreError::Code::not_found, "no job " + std::to_string(job_id));
    }
    v1::JobResult entry = job_result_from_row(row);
    row.reset();
    return entry;
  });
}

std::vector<v1::ReplicatePoint> JobStore::replicate_points(std::int64_t sweep_id) {
  return impl_->transact([&]() -> std::vector<v1::ReplicatePoint> {
    impl_->sweep(sweep_id);  // not_found
    return impl_->replicate_points(sweep_id);
  });
}

std::vector<Event> JobStore::events_after(std::int64_t sweep_id, std::int64_t after_cursor,
                                          int limit) {
  return impl_->transact([&]() -> std::vector<Event> {
    impl_->sweep(sweep_id);  // not_found
    return impl_->events("sweep_id", sweep_id, after_cursor, limit);
  });
}

std::vector<Event> JobStore::job_events_after(std::int64_t job_id, std::int64_t after_cursor,
                                              int limit) {
  return impl_->transact([&]() -> std::vector<Event> {
    impl_->job(job_id);  // not_found
    return impl_->events("job_id", job_id, after_cursor, limit);
  });
}

std::int64_t JobStore::last_cursor() {
  auto& db = impl_->db;
  return impl_->transact([&]() -> std::int64_t {
    sqlite::Statement& row = db.prepare("SELECT COALESCE(MAX(cursor), 0) FROM events");
    row.bind();
    row.step();
    const std::int64_t cursor = row.integer(0);
    return cursor;
  });
}

Sweep JobStore::cancel_sweep(std::int64_t sweep_id, double now) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> Sweep {
    impl_->sweep(sweep_id);  // not_found
    db.prepare("UPDATE sweeps SET cancel_requested = 1 WHERE id = ?").bind(sweep_id).run();
    struct Open {
      std::int64_t id;
      JobState state;
      int attempts;
    };
    std::vector<Open> open;
    sqlite::Statement& rows = db.prepare(
        "SELECT id, state, attempts FROM jobs WHERE sweep_id = ? AND state IN ('queued', "
        "'running', 'held')");
    rows.bind(sweep_id);
    while (rows.step()) {
      open.push_back(
          {rows.integer(0), state_from_name(rows.text(1)), static_cast<int>(rows.integer(2))});
    }
    for (const Open& job : open) {
      impl_->cancel_queued_or_flag(job.id, sweep_id, job.state, job.attempts, now);
    }
    db.prepare(
          "UPDATE replicate_points SET outcome = 'stopped' WHERE sweep_id = ? AND "
          "outcome = 'pending'")
        .bind(sweep_id)
        .run();
    Sweep s = impl_->sweep(sweep_id);
    return s;
  });
}

Job JobStore::cancel_job(std::int64_t job_id, double now) {
  return impl_->transact([&]() -> Job {
    const Job before = impl_->job(job_id);
    impl_->cancel_queued_or_flag(job_id, before.sweep_id(), before.state(), before.attempts(), now);
    Job after = impl_->job(job_id);
    return after;
  });
}

std::optional<GrantedLease> JobStore::lease_job(const std::string& worker_id,
                                                const std::string& host,
                                                const std::string& solver_version, double now) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> std::optional<GrantedLease> {
    impl_->expire(now);
    // Fair share: the sweep with the fewest running jobs goes first, the oldest on a tie, its
    // lowest index first. An unforced job whose scene or run (a scene differing only in its steady
    // window) runs for another job (of this server's solver version) is not eligible: it waits for
    // that result instead of computing it a second time. complete() hands the result to the
    // waiting jobs; settling here covers the rest (a result that landed before the job was queued
    // again after an expired lease, say).
    // In two steps, each along an index, so that a lease costs as many lookups as there are sweeps
    // with queued jobs, not as there are queued jobs: those sweeps in the fair order (found by
    // hopping along jobs_queue from one sweep id to the next), then in each the first eligible job.
    sqlite::Statement& waiting_sweeps = db.prepare(
        "WITH RECURSIVE waiting(sweep_id) AS ("
        "SELECT (SELECT MIN(sweep_id) FROM jobs WHERE state = 'queued') "
        "UNION ALL SELECT (SELECT MIN(j.sweep_id) FROM jobs j WHERE j.state = 'queued' "
        "AND j.sweep_id > waiting.sweep_id) FROM waiting WHERE waiting.sweep_id IS NOT NULL) "
        "SELECT w.sweep_id FROM waiting w WHERE w.sweep_id IS NOT NULL "
        "ORDER BY (SELECT COUNT(*) FROM jobs r WHERE r.sweep_id = w.sweep_id "
        "AND r.state = 'running'), w.sweep_id");
    sqlite::Statement& pick = db.prepare(
        "SELECT q.id, q.attempts, q.scene, q.scene_hash, q.run_hash, q.forced FROM jobs q "
        "WHERE q.state = 'queued' AND q.sweep_id = ?2 AND (q.forced = 1 OR (NOT EXISTS (SELECT 1 "
        "FROM jobs r WHERE r.state = 'running' AND r.scene_hash = q.scene_hash "
        "AND r.solver_version = ?1) AND NOT EXISTS (SELECT 1 FROM jobs r "
        "WHERE r.state = 'running' AND r.run_hash = q.run_hash AND r.solver_version = ?1))) "
        "ORDER BY q.job_index LIMIT 1");
    std::int64_t job_id = 0;
    std::int64_t sweep_id = 0;
    GrantedLease granted;
    std::vector<std::int64_t> sweeps;
    for (;;) {
      sweeps.clear();
      waiting_sweeps.bind();
      while (waiting_sweeps.step()) sweeps.push_back(waiting_sweeps.integer(0));
      waiting_sweeps.reset();
      bool found = false;
      int attempts = 0;
      std::string scene_hash, run_hash;
      bool forced = false;
      for (const std::int64_t candidate : sweeps) {
        pick.bind(impl_->options.solver_version, candidate);
        if (pick.step()) {
          found = true;
          job_id = pick.integer(0);
          sweep_id = candidate;
          attempts = static_cast<int>(pick.integer(1));
          granted.scene.ParseFromString(pick.text(2));
          scene_hash = pick.text(3);
          run_hash = pick.text(4);
          forced = pick.integer(5) != 0;
        }
        pick.reset();
        if (found) break;
      }
      if (!found) return std::nullopt;  // the expiries and the reused results are kept
      std::optional<Reuse> source;
      if (!forced) source = impl_->reusable_result(scene_hash, run_hash);
      if (!source) {
        granted.attempt = attempts + 1;
        break;
      }
      impl_->settle_from_result(job_id, sweep_id, attempts, *source, now);
    }
    granted.lease.set_job_id(job_id);
    granted.lease.set_lease_id(wire::random_id());
    db.prepare(
          "UPDATE jobs SET attempts = ?, worker = ?, worker_host = ?, solver_version = ?, "
          "phase = '', discharged_fraction = 0, last_sample_wall_s = NULL, samples_stored = 0 "
          "WHERE id = ?")
        .bind(granted.attempt, worker_id, host, solver_version, job_id)
        .run();
    impl_->move(
        {.job_id = job_id,
         .sweep_id = sweep_id,
         .from = v1::QUEUED,
         .to = v1::RUNNING,
         .attempt = granted.attempt,
         .worker = worker_id,
         .lease = Impl::NewLease{granted.lease.lease_id(), now + impl_->options.lease_duration_s}},
        now);
    if (auto stored = impl_->checkpoint_info(job_id)) granted.checkpoint = *stored;
    return granted;
  });
}

HeartbeatOutcome JobStore::heartbeat(const v1::Lease& lease, const v1::MetricSample& progress,
                                     double now) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> HeartbeatOutcome {
    const LeasedJob job = impl_->check_lease(lease);
    const double fraction = progress.filled_mass_kg() > 0
                                ? progress.discharged_mass_kg() / progress.filled_mass_kg()
                                : 0;
    db.prepare(
          "UPDATE jobs SET lease_expires_at = ?, phase = ?, discharged_fraction = ?, updated_at = "
          "? "
          "WHERE id = ?")
        .bind(now + impl_->options.lease_duration_s, phase_column(progress.phase()), fraction, now,
              lease.job_id())
        .run();
    return {job.cancel_requested};
  });
}

int JobStore::store_samples(const v1::Lease& lease, const std::vector<v1::MetricSample>& samples,
                            double now) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> int {
    const LeasedJob job = impl_->check_lease(lease);
    sqlite::Statement& state =
        db.prepare("SELECT last_sample_wall_s, samples_stored FROM jobs WHERE id = ?");
    state.bind(lease.job_id());
    state.step();
    std::optional<double> last_wall = state.optional_real(0);
    int stored = static_cast<int>(state.integer(1));
    state.reset();
    int kept = 0;
    for (const v1::MetricSample& sample : samples) {
      if (stored >= impl_->options.max_samples_per_job) break;
      if (last_wall && sample.wall_s() < *last_wall + impl_->options.min_sample_interval_s)
        continue;
      Event event;
      *event.mutable_sample() = sample;
      impl_->append_event(job.sweep_id, lease.job_id(), std::move(event), now);
      last_wall = sample.wall_s();
      ++stored;
      ++kept;
    }
    db.prepare("UPDATE jobs SET last_sample_wall_s = ?, samples_stored = ? WHERE id = ?")
        .bind(last_wall, stored, lease.job_id())
        .run();
    return kept;
  });
}

JobState JobStore::complete(const v1::Lease& lease, const v1::RunSummary& summary,
                            const std::string& worker_host, double started_at, double now,
                            const v1::DischargeEvents& events) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> JobState {
    const LeasedJob job = impl_->check_lease(lease);
    JobState to = v1::SUCCEEDED;
    std::string error;
    if (summary.status() == v1::RUN_STATUS_DIVERGED) {
      to = v1::FAILED;
      error = "diverged: " + summary.message();
    } else if (summary.status() == v1::RUN_STATUS_CANCELLED) {
      to = v1::CANCELLED;
      error = "cancelled by a client";
    }
    std::string solver_version;
    // The run can be read over another window if its events came whole; a job written before
    // schema 4 has no run hash, and its run is never read again.
    const bool readable = to == v1::SUCCEEDED && !job.run_hash.empty() &&
                          events.exit_times_s_size() == summary.discharged_particles();
    if (to == v1::SUCCEEDED) {
      sqlite::Statement& version = db.prepare("SELECT solver_version FROM jobs WHERE id = ?");
      version.bind(lease.job_id());
      version.step();
      solver_version = version.text(0);
      version.reset();
      const std::optional<std::string> run_hash =
          job.run_hash.empty() ? std::nullopt : std::optional<std::string>(job.run_hash);
      const std::string event_bytes = readable ? events.SerializeAsString() : std::string();
      const std::optional<sqlite::Blob> event_blob =
          readable ? std::optional<sqlite::Blob>(sqlite::Blob{event_bytes}) : std::nullopt;
      db.prepare(
            "INSERT INTO results(job_id, source_job_id, scene_hash, run_hash, solver_version, "
            "worker_host, attempt, started_at, finished_at, summary, discharge_events) "
            "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
          .bind(lease.job_id(), lease.job_id(), job.scene_hash, run_hash, solver_version,
                worker_host, job.attempts, started_at, now,
                sqlite::Blob{summary.SerializeAsString()}, event_blob)
          .run();
    }
    impl_->end_lease(lease.job_id(), job, to, error, now);
    if (to == v1::SUCCEEDED && solver_version == impl_->options.solver_version) {
      // The jobs that waited for this scene take its result now, so their sweeps finish with it
      // (a result of another solver version is never reused), and so do those that waited for its
      // run under another steady window, if the worker sent the run's discharge events.
      sqlite::Statement& waiting = db.prepare(
          "SELECT id, sweep_id, attempts, scene_hash = ?1 FROM jobs WHERE state = 'queued' "
          "AND forced = 0 AND (scene_hash = ?1 OR (?2 AND run_hash = ?3)) ORDER BY id");
      waiting.bind(job.scene_hash, readable, job.run_hash);
      std::vector<std::tuple<std::int64_t, std::int64_t, int, Reuse>> twins;
      while (waiting.step()) {
        twins.emplace_back(waiting.integer(0), waiting.integer(1),
                           static_cast<int>(waiting.integer(2)),
                           Reuse{lease.job_id(), waiting.integer(3) == 0});
      }
      waiting.reset();
      for (const auto& [twin, sweep, attempts, reuse] : twins) {
        impl_->settle_from_result(twin, sweep, attempts, reuse, now);
      }
    }
    return to;
  });
}

JobState JobStore::fail(const v1::Lease& lease, const std::string& error, bool retryable,
                        double now) {
  return impl_->transact([&]() -> JobState {
    const LeasedJob job = impl_->check_lease(lease);
    JobState to = v1::FAILED;
    if (job.cancel_requested) {
      to = v1::CANCELLED;
    } else if (retryable) {
      to = job.attempts >= impl_->options.max_attempts ? v1::DEAD : v1::QUEUED;
    }
    impl_->end_lease(lease.job_id(), job, to, error, now);
    return to;
  });
}

JobState JobStore::release(const v1::Lease& lease, double now) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> JobState {
    const LeasedJob job = impl_->check_lease(lease);
    const JobState to = job.cancel_requested ? v1::CANCELLED : v1::QUEUED;
    impl_->end_lease(lease.job_id(), job, to, "handed back by worker " + job.worker, now);
    if (to == v1::QUEUED) {
      db.prepare("UPDATE jobs SET attempts = attempts - 1 WHERE id = ?").bind(lease.job_id()).run();
    }
    return to;
  });
}

void JobStore::put_checkpoint(const v1::Lease& lease, v1::CheckpointInfo info,
                              const std::string& state, double now) {
  auto& db = impl_->db;
  impl_->transact([&] {
    const LeasedJob job = impl_->check_lease(lease);
    info.set_size_bytes(static_cast<std::int64_t>(state.size()));
    info.set_attempt(job.attempts);
    db.prepare(
          "INSERT OR REPLACE INTO checkpoints(job_id, attempt, phase, time_s, step, state, "
          "stored_at) VALUES (?, ?, ?, ?, ?, ?, ?)")
        .bind(lease.job_id(), job.attempts, phase_column(info.phase()), info.time_s(), info.step(),
              sqlite::Blob{state}, now)
        .run();
    impl_->append_checkpoint_event(job, lease.job_id(), v1::CheckpointEvent::STORED, info, "", now);
  });
}

std::optional<StoredCheckpoint> JobStore::checkpoint(const v1::Lease& lease) {
  auto& db = impl_->db;
  return impl_->transact([&]() -> std::optional<StoredCheckpoint> {
    impl_->check_lease(lease);
    std::optional<v1::CheckpointInfo> info = impl_->checkpoint_info(lease.job_id());
    if (!info) return std::nullopt;
    sqlite::Statement& row = db.prepare("SELECT state FROM checkpoints WHERE job_id = ?");
    row.bind(lease.job_id());
    row.step();
    StoredCheckpoint stored{std::move(*info), row.text(0)};
    row.reset();
    return stored;
  });
}

void JobStore::report_resume(const v1::Lease& lease, bool resumed, const std::string& refusal,
                             double now) {
  auto& db = impl_->db;
  impl_->transact([&] {
    const LeasedJob job = impl_->check_lease(lease);
    const std::optional<v1::CheckpointInfo> info = impl_->checkpoint_info(lease.job_id());
    if (!info) {
      throw StoreError(StoreError::Code::failed_precondition,
                       "job " + std::to_string(lease.job_id()) + " has no checkpoint to resume");
    }
    impl_->append_checkpoint_event(
        job, lease.job_id(), resumed ? v1::CheckpointEvent::RESUMED : v1::CheckpointEvent::REFUSED,
        *info, resumed ? "" : refusal, now);
    if (!resumed) db.prepare("DELETE FROM checkpoints WHERE job_id = ?").bind(lease.job_id()).run();
  });
}

int JobStore::expire_leases(double now) {
  return impl_->transact([&]() -> int { return impl_->expire(now); });
}

void JobStore::probe_write(double now) {
  impl_->transact([&] {
    impl_->db
        .prepare(
            "INSERT INTO write_probe(id, written_at) VALUES (1, ?) "
            "ON CONFLICT(id) DO UPDATE SET written_at = excluded.written_at")
        .bind(now)
        .run();
  });
}

std::string JobStore::integrity_check() {
  std::lock_guard lock(impl_->mutex);
  sqlite::Statement& row = impl_->db.prepare("PRAGMA integrity_check");
  row.bind();
  std::string report;
  while (row.step()) {
    if (!report.empty()) report += '\n';
    report += row.text(0);
  }
  return report;
}

}  // namespace server
