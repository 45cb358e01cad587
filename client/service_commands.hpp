// The client's commands against a hopper-server: submit, watch, results, cancel, cancel-job,
// sweeps, jobs.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "hopper/v1/service.grpc.pb.h"
#include "wire/rpc.hpp"

namespace hopper {

struct Connection {
  wire::ChannelOptions channel;  // --server (HOPPER_SERVER), --tls-ca, --tls-server-name
  std::string token_file;        // --token-file (HOPPER_TOKEN_FILE)
};

// A connected client-service stub with the caller's token.
struct ServiceClient {
  std::string token;
  std::unique_ptr<hopper::v1::HopperService::Stub> stub;
  bool tls = false;  // the channel speaks TLS (--tls-ca)
  // A call context carrying the token and a deadline.
  std::unique_ptr<grpc::ClientContext> context(
      std::chrono::milliseconds deadline = std::chrono::seconds(30)) const;
  // Prints a refused or failed call on stderr (naming `what`, the command); returns exit code 1.
  int report_error(const grpc::Status& status, const char* what) const;
};
// Prints why on stderr and returns nothing when the server or token is missing or unreadable.
std::optional<ServiceClient> connect_client(const Connection& connection);
// Every job result of a sweep; prints why (naming `command`) and returns nothing on failure.
std::optional<hopper::v1::GetResultsResponse> fetch_results(const Connection& connection,
                                                            std::int64_t sweep_id,
                                                            const char* command);

using wire::message_json;

// Exit codes (docs/cli.md): 0 success; 1 the server could not be reached or refused the call;
// 2 an invalid sweep file; 3 (health) the server answered that it is not serving; 4 (watch) the
// sweep ended with a job that did not succeed.
inline constexpr int kExitRpc = 1;
inline constexpr int kExitInvalid = 2;
inline constexpr int kExitNotServing = 3;
inline constexpr int kExitWatchedFailure = 4;

struct SubmitOptions {
  std::string sweep_path;
  bool json = false;
  bool force = false;      // rerun jobs whose scene already has a result
  std::string request_id;  // empty: a fresh random id (retries of this call reuse it)
};
// Sets *sweep_id (when given) to the submitted sweep's id.
int submit_command(const Connection& connection, const SubmitOptions& options,
                   std::int64_t* sweep_id = nullptr);
// The same for a sweep already read and checked (options.sweep_path unused).
int submit_sweep_spec(const Connection& connection, const hopper::v1::SweepSpec& spec,
                      const SubmitOptions& options, std::int64_t* sweep_id = nullptr);

int watch_command(const Connection& connection, std::int64_t sweep_id);

enum class ResultsFormat { table, csv, json };
int results_command(const Connection& connection, std::int64_t sweep_id, ResultsFormat format);
// One row per job, as `hopper results` prints it.
void write_results(const hopper::v1::GetResultsResponse& response, ResultsFormat format,
                   std::ostream& out);

int cancel_command(const Connection& connection, std::int64_t sweep_id);
// CancelJob: prints the job's state after the request.
int cancel_job_command(const Connection& connection, std::int64_t job_id);
int sweeps_command(const Connection& connection);
// Prints SERVING or NOT_SERVING (or why the call failed); needs no token. 0 when SERVING,
// kExitNotServing when the server answers otherwise, kExitRpc when it does not answer.
int health_command(const Connection& connection, const std::string& service);
int jobs_command(const Connection& connection, std::int64_t sweep_id);

}  // namespace hopper
