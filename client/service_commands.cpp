#include "service_commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <thread>

#include "hopper/v1/service.grpc.pb.h"
#include "number_text.hpp"
#include "sweep_file.hpp"
#include "watch_display.hpp"
#include "wire/enum_text.hpp"
#include "wire/health.hpp"
#include "wire/job_state.hpp"

namespace hopper {
namespace {

namespace v1 = hopper::v1;
using namespace std::chrono_literals;

std::string counts_text(const v1::Sweep& sweep) {
  std::string text;
  for (const auto& c : sweep.counts()) {
    if (!text.empty()) text += ", ";
    text += std::to_string(c.jobs()) + " " + wire::job_state_name(c.state());
  }
  return text;
}

// Replicates by precision: how many points stand where, e.g. "points: 3 reached, 1 pending".
std::string replicates_text(const google::protobuf::RepeatedPtrField<v1::ReplicatePoint>& points) {
  if (points.empty()) return "";
  std::map<std::string, int> by_outcome;
  for (const auto& point : points) ++by_outcome[wire::replicates_outcome_name(point.outcome())];
  std::string text = "; points: ";
  bool first = true;
  for (const auto& [outcome, count] : by_outcome) {
    text += (first ? "" : ", ") + std::to_string(count) + " " + outcome;
    first = false;
  }
  return text;
}

// Skipped seeds are the ones replicates by precision did not need.
bool all_succeeded(const v1::Sweep& sweep) {
  for (const auto& c : sweep.counts()) {
    if (c.state() != v1::SUCCEEDED && c.state() != v1::SKIPPED && c.jobs() > 0) return false;
  }
  return true;
}

// A job's parameters but its seed: the name of its point under replicates by precision.
std::string point_key(const google::protobuf::RepeatedPtrField<v1::Parameter>& parameters) {
  std::string key;
  for (const auto& p : parameters) {
    if (p.key() == "seed") continue;
    key += p.key() + '=' + text::shortest(p.value()) + ';';
  }
  return key;
}

}  // namespace

std::unique_ptr<grpc::ClientContext> ServiceClient::context(
    std::chrono::milliseconds deadline) const {
  auto c = std::make_unique<grpc::ClientContext>();
  wire::prepare_call(*c, token, deadline);
  return c;
}

std::optional<ServiceClient> connect_client(const Connection& connection) {
  if (connection.channel.address.empty()) {
    std::cerr << "error: no server: give --server HOST:PORT or set HOPPER_SERVER\n";
    return std::nullopt;
  }
  if (connection.token_file.empty()) {
    std::cerr << "error: no token: give --token-file FILE or set HOPPER_TOKEN_FILE\n";
    return std::nullopt;
  }
  try {
    ServiceClient client;
    client.token = wire::read_token_file(connection.token_file);
    client.stub = v1::HopperService::NewStub(wire::make_channel(connection.channel));
    client.tls = !connection.channel.tls_ca_file.empty();
    return client;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return std::nullopt;
  }
}

int health_command(const Connection& connection, const std::string& service) {
  if (connection.channel.address.empty()) {
    std::cerr << "error: no server: give --server HOST:PORT or set HOPPER_SERVER\n";
    return kExitRpc;
  }
  try {
    const wire::HealthAnswer answer = wire::check_health(wire::make_channel(connection.channel),
                                                         service, std::chrono::seconds(5));
    if (!answer.call.ok()) {
      ServiceClient client;
      client.tls = !connection.channel.tls_ca_file.empty();
      return client.report_error(answer.call, "health");
    }
    std::cout << (answer.serving()             ? "SERVING"
                  : answer.serving_status == 2 ? "NOT_SERVING"
                                               : "UNKNOWN")
              << '\n';
    return answer.serving() ? 0 : kExitNotServing;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitRpc;
  }
}

int ServiceClient::report_error(const grpc::Status& status, const char* what) const {
  std::cerr << "error: " << what << ": " << status.error_message() << " (gRPC status "
            << status.error_code() << ")\n";
  // A TLS server closes a plain connection without a word; gRPC says only "Socket closed".
  if (!tls && status.error_code() == grpc::StatusCode::UNAVAILABLE &&
      status.error_message().find("Socket closed") != std::string::npos) {
    std::cerr << "hint: the server closed the connection at once, as a server that speaks TLS "
                 "does to a plain client; give its CA certificate with --tls-ca\n";
  }
  return kExitRpc;
}

int submit_command(const Connection& connection, const SubmitOptions& options,
                   std::int64_t* sweep_id) {
  const SweepFileResult file = read_sweep_file(options.sweep_path);
  for (const std::string& w : file.warnings) std::cerr << "warning: " << w << '\n';
  if (!file.spec) {
    for (const std::string& e : file.errors) std::cerr << "error: " << e << '\n';
    return kExitInvalid;
  }
  return submit_sweep_spec(connection, *file.spec, options, sweep_id);
}

int submit_sweep_spec(const Connection& connection, const v1::SweepSpec& spec,
                      const SubmitOptions& options, std::int64_t* sweep_id) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  v1::SubmitSweepRequest request;
  request.set_request_id(options.request_id.empty() ? wire::random_id() : options.request_id);
  *request.mutable_sweep() = spec;
  request.set_force(options.force);
  v1::SubmitSweepResponse response;
  grpc::Status status;
  // The request id makes a retry safe: a submission that reached the server is not doubled.
  for (int attempt = 0; attempt < 5; ++attempt) {
    status = client->stub->SubmitSweep(client->context().get(), request, &response);
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500 << attempt));
  }
  if (!status.ok()) return client->report_error(status, "submit");
  if (sweep_id) *sweep_id = response.sweep_id();
  if (options.json) {
    nlohmann::ordered_json j = {{"sweep_id", response.sweep_id()},
                                {"jobs", response.jobs()},
                                {"from_cache", response.from_cache()},
                                {"request_id", request.request_id()}};
    std::cout << j.dump() << '\n';
  } else {
    std::cout << "sweep " << response.sweep_id() << ": " << response.jobs() << " jobs";
    if (spec.has_replicates()) {
      const v1::Replicates replicates = wire::effective_replicates(spec.replicates());
      const int seeds = replicates.max_seeds();
      std::cout << " (" << response.jobs() / seeds << " points, up to " << seeds
                << " seeds each; seeds beyond " << replicates.min_seeds()
                << " are held until their point needs them)";
    }
    if (response.from_cache() > 0)
      std::cout << " (" << response.from_cache() << " reuse earlier results)";
    std::cout << (response.already_submitted() ? ", submitted before" : "") << '\n';
  }
  return 0;
}

