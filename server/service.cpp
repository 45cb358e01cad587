#include "service.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "dem/scene.hpp"
#include "sqlite.hpp"
#include "text/number_text.hpp"
#include "wire/clock.hpp"
#include "wire/enum_text.hpp"
#include "wire/fit_codec.hpp"
#include "wire/rpc.hpp"
#include "wire/text_enums.hpp"

namespace server {
namespace {

namespace v1 = hopper::v1;
using grpc::ServerContext;
using grpc::Status;
using grpc::StatusCode;

constexpr std::size_t kMaxIdLength = 128;
constexpr std::size_t kMaxNameLength = 200;
constexpr std::size_t kMaxTextLength = 64 * 1024;
constexpr int kMaxSamplesPerReport = 1000;
constexpr int kWatchBatch = 500;
constexpr int kMaxJobEventsPage = 5000;

Status invalid(const std::string& message) {
  return {StatusCode::INVALID_ARGUMENT, message};
}

Status from_store_error(const StoreError& error) {
  switch (error.code()) {
    case StoreError::Code::not_found:
      return {StatusCode::NOT_FOUND, error.what()};
    case StoreError::Code::failed_precondition:
      return {StatusCode::FAILED_PRECONDITION, error.what()};
    case StoreError::Code::already_exists:
      return {StatusCode::ALREADY_EXISTS, error.what()};
    case StoreError::Code::internal:
      break;
  }
  return {StatusCode::INTERNAL, error.what()};
}

// Runs a store call, turning its refusals into statuses; any other failure (the disk, SQLite) is
// INTERNAL and logged, and the transaction has rolled back.
template <typename Body>
Status guarded(const char* method, Body&& body) {
  try {
    return body();
  } catch (const StoreError& error) {
    return from_store_error(error);
  } catch (const sqlite::Error& error) {
    spdlog::error("{}: {}", method, error.what());
    // The disk, not the request: a client or worker may retry once space or the lock returns.
    switch (error.code() & 0xff) {
      case SQLITE_FULL:
        return {StatusCode::RESOURCE_EXHAUSTED,
                std::string(method) + ": the server's database disk is full; nothing was stored"};
      case SQLITE_BUSY:
      case SQLITE_READONLY:
      case SQLITE_IOERR:
        return {StatusCode::UNAVAILABLE, std::string(method) +
                                             ": the server cannot write its "
                                             "database now (" +
                                             error.what() + "); nothing was stored"};
      default:
        return {StatusCode::INTERNAL, std::string(method) + ": " + error.what()};
    }
  } catch (const std::exception& error) {
    spdlog::error("{}: {}", method, error.what());
    return {StatusCode::INTERNAL, std::string(method) + ": " + error.what()};
  }
}

Status check_id(std::int64_t id, const char* field) {
  if (id <= 0)
    return invalid(std::string(field) + ": " + std::to_string(id) + " is not an id (> 0)");
  return Status::OK;
}

Status check_text(const std::string& text, const char* field, std::size_t min, std::size_t max) {
  if (text.size() < min || text.size() > max) {
    return invalid(std::string(field) + ": " + std::to_string(text.size()) + " bytes; allowed " +
                   std::to_string(min) + " to " + std::to_string(max));
  }
  return Status::OK;
}

// The events a re-reading of the run relies on: none, or one per discharged particle, in the
// order they left, each a finite time and a positive mass.
Status check_discharge_events(const v1::DischargeEvents& events, const v1::RunSummary& summary) {
  const int times = events.exit_times_s_size();
  if (times != events.exit_masses_kg_size()) {
    return invalid("discharge_events: " + std::to_string(times) + " exit times against " +
                   std::to_string(events.exit_masses_kg_size()) + " masses; they pair one to one");
  }
  if (times == 0) return Status::OK;
  if (times != summary.discharged_particles()) {
    return invalid(
        "discharge_events: " + std::to_string(times) + " events for " +
        std::to_string(summary.discharged_particles()) +
        " discharged particles (summary.discharged_particles); send one per particle or none");
  }
  for (int i = 0; i < times; ++i) {
    const double time = events.exit_times_s(i);
    const double mass = events.exit_masses_kg(i);
    if (!std::isfinite(time) || (i > 0 && time < events.exit_times_s(i - 1))) {
      return invalid("discharge_events.exit_times_s[" + std::to_string(i) + "]: " +
                     text::significant(time, 6) + " s; allowed: finite, not before the one before");
    }
    if (!std::isfinite(mass) || mass <= 0) {
      return invalid("discharge_events.exit_masses_kg[" + std::to_string(i) +
                     "]: " + text::significant(mass, 6) + " kg; allowed: finite and above 0");
    }
  }
  return Status::OK;
}

// Every number a message carries is finite, or the field is named: NaN would reach the database
// as NULL, and an infinite rate would poison every fit that reads it. With non_negative, every
// number is also at least 0.
Status check_numbers(const google::protobuf::Message& message, const std::string& prefix,
                     bool non_negative) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Reflection& reflection = *message.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  reflection.ListFields(message, &fields);
  for (const FieldDescriptor* field : fields) {
    const std::string name = prefix + "." + field->name();
    const int count = field->is_repeated() ? reflection.FieldSize(message, field) : 1;
    for (int i = 0; i < count; ++i) {
      const std::string where = field->is_repeated() ? name + "[" + std::to_string(i) + "]" : name;
      double value = 0;
      switch (field->cpp_type()) {
        case FieldDescriptor::CPPTYPE_MESSAGE: {
          const auto& inner = field->is_repeated()
                                  ? reflection.GetRepeatedMessage(message, field, i)
                                  : reflection.GetMessage(message, field);
          if (Status s = check_numbers(inner, where, non_negative); !s.ok()) return s;
          continue;
        }
        case FieldDescriptor::CPPTYPE_DOUBLE:
          value = field->is_repeated() ? reflection.GetRepeatedDouble(message, field, i)
                                       : reflection.GetDouble(message, field);
          break;
        case FieldDescriptor::CPPTYPE_INT64:
          value = static_cast<double>(field->is_repeated()
                                          ? reflection.GetRepeatedInt64(message, field, i)
                                          : reflection.GetInt64(message, field));
          break;
        case FieldDescriptor::CPPTYPE_INT32:
          value = field->is_repeated() ? reflection.GetRepeatedInt32(message, field, i)
                                       : reflection.GetInt32(message, field);
          break;
        default:
          continue;
      }
      if (!std::isfinite(value))
        return invalid(where + ": " + text::significant(value, 6) + "; allowed: finite");
      if (non_negative && value < 0) {
        return invalid(where + ": " + text::significant(value, 6) + "; allowed: at least 0");
      }
    }
  }
  return Status::OK;
}

// A named value of the enum, other than the unspecified one unless `may_be_unspecified`: protobuf
// keeps a number the enum does not name (a newer or a broken peer), so it is checked here.
template <class Enum>
Status check_enum(Enum value, const std::string& field, bool may_be_unspecified = false) {
  const google::protobuf::EnumDescriptor* type = google::protobuf::GetEnumDescriptor<Enum>();
  if (type->FindValueByNumber(value) != nullptr && (may_be_unspecified || value != 0)) {
    return Status::OK;
  }
  std::string allowed;
  for (int i = 1; i < type->value_count(); ++i) {
    allowed += (i > 1 ? ", " : "") + wire::enum_text(static_cast<Enum>(type->value(i)->number()));
  }
  return invalid(field + ": " + std::to_string(static_cast<int>(value)) + "; allowed " + allowed +
                 " (" + type->full_name() + ")");
}

// A progress sample as the store keeps it: a phase, and finite quantities that are not negative,
// the discharged mass not above the filled one. A heartbeat sent before the run's first progress
// carries an empty phase.
Status check_sample(const v1::MetricSample& sample, const std::string& field, bool may_be_empty) {
  if (Status s = check_numbers(sample, field, true); !s.ok()) return s;
  if (Status s = check_enum(sample.phase(), field + ".phase", may_be_empty); !s.ok()) return s;
  // Summed in another order than the fill's mass, a whole discharge may exceed it by rounding.
  constexpr double kRounding = 1e-9;
  if (sample.filled_mass_kg() > 0 &&
      sample.discharged_mass_kg() > sample.filled_mass_kg() * (1 + kRounding)) {
    return invalid(field +
                   ".discharged_mass_kg: " + text::significant(sample.discharged_mass_kg(), 6) +
                   " kg; allowed: at most filled_mass_kg (" +
                   text::significant(sample.filled_mass_kg(), 6) + " kg)");
  }
  return Status::OK;
}

Status check_lease(const v1::Lease& lease) {
  if (Status s = check_id(lease.job_id(), "lease.job_id"); !s.ok()) return s;
  return check_text(lease.lease_id(), "lease.lease_id", 1, kMaxIdLength);
}

Status check_checkpoint_info(const v1::CheckpointInfo& info, std::int64_t max_bytes) {
  if (info.size_bytes() < 1 || info.size_bytes() > max_bytes) {
    const Status refusal{info.size_bytes() > max_bytes ? StatusCode::RESOURCE_EXHAUSTED
                                                       : StatusCode::INVALID_ARGUMENT,
                         "checkpoint.size_bytes: " + std::to_string(info.size_bytes()) +
                             "; allowed 1 to " + std::to_string(max_bytes) +
                             " (the server's --max-checkpoint-bytes)"};
    return refusal;
  }
  if (Status s = check_enum(info.phase(), "checkpoint.phase"); !s.ok()) return s;
  if (!std::isfinite(info.time_s()) || info.time_s() < 0) {
    return invalid("checkpoint.time_s: " + text::significant(info.time_s(), 6) +
                   " s; allowed: finite, at least 0");
  }
  if (info.step() < 1) {
    return invalid("checkpoint.step: " + std::to_string(info.step()) + "; allowed: at least 1");
  }
  return Status::OK;
}

std::string join_errors(const std::vector<dem::FieldError>& errors) {
  std::string text;
  for (const dem::FieldError& e : errors) {
    if (!text.empty()) text += "; ";
    text += e.key + ": " + e.message;
  }
  return text;
}

}  // namespace

