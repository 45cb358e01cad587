// The job store's schema as forward-only migrations: entry i takes a file from schema version i
// (PRAGMA user_version) to i + 1. The store applies the entries a file lacks, in one transaction,
// when it opens it (job_store.cpp); the data steps that SQL cannot do (a scene parsed, a message
// rewritten) follow there, found by the tables an entry leaves for them.
#pragma once

#include <string>
#include <vector>

namespace server {

const std::vector<std::string>& store_migrations();

}  // namespace server