int watch_command(const Connection& connection, std::int64_t sweep_id) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  std::map<std::int64_t, v1::Job> jobs;
  {
    v1::ListJobsRequest request;
    request.set_sweep_id(sweep_id);
    v1::ListJobsResponse response;
    const grpc::Status status = client->stub->ListJobs(client->context().get(), request, &response);
    if (!status.ok()) return client->report_error(status, "watch");
    for (const auto& job : response.jobs()) jobs[job.job_id()] = job;
  }
  WatchDisplay display(jobs, isatty(STDOUT_FILENO) == 1, std::cout);
  std::int64_t cursor = 0;
  auto failing_since = std::chrono::steady_clock::now();
  while (true) {
    v1::WatchSweepRequest request;
    request.set_sweep_id(sweep_id);
    request.set_after_cursor(cursor);
    auto context = client->context(std::chrono::hours(24 * 7));
    auto reader = client->stub->WatchSweep(context.get(), request);
    v1::Event event;
    while (reader->Read(&event)) {
      cursor = event.cursor();
      failing_since = std::chrono::steady_clock::now();
      display.on_event(event);
    }
    const grpc::Status status = reader->Finish();
    if (status.ok()) break;
    const bool retry = status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                       status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED;
    if (!retry || std::chrono::steady_clock::now() - failing_since > 5min) {
      return client->report_error(status, "watch");
    }
    std::cerr << "watch: " << status.error_message() << "; reconnecting from event " << cursor
              << '\n';
    std::this_thread::sleep_for(1s);
  }
  v1::GetSweepRequest request;
  request.set_sweep_id(sweep_id);
  v1::Sweep sweep;
  const grpc::Status status = client->stub->GetSweep(client->context().get(), request, &sweep);
  if (!status.ok()) return client->report_error(status, "watch");
  display.finish();
  std::cout << "sweep " << sweep_id << " finished: " << counts_text(sweep)
            << replicates_text(sweep.replicate_points()) << '\n';
  return all_succeeded(sweep) ? 0 : kExitWatchedFailure;
}

