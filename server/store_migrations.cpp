#include "store_migrations.hpp"

#include "wire/job_state.hpp"

namespace server {

namespace {

namespace v1 = hopper::v1;
using v1::JobState;
using wire::job_state_name;

std::vector<std::string> all_migrations() {
  const std::string transitions =
      "INSERT INTO job_transitions VALUES ('queued', 'running'), ('queued', 'cancelled'), "
      "('running', 'queued'), ('running', 'succeeded'), ('running', 'failed'), "
      "('running', 'cancelled'), ('running', 'dead');\n";
  std::string states;
  for (JobState s : {v1::QUEUED, v1::RUNNING, v1::SUCCEEDED, v1::FAILED, v1::CANCELLED, v1::DEAD}) {
    states += "INSERT INTO job_states VALUES ('" + std::string(job_state_name(s)) + "');\n";
  }
  return {
      R"sql(
CREATE TABLE job_states(name TEXT PRIMARY KEY) WITHOUT ROWID;
CREATE TABLE job_transitions(
  from_state TEXT NOT NULL REFERENCES job_states(name),
  to_state TEXT NOT NULL REFERENCES job_states(name),
  PRIMARY KEY (from_state, to_state)) WITHOUT ROWID;
CREATE TABLE sweeps(
  id INTEGER PRIMARY KEY,
  request_id TEXT NOT NULL UNIQUE,
  spec_hash TEXT NOT NULL,
  name TEXT NOT NULL,
  spec BLOB NOT NULL,
  job_count INTEGER NOT NULL CHECK (job_count > 0),
  created_at REAL NOT NULL,
  cancel_requested INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1)));
CREATE TABLE jobs(
  id INTEGER PRIMARY KEY,
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
  job_index INTEGER NOT NULL,
  parameters BLOB NOT NULL,
  scene BLOB NOT NULL,
  scene_hash TEXT NOT NULL,
  state TEXT NOT NULL REFERENCES job_states(name),
  attempts INTEGER NOT NULL DEFAULT 0 CHECK (attempts >= 0),
  lease_id TEXT,
  lease_expires_at REAL,
  worker TEXT NOT NULL DEFAULT '',
  worker_host TEXT NOT NULL DEFAULT '',
  solver_version TEXT NOT NULL DEFAULT '',
  cancel_requested INTEGER NOT NULL DEFAULT 0 CHECK (cancel_requested IN (0, 1)),
  last_error TEXT NOT NULL DEFAULT '',
  phase TEXT NOT NULL DEFAULT '',
  discharged_fraction REAL NOT NULL DEFAULT 0,
  last_sample_wall_s REAL,
  samples_stored INTEGER NOT NULL DEFAULT 0,
  from_cache INTEGER NOT NULL DEFAULT 0,
  created_at REAL NOT NULL,
  updated_at REAL NOT NULL,
  UNIQUE (sweep_id, job_index),
  CHECK ((state = 'running') = (lease_id IS NOT NULL AND lease_expires_at IS NOT NULL)));
CREATE INDEX jobs_queue ON jobs(state, sweep_id, job_index);
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, state);
CREATE TABLE results(
  job_id INTEGER PRIMARY KEY REFERENCES jobs(id),
  source_job_id INTEGER NOT NULL REFERENCES jobs(id),
  scene_hash TEXT NOT NULL,
  solver_version TEXT NOT NULL,
  worker_host TEXT NOT NULL,
  attempt INTEGER NOT NULL,
  started_at REAL NOT NULL,
  finished_at REAL NOT NULL,
  summary BLOB NOT NULL);
CREATE INDEX results_by_scene ON results(scene_hash, solver_version);
CREATE TABLE events(
  cursor INTEGER PRIMARY KEY AUTOINCREMENT,
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  payload BLOB NOT NULL);
CREATE INDEX events_by_sweep ON events(sweep_id, cursor);
CREATE TRIGGER jobs_state_machine BEFORE UPDATE OF state ON jobs
  WHEN OLD.state <> NEW.state AND NOT EXISTS (
    SELECT 1 FROM job_transitions WHERE from_state = OLD.state AND to_state = NEW.state)
  BEGIN SELECT RAISE(ABORT, 'illegal job state transition'); END;
CREATE TRIGGER jobs_inserted_queued_or_cached BEFORE INSERT ON jobs
  WHEN NEW.state NOT IN ('queued', 'succeeded')
  BEGIN SELECT RAISE(ABORT, 'a new job is queued or reuses a result'); END;
)sql" + states +
          transitions,
      // 1 -> 2: a queued job reuses a result that appeared while it waited, unless forced.
      R"sql(
INSERT INTO job_transitions VALUES ('queued', 'succeeded');
ALTER TABLE jobs ADD COLUMN forced INTEGER NOT NULL DEFAULT 0 CHECK (forced IN (0, 1));
)sql",
      // 2 -> 3: the lease's and the completion's lookups of queued and running jobs by scene.
      R"sql(
CREATE INDEX jobs_by_scene ON jobs(state, scene_hash);
)sql",
      // 3 -> 4: scenes that differ only in their steady window share a run (wire::run_hash), and
      // a result keeps its run's discharge events to be read over another window. Rows written
      // before have neither (NULL): they are never read again, only copied as before.
      R"sql(