void ChangeSignal::notify() {
  {
    std::lock_guard lock(mutex_);
    ++changes_;
  }
  changed_.notify_all();
}

std::uint64_t ChangeSignal::wait(std::uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return changes_ != seen; });
  return changes_;
}

std::uint64_t ChangeSignal::current() {
  std::lock_guard lock(mutex_);
  return changes_;
}

struct Services::State {
  State(JobStore& s, TokenTable t, ServiceLimits l) : store(s), tokens(std::move(t)), limits(l) {}
  JobStore& store;
  TokenTable tokens;
  ServiceLimits limits;
  std::atomic<int> watch_streams{0};
  ChangeSignal changes;
  std::atomic<bool> shutting_down{false};

  Status unavailable_if_stopping() const {
    if (shutting_down) return {StatusCode::UNAVAILABLE, "the server is shutting down"};
    return Status::OK;
  }
};

class Services::Client final : public v1::HopperService::Service {
 public:
  explicit Client(State& state) : s_(state) {}

  Status SubmitSweep(ServerContext* context, const v1::SubmitSweepRequest* request,
                     v1::SubmitSweepResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status u = s_.unavailable_if_stopping(); !u.ok()) return u;
    if (Status c = check_text(request->request_id(), "request_id", 1, kMaxIdLength); !c.ok())
      return c;
    if (Status c = check_text(request->sweep().name(), "sweep.name", 0, kMaxNameLength); !c.ok()) {
      return c;
    }
    wire::SweepExpansion expansion = wire::expand_sweep(request->sweep(), s_.limits.sweeps);
    if (!expansion.errors.empty()) {
      return {expansion.over_limit ? StatusCode::RESOURCE_EXHAUSTED : StatusCode::INVALID_ARGUMENT,
              join_errors(expansion.errors)};
    }
    return guarded("SubmitSweep", [&] {
      // What the store keeps of each job, moved out of the expansion, not copied.
      std::vector<wire::NewJob> jobs;
      jobs.reserve(expansion.jobs.size());
      for (wire::ExpandedJob& job : expansion.jobs) jobs.push_back(std::move(job));
      const SubmitOutcome outcome = s_.store.submit_sweep(request->request_id(), request->sweep(),
                                                          jobs, request->force(), wire::now_s());
      response->set_sweep_id(outcome.sweep_id);
      response->set_jobs(outcome.jobs);
      response->set_from_cache(outcome.from_cache);
      response->set_already_submitted(outcome.already_submitted);
      if (!outcome.already_submitted) {
        spdlog::info("sweep {} accepted: {} jobs ({} from cache), request {}", outcome.sweep_id,
                     outcome.jobs, outcome.from_cache, request->request_id());
        s_.changes.notify();
      }
      return Status::OK;
    });
  }

  Status GetSweep(ServerContext* context, const v1::GetSweepRequest* request,
                  v1::Sweep* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->sweep_id(), "sweep_id"); !c.ok()) return c;
    return guarded("GetSweep", [&] {
      *response = s_.store.get_sweep(request->sweep_id());
      return Status::OK;
    });
  }

  Status ListSweeps(ServerContext* context, const v1::ListSweepsRequest* request,
                    v1::ListSweepsResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (request->limit() < 0 || request->limit() > 1000) {
      return invalid("limit: " + std::to_string(request->limit()) + "; allowed 0 to 1000");
    }
    return guarded("ListSweeps", [&] {
      for (auto& sweep : s_.store.list_sweeps(request->limit() == 0 ? 100 : request->limit())) {
        *response->add_sweeps() = std::move(sweep);
      }
      return Status::OK;
    });
  }

  Status ListJobs(ServerContext* context, const v1::ListJobsRequest* request,
                  v1::ListJobsResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->sweep_id(), "sweep_id"); !c.ok()) return c;
    return guarded("ListJobs", [&] {
      for (auto& job : s_.store.list_jobs(request->sweep_id()))
        *response->add_jobs() = std::move(job);
      return Status::OK;
    });
  }

  Status WatchSweep(ServerContext* context, const v1::WatchSweepRequest* request,
                    grpc::ServerWriter<v1::Event>* writer) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->sweep_id(), "sweep_id"); !c.ok()) return c;
    if (request->after_cursor() < 0) return invalid("after_cursor: negative");
    // Counted for as long as this handler holds its thread.
    struct Slot {
      std::atomic<int>& open;
      ~Slot() { --open; }
    } slot{s_.watch_streams};
    if (++slot.open > s_.limits.max_watch_streams) {
      return {StatusCode::RESOURCE_EXHAUSTED,
              "the server already serves " + std::to_string(s_.limits.max_watch_streams) +
                  " watch streams (--max-watch-streams); retry later"};
    }
    std::int64_t cursor = request->after_cursor();
    return guarded("WatchSweep", [&]() -> Status {
      while (true) {
        const std::uint64_t seen = s_.changes.current();
        const auto events = s_.store.events_after(request->sweep_id(), cursor, kWatchBatch);
        for (const v1::Event& event : events) {
          if (!writer->Write(event)) return {StatusCode::CANCELLED, "the watcher went away"};
          cursor = event.cursor();
        }
        if (!events.empty()) continue;
        // Nothing new: done if the sweep is finished (its last event was written above, since
        // a job's final transition is stored before the sweep counts it as finished).
        if (s_.store.get_sweep(request->sweep_id()).finished() &&
            s_.store.events_after(request->sweep_id(), cursor, 1).empty()) {
          return Status::OK;
        }
        if (s_.shutting_down) return {StatusCode::UNAVAILABLE, "the server is shutting down"};
        if (context->IsCancelled()) return {StatusCode::CANCELLED, "the watcher went away"};
        // Every write notifies; the timeout only bounds how long a watcher that left holds its
        // thread, and idle streams cost a wake-up each per period.
        s_.changes.wait(seen, std::chrono::seconds(5));
      }
    });
  }

  Status CancelSweep(ServerContext* context, const v1::CancelSweepRequest* request,
                     v1::Sweep* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->sweep_id(), "sweep_id"); !c.ok()) return c;
    return guarded("CancelSweep", [&] {
      *response = s_.store.cancel_sweep(request->sweep_id(), wire::now_s());
      spdlog::info("sweep {} cancel requested", request->sweep_id());
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status CancelJob(ServerContext* context, const v1::CancelJobRequest* request,
                   v1::Job* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->job_id(), "job_id"); !c.ok()) return c;
    return guarded("CancelJob", [&] {
      *response = s_.store.cancel_job(request->job_id(), wire::now_s());
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status GetJob(ServerContext* context, const v1::GetJobRequest* request,
                v1::JobResult* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->job_id(), "job_id"); !c.ok()) return c;
    return guarded("GetJob", [&] {
      *response = s_.store.job_result(request->job_id());
      return Status::OK;
    });
  }

  Status GetResults(ServerContext* context, const v1::GetResultsRequest* request,
                    v1::GetResultsResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->sweep_id(), "sweep_id"); !c.ok()) return c;
    if (request->offset() < 0) {
      return invalid("offset: " + std::to_string(request->offset()) + "; allowed 0 or more");
    }
    if (request->limit() < 0) {
      return invalid("limit: " + std::to_string(request->limit()) + "; allowed 0 (all) or more");
    }
    return guarded("GetResults", [&] {
      for (auto& r : s_.store.results(request->sweep_id(), request->offset(), request->limit())) {
        if (request->omit_curves() && r.has_result())
          r.mutable_result()->mutable_summary()->clear_curve();
        *response->add_results() = std::move(r);
      }
      for (auto& p : s_.store.replicate_points(request->sweep_id())) {
        *response->add_replicate_points() = std::move(p);
      }
      return Status::OK;
    });
  }

  Status GetJobEvents(ServerContext* context, const v1::GetJobEventsRequest* request,
                      v1::GetJobEventsResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->job_id(), "job_id"); !c.ok()) return c;
    if (request->after_cursor() < 0) return invalid("after_cursor: negative");
    if (request->limit() < 0 || request->limit() > kMaxJobEventsPage) {
      return invalid("limit: " + std::to_string(request->limit()) + "; allowed 0 to " +
                     std::to_string(kMaxJobEventsPage));
    }
    return guarded("GetJobEvents", [&] {
      for (auto& e : s_.store.job_events_after(request->job_id(), request->after_cursor(),
                                               request->limit() == 0 ? 1000 : request->limit())) {
        *response->add_events() = std::move(e);
      }
      return Status::OK;
    });
  }

  Status GetFit(ServerContext* context, const v1::GetFitRequest* request,
                v1::SweepFit* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::client); !a.ok()) return a;
    if (Status c = check_id(request->sweep_id(), "sweep_id"); !c.ok()) return c;
    std::optional<analysis::CoefficientBondForm> form;
    if (!request->form().empty() && request->form() != "best") {
      form = analysis::parse_coefficient_bond_form(request->form());
      if (!form) {
        return invalid("form: \"" + request->form().substr(0, kMaxNameLength) +
                       "\"; allowed best, linear, exponential or power_law");
      }
    }
    analysis::CriticalAngleOptions angle_options;
    if (request->has_angle_threshold_fraction()) {
      const double fraction = request->angle_threshold_fraction();
      if (!(fraction >= 0.001 && fraction <= 10)) {
        return invalid("angle_threshold_fraction: " + text::significant(fraction, 6) +
                       "; allowed 0.001 to 10");
      }
      angle_options.threshold_fraction = fraction;
    }
    return guarded("GetFit", [&] {
      v1::GetResultsResponse results;
      for (auto& r : s_.store.results(request->sweep_id())) *results.add_results() = std::move(r);
      const wire::SweepRuns runs = wire::sweep_runs(results);
      if (!runs.error.empty()) return Status(StatusCode::INTERNAL, runs.error);
      *response = wire::to_proto(analysis::fit_sweep(runs.runs, form, angle_options,
                                                     request->include_jammed()
                                                         ? analysis::JammedRuns::included
                                                         : analysis::JammedRuns::excluded));
      return Status::OK;
    });
  }

 private:
  State& s_;
};