std::optional<v1::GetResultsResponse> fetch_results(const Connection& connection,
                                                    std::int64_t sweep_id, const char* command) {
  auto client = connect_client(connection);
  if (!client) return std::nullopt;
  v1::GetResultsRequest request;
  request.set_sweep_id(sweep_id);
  v1::GetResultsResponse response;
  const grpc::Status status = client->stub->GetResults(client->context().get(), request, &response);
  if (!status.ok()) {
    client->report_error(status, command);
    return std::nullopt;
  }
  return response;
}

int results_command(const Connection& connection, std::int64_t sweep_id, ResultsFormat format) {
  const auto fetched = fetch_results(connection, sweep_id, "results");
  if (!fetched) return kExitRpc;
  write_results(*fetched, format, std::cout);
  return 0;
}

void write_results(const v1::GetResultsResponse& response, ResultsFormat format,
                   std::ostream& out) {
  std::vector<std::string> axis_keys;
  if (!response.results().empty()) {
    for (const auto& p : response.results(0).job().parameters()) axis_keys.push_back(p.key());
  }
  std::map<std::string, const v1::ReplicatePoint*> points;
  for (const auto& point : response.replicate_points()) {
    points[point_key(point.parameters())] = &point;
  }
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& r : response.results()) {
    const v1::Job& job = r.job();
    const v1::RunSummary& s = r.result().summary();
    nlohmann::ordered_json row;
    row["job_id"] = job.job_id();
    row["index"] = job.index();
    for (const auto& p : job.parameters()) row[p.key()] = parameter_json(p.key(), p.value());
    row["state"] = wire::job_state_name(job.state());
    const bool has = r.has_result();
    auto optional_number = [&](bool present, double value) {
      return present ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
    };
    row["status"] =
        has ? nlohmann::ordered_json(wire::enum_text(s.status())) : nlohmann::ordered_json(nullptr);
    row["discharge_rate_kg_s"] =
        optional_number(has && s.has_discharge_rate_kg_s(), s.discharge_rate_kg_s());
    row["discharge_rate_standard_error_kg_s"] = optional_number(
        has && s.has_discharge_rate_standard_error_kg_s(), s.discharge_rate_standard_error_kg_s());
    row["bulk_density_kg_m3"] =
        optional_number(has && s.bulk_density_kg_m3() > 0, s.bulk_density_kg_m3());
    // How far a jammed run got before its arch formed, as a fraction of the filled mass.
    row["discharged_fraction"] =
        optional_number(has && s.filled_mass_kg() > 0,
                        s.discharged_mass_kg() / std::max(s.filled_mass_kg(), 1e-300));
    row["bond_number"] = optional_number(job.has_values(), job.values().bond_number());
    row["wall_s"] = optional_number(has, s.wall_s());
    row["attempts"] = job.attempts();
    row["from_cache"] = job.from_cache();
    row["scene_hash"] = job.scene_hash();
    row["error"] = job.last_error();
    if (!points.empty()) {
      const auto point = points.find(point_key(job.parameters()));
      const bool known = point != points.end();
      row["replicates"] =
          known ? nlohmann::ordered_json(wire::replicates_outcome_name(point->second->outcome()))
                : nlohmann::ordered_json(nullptr);
      row["replicates_relative_ci95"] = optional_number(known && point->second->has_relative_ci95(),
                                                        known ? point->second->relative_ci95() : 0);
    }
    rows.push_back(std::move(row));
  }
  if (format == ResultsFormat::json) {
    out << rows.dump(2) << '\n';
    return;
  }
  std::vector<std::string> columns = {"job_id", "index"};
  columns.insert(columns.end(), axis_keys.begin(), axis_keys.end());
  // The resolved Bond number says something of its own only where no axis gives it already.
  const bool bond_number_is_an_axis =
      std::find(axis_keys.begin(), axis_keys.end(), "liquid.bond_number") != axis_keys.end();
  for (const char* c :
       {"state", "status", "discharge_rate_kg_s", "discharge_rate_standard_error_kg_s",
        "bulk_density_kg_m3", "discharged_fraction", "bond_number", "wall_s", "attempts",
        "from_cache", "scene_hash"}) {
    if (bond_number_is_an_axis && std::string_view(c) == "bond_number") continue;
    columns.push_back(c);
  }
  if (!points.empty()) {
    columns.push_back("replicates");
    columns.push_back("replicates_relative_ci95");
  }
  auto cell = [&](const nlohmann::ordered_json& row, const std::string& column) -> std::string {
    const auto& v = row[column];
    if (v.is_null()) return format == ResultsFormat::csv ? "" : "-";
    if (v.is_string()) {
      const std::string text = v.get<std::string>();
      return format == ResultsFormat::table && column == "scene_hash" ? text.substr(0, 12) : text;
    }
    if (v.is_number_float()) {
      return format == ResultsFormat::csv ? nlohmann::json(v.get<double>()).dump()
                                          : text::significant(v.get<double>(), 4);
    }
    return v.dump();
  };
  if (format == ResultsFormat::csv) {
    for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c];
    out << '\n';
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < columns.size(); ++c)
        out << (c ? "," : "") << cell(row, columns[c]);
      out << '\n';
    }
    return;
  }
  std::vector<std::size_t> width(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    width[c] = columns[c].size();
    for (const auto& row : rows) width[c] = std::max(width[c], cell(row, columns[c]).size());
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    out << (c ? "  " : "") << columns[c] << std::string(width[c] - columns[c].size(), ' ');
  }
  out << '\n';
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::string text = cell(row, columns[c]);
      out << (c ? "  " : "") << text << std::string(width[c] - text.size(), ' ');
    }
    out << '\n';
  }
  if (!response.replicate_points().empty()) out << "\nreplicates by precision:\n";
  for (const auto& point : response.replicate_points()) {
    out << "  point " << point.point() << " [" << parameters_text(point.parameters())
        << "]: " << wire::replicates_outcome_name(point.outcome()) << ", " << point.seeds_ended()
        << " seeds ended, " << point.rates() << " with a rate";
    if (point.has_relative_ci95()) {
      out << ", mean " << text::significant(point.mean_rate_kg_s(), 4) << " kg/s +-"
          << text::significant(100 * point.relative_ci95(), 3) << "% (95%)";
    }
    out << '\n';
  }
}