ALTER TABLE jobs ADD COLUMN run_hash TEXT;
CREATE INDEX jobs_by_run ON jobs(state, run_hash);
ALTER TABLE results ADD COLUMN run_hash TEXT;
ALTER TABLE results ADD COLUMN discharge_events BLOB;
CREATE INDEX results_by_run ON results(run_hash, solver_version);
)sql",
      // 4 -> 5: one row the server rewrites every second to learn that the database still takes
      // writes (server/store_health.hpp).
      R"sql(
CREATE TABLE write_probe(id INTEGER PRIMARY KEY CHECK (id = 1), written_at REAL NOT NULL);
)sql",
      // 5 -> 6: replicates by precision. A point's seeds beyond its minimum wait held until its
      // interval says whether they are needed (released to the queue) or not (skipped); each
      // point's judgement is a row of replicate_points.
      R"sql(
INSERT INTO job_states VALUES ('held'), ('skipped');
INSERT INTO job_transitions VALUES ('held', 'queued'), ('held', 'skipped'), ('held', 'cancelled');
DROP TRIGGER jobs_inserted_queued_or_cached;
CREATE TRIGGER jobs_inserted_queued_held_or_cached BEFORE INSERT ON jobs
  WHEN NEW.state NOT IN ('queued', 'held', 'succeeded')
  BEGIN SELECT RAISE(ABORT, 'a new job is queued, held or reuses a result'); END;
ALTER TABLE jobs ADD COLUMN replicate_point INTEGER;
CREATE INDEX jobs_by_point ON jobs(sweep_id, replicate_point, job_index);
CREATE TABLE replicate_points(
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
  point INTEGER NOT NULL CHECK (point >= 0),
  parameters BLOB NOT NULL,
  outcome TEXT NOT NULL CHECK (outcome IN ('pending', 'reached', 'max_reached', 'stopped')),
  seeds_ended INTEGER NOT NULL DEFAULT 0,
  rates INTEGER NOT NULL DEFAULT 0,
  mean_rate_kg_s REAL,
  relative_ci95 REAL,
  PRIMARY KEY (sweep_id, point)) WITHOUT ROWID;
)sql",
      // 6 -> 7: the latest checkpoint of each job that is not over (docs/service.md,
      // "Checkpoints"), from which its next attempt continues.
      R"sql(
CREATE TABLE checkpoints(
  job_id INTEGER PRIMARY KEY REFERENCES jobs(id),
  attempt INTEGER NOT NULL CHECK (attempt >= 1),
  phase TEXT NOT NULL CHECK (phase IN ('fill', 'discharge')),
  time_s REAL NOT NULL CHECK (time_s >= 0),
  step INTEGER NOT NULL CHECK (step > 0),
  state BLOB NOT NULL,
  stored_at REAL NOT NULL);
)sql",
      // 7 -> 8: a point whose minimum of seeds all ended without a rate is done ('no_rate').
      // SQLite cannot change a CHECK in place: the table is copied into one with the new rule.
      R"sql(
CREATE TABLE replicate_points_8(
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
  point INTEGER NOT NULL CHECK (point >= 0),
  parameters BLOB NOT NULL,
  outcome TEXT NOT NULL
    CHECK (outcome IN ('pending', 'reached', 'max_reached', 'stopped', 'no_rate')),
  seeds_ended INTEGER NOT NULL DEFAULT 0,
  rates INTEGER NOT NULL DEFAULT 0,
  mean_rate_kg_s REAL,
  relative_ci95 REAL,
  PRIMARY KEY (sweep_id, point)) WITHOUT ROWID;
INSERT INTO replicate_points_8 SELECT sweep_id, point, parameters, outcome, seeds_ended, rates,
  mean_rate_kg_s, relative_ci95 FROM replicate_points;
DROP TABLE replicate_points;
ALTER TABLE replicate_points_8 RENAME TO replicate_points;
)sql",
      // 8 -> 9: one job's events (the dashboard's live M(t)) without reading its whole sweep's.
      R"sql(
CREATE INDEX events_by_job ON events(job_id, cursor);
)sql",
      // 9 -> 10: each job keeps its scene's values (SceneValues) beside its parameters, in the
      // Job message of the parameters column. The store's constructor gives the jobs stored
      // before theirs from their scenes (fill_scene_values), in the same transaction, and drops
      // this marker.
      R"sql(
CREATE TABLE scene_values_missing(id INTEGER PRIMARY KEY CHECK (id = 1));
INSERT INTO scene_values_missing VALUES (1);
)sql",
      // 10 -> 11: the run status, end reason and phase became enums (RunStatus, EndReason,
      // Phase) at new field numbers. The store's constructor rewrites the stored summaries and
      // events that still hold them as text (convert_text_enums), in the same transaction.
      R"sql(
CREATE TABLE enums_as_text(id INTEGER PRIMARY KEY CHECK (id = 1));
INSERT INTO enums_as_text VALUES (1);
)sql",
  };
}

}  // namespace

// Forward-only migrations: entry i takes the schema from version i to i + 1. A released entry is
// never edited; a change of schema is a new entry. The transitions are therefore written out
// here, not generated from kJobTransitions (a test checks that the migrated table equals it).
const std::vector<std::string>& store_migrations() {
  static const std::vector<std::string> all = all_migrations();
  return all;
}

}  // namespace server