class Services::Worker final : public v1::WorkerService::Service {
 public:
  explicit Worker(State& state) : s_(state) {}

  Status LeaseJob(ServerContext* context, const v1::LeaseJobRequest* request,
                  v1::LeaseJobResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status u = s_.unavailable_if_stopping(); !u.ok()) return u;
    if (Status c = check_text(request->worker_id(), "worker_id", 1, kMaxIdLength); !c.ok())
      return c;
    if (Status c = check_text(request->host(), "host", 0, kMaxNameLength); !c.ok()) return c;
    if (Status c = check_text(request->solver_version(), "solver_version", 0, kMaxNameLength);
        !c.ok()) {
      return c;
    }
    if (request->free_slots() < 1 || request->free_slots() > 1024) {
      return invalid("free_slots: " + std::to_string(request->free_slots()) +
                     "; allowed 1 to 1024");
    }
    return guarded("LeaseJob", [&] {
      auto granted = s_.store.lease_job(request->worker_id(), request->host(),
                                        request->solver_version(), wire::now_s());
      response->set_granted(granted.has_value());
      if (granted) {
        *response->mutable_lease() = granted->lease;
        response->set_attempt(granted->attempt);
        *response->mutable_scene() = std::move(granted->scene);
        response->set_lease_duration_s(s_.store.options().lease_duration_s);
        *response->mutable_checkpoint() = granted->checkpoint;
      }
      // Also without a grant: the call may have expired leases or settled queued jobs from a
      // result, and watchers should see those at once.
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status Heartbeat(ServerContext* context, const v1::HeartbeatRequest* request,
                   v1::HeartbeatResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    v1::MetricSample progress = request->progress();
    wire::upgrade_text_enums(progress);  // from a worker of the release before
    if (Status c = check_sample(progress, "progress", true); !c.ok()) return c;
    return guarded("Heartbeat", [&] {
      const HeartbeatOutcome outcome =
          s_.store.heartbeat(request->lease(), progress, wire::now_s());
      response->set_cancel_requested(outcome.cancel_requested);
      response->set_lease_duration_s(s_.store.options().lease_duration_s);
      return Status::OK;
    });
  }

  Status ReportMetrics(ServerContext* context, const v1::ReportMetricsRequest* request,
                       v1::ReportMetricsResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    if (request->samples_size() > kMaxSamplesPerReport) {
      return {StatusCode::RESOURCE_EXHAUSTED,
              "samples: " + std::to_string(request->samples_size()) + "; at most " +
                  std::to_string(kMaxSamplesPerReport) + " per report"};
    }
    std::vector<v1::MetricSample> samples(request->samples().begin(), request->samples().end());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      wire::upgrade_text_enums(samples[i]);
      const std::string field = "samples[" + std::to_string(i) + "]";
      if (Status c = check_sample(samples[i], field, false); !c.ok()) return c;
    }
    return guarded("ReportMetrics", [&] {
      response->set_stored(s_.store.store_samples(request->lease(), samples, wire::now_s()));
      if (response->stored() > 0) s_.changes.notify();
      return Status::OK;
    });
  }

  Status CompleteJob(ServerContext* context, const v1::CompleteJobRequest* request,
                     v1::JobStateResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    v1::RunSummary summary = request->summary();
    wire::upgrade_text_enums(summary);  // from a worker of the release before
    if (Status c = check_enum(summary.status(), "summary.status"); !c.ok()) return c;
    if (Status c = check_text(summary.message(), "summary.message", 0, kMaxTextLength); !c.ok()) {
      return c;
    }
    if (Status c = check_enum(summary.end_reason(), "summary.end_reason"); !c.ok()) return c;
    for (const auto& [text, field] :
         {std::pair{&summary.scene(), "summary.scene"},
          std::pair{&summary.fidelity(), "summary.fidelity"},
          std::pair{&summary.time_step_fraction_from(), "summary.time_step_fraction_from"},
          std::pair{&request->worker_host(), "worker_host"}}) {
      if (Status c = check_text(*text, field, 0, kMaxNameLength); !c.ok()) return c;
    }
    if (Status c = check_numbers(summary, "summary", false); !c.ok()) return c;
    if (!std::isfinite(request->started_at())) {
      return invalid("started_at: " + text::significant(request->started_at(), 6) +
                     "; allowed: finite");
    }
    if (Status e = check_discharge_events(request->discharge_events(), summary); !e.ok()) {
      return e;
    }
    return guarded("CompleteJob", [&] {
      response->set_state(s_.store.complete(request->lease(), summary, request->worker_host(),
                                            request->started_at(), wire::now_s(),
                                            request->discharge_events()));
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status FailJob(ServerContext* context, const v1::FailJobRequest* request,
                 v1::JobStateResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    if (Status c = check_text(request->error(), "error", 1, kMaxTextLength); !c.ok()) return c;
    return guarded("FailJob", [&] {
      response->set_state(
          s_.store.fail(request->lease(), request->error(), request->retryable(), wire::now_s()));
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status PutCheckpoint(ServerContext* context, grpc::ServerReader<v1::CheckpointChunk>* reader,
                       v1::PutCheckpointResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    v1::CheckpointChunk chunk;
    if (!reader->Read(&chunk)) return invalid("the checkpoint stream holds no chunk");
    const v1::Lease lease = chunk.lease();
    if (Status c = check_lease(lease); !c.ok()) return c;
    v1::CheckpointInfo info = chunk.checkpoint();
    wire::upgrade_text_enums(info);  // from a worker of the release before
    if (Status c = check_checkpoint_info(info, s_.limits.max_checkpoint_bytes); !c.ok()) return c;
    std::string state;
    state.reserve(static_cast<std::size_t>(info.size_bytes()));
    do {
      if (chunk.data().size() > wire::kCheckpointChunkBytes) {
        return invalid("data: " + std::to_string(chunk.data().size()) +
                       " bytes in one chunk; at most " +
                       std::to_string(wire::kCheckpointChunkBytes));
      }
      if (state.size() + chunk.data().size() > static_cast<std::size_t>(info.size_bytes())) {
        return invalid("the chunks hold more than checkpoint.size_bytes (" +
                       std::to_string(info.size_bytes()) + ")");
      }
      state += chunk.data();
    } while (reader->Read(&chunk));
    if (state.size() != static_cast<std::size_t>(info.size_bytes())) {
      return invalid("the chunks hold " + std::to_string(state.size()) +
                     " bytes; checkpoint.size_bytes says " + std::to_string(info.size_bytes()));
    }
    return guarded("PutCheckpoint", [&] {
      s_.store.put_checkpoint(lease, info, state, wire::now_s());
      response->set_stored_bytes(static_cast<std::int64_t>(state.size()));
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status GetCheckpoint(ServerContext* context, const v1::GetCheckpointRequest* request,
                       grpc::ServerWriter<v1::CheckpointChunk>* writer) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    std::optional<StoredCheckpoint> stored;
    if (Status s = guarded("GetCheckpoint",
                           [&] {
                             stored = s_.store.checkpoint(request->lease());
                             return Status::OK;
                           });
        !s.ok()) {
      return s;
    }
    if (!stored) {
      return {StatusCode::NOT_FOUND,
              "job " + std::to_string(request->lease().job_id()) + " has no checkpoint"};
    }
    const std::string_view state = stored->state;
    std::size_t offset = 0;
    do {
      v1::CheckpointChunk chunk;
      if (offset == 0) *chunk.mutable_checkpoint() = stored->info;
      const std::size_t size = std::min(wire::kCheckpointChunkBytes, state.size() - offset);
      chunk.set_data(std::string(state.substr(offset, size)));
      offset += size;
      if (!writer->Write(chunk)) return {StatusCode::CANCELLED, "the worker left the stream"};
    } while (offset < state.size());
    return Status::OK;
  }

  Status ReportResume(ServerContext* context, const v1::ReportResumeRequest* request,
                      v1::JobStateResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    if (Status c =
            check_text(request->refusal(), "refusal", request->resumed() ? 0 : 1, kMaxTextLength);
        !c.ok()) {
      return c;
    }
    return guarded("ReportResume", [&] {
      s_.store.report_resume(request->lease(), request->resumed(), request->refusal(),
                             wire::now_s());
      response->set_state(v1::RUNNING);
      s_.changes.notify();
      return Status::OK;
    });
  }

  Status ReleaseJob(ServerContext* context, const v1::ReleaseJobRequest* request,
                    v1::JobStateResponse* response) override {
    if (Status a = s_.tokens.authorize(*context, Role::worker); !a.ok()) return a;
    if (Status c = check_lease(request->lease()); !c.ok()) return c;
    return guarded("ReleaseJob", [&] {
      response->set_state(s_.store.release(request->lease(), wire::now_s()));
      s_.changes.notify();
      return Status::OK;
    });
  }

 private:
  State& s_;
};

Services::Services(JobStore& store, TokenTable tokens, ServiceLimits limits)
    : state_(std::make_unique<State>(store, std::move(tokens), limits)),
      client_(std::make_unique<Client>(*state_)),
      worker_(std::make_unique<Worker>(*state_)) {}

Services::~Services() = default;

grpc::Service* Services::client_service() {
  return client_.get();
}
grpc::Service* Services::worker_service() {
  return worker_.get();
}
ChangeSignal& Services::changes() {
  return state_->changes;
}

void Services::begin_shutdown() {
  state_->shutting_down = true;
  state_->changes.notify();
}

}  // namespace server