int cancel_command(const Connection& connection, std::int64_t sweep_id) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  v1::CancelSweepRequest request;
  request.set_sweep_id(sweep_id);
  v1::Sweep sweep;
  const grpc::Status status = client->stub->CancelSweep(client->context().get(), request, &sweep);
  if (!status.ok()) return client->report_error(status, "cancel");
  std::cout << "sweep " << sweep_id << ": cancel requested; " << counts_text(sweep)
            << " (running jobs stop at their next heartbeat)\n";
  return 0;
}

int cancel_job_command(const Connection& connection, std::int64_t job_id) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  v1::CancelJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  const grpc::Status status = client->stub->CancelJob(client->context().get(), request, &job);
  if (!status.ok()) return client->report_error(status, "cancel-job");
  std::cout << "job " << job_id << " (sweep " << job.sweep_id()
            << "): " << wire::job_state_name(job.state());
  if (job.state() == v1::RUNNING) std::cout << "; cancel requested, it stops at its next heartbeat";
  std::cout << '\n';
  return 0;
}

int sweeps_command(const Connection& connection) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  v1::ListSweepsRequest request;
  v1::ListSweepsResponse response;
  const grpc::Status status = client->stub->ListSweeps(client->context().get(), request, &response);
  if (!status.ok()) return client->report_error(status, "sweeps");
  for (const auto& s : response.sweeps()) {
    std::cout << s.sweep_id() << "  " << (s.name().empty() ? "-" : s.name()) << "  " << s.jobs()
              << " jobs: " << counts_text(s) << replicates_text(s.replicate_points())
              << (s.finished() ? "" : " (in progress)") << '\n';
  }
  return 0;
}

int jobs_command(const Connection& connection, std::int64_t sweep_id) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  v1::ListJobsRequest request;
  request.set_sweep_id(sweep_id);
  v1::ListJobsResponse response;
  const grpc::Status status = client->stub->ListJobs(client->context().get(), request, &response);
  if (!status.ok()) return client->report_error(status, "jobs");
  for (const auto& j : response.jobs()) {
    std::cout << j.job_id() << "  [" << job_parameters_text(j) << "]  "
              << wire::job_state_name(j.state()) << "  attempts " << j.attempts();
    if (j.state() == v1::RUNNING) {
      std::cout << "  " << j.worker() << " " << phase_text(j.phase()) << " "
                << text::significant(100 * j.discharged_fraction(), 3) << "%";
    }
    if (!j.last_error().empty()) std::cout << "  " << j.last_error();
    std::cout << '\n';
  }
  return 0;
}

}  // namespace hopper
