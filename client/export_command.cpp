#include "export_command.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "scene_file.hpp"
#include "wire/curve_csv.hpp"
#include "wire/scene_codec.hpp"

namespace hopper {
namespace {

namespace v1 = hopper::v1;
namespace fs = std::filesystem;

// Exit 1 for an unwritable directory, as every command's I/O errors (docs/cli.md).
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw WriteError("cannot write " + path.string());
}

// The job's scene, resolved, with how to reproduce the job from it.
std::string scene_file_text(const v1::JobResult& r) {
  const dem::SceneParseResult parsed = wire::parse_wire_scene(r.scene());
  if (!parsed.scene) {
    // The server validated the scene before storing it: only another schema gets here.
    std::string why;
    for (const dem::FieldError& e : parsed.errors) why += "\n#   " + e.key + ": " + e.message;
    return "# job " + std::to_string(r.job().job_id()) +
           ": this client's scene schema refuses the job's scene:" + why + "\n";
  }
  const int threads = r.has_result() ? r.result().summary().threads() : 1;
  return "# Job " + std::to_string(r.job().job_id()) + ", scene hash " + r.job().scene_hash() +
         ".\n# `hopper run scene.yaml --threads " + std::to_string(threads) +
         "` with a build of the source revision in summary.json reproduces the job to the bit" +
         (r.has_result() ? "" : " (it has no result yet; its worker's thread count decides)") +
         ".\n" + resolved_scene_yaml(*parsed.scene, wire::scene_to_keys(r.scene()));
}

// job.json, scene.yaml and, when the job has a result, summary.json (without the curve) and
// discharge.csv (the curve).
void export_job(const v1::JobResult& r, const fs::path& dir) {
  fs::create_directories(dir);
  write_file(dir / "job.json", message_json(r.job()));
  write_file(dir / "scene.yaml", scene_file_text(r));
  if (!r.has_result()) return;
  v1::Result result = r.result();
  write_file(dir / "discharge.csv", wire::curve_csv(result.summary()));
  result.mutable_summary()->clear_curve();
  write_file(dir / "summary.json", message_json(result));
}

int export_sweep(ServiceClient& client, std::int64_t sweep_id, const fs::path& dir) {
  v1::GetSweepRequest sweep_request;
  sweep_request.set_sweep_id(sweep_id);
  v1::Sweep sweep;
  grpc::Status status = client.stub->GetSweep(client.context().get(), sweep_request, &sweep);
  if (!status.ok()) return client.report_error(status, "export");
  v1::GetResultsRequest results_request;
  results_request.set_sweep_id(sweep_id);
  v1::GetResultsResponse results;
  status = client.stub->GetResults(client.context().get(), results_request, &results);
  if (!status.ok()) return client.report_error(status, "export");
  v1::GetFitRequest fit_request;
  fit_request.set_sweep_id(sweep_id);
  v1::SweepFit fit;
  status = client.stub->GetFit(client.context().get(), fit_request, &fit);
  if (!status.ok()) return client.report_error(status, "export");

  fs::create_directories(dir);
  write_file(dir / "sweep.json", message_json(sweep));
  write_file(dir / "fit.json", message_json(fit));
  std::ostringstream table;
  write_results(results, ResultsFormat::csv, table);
  write_file(dir / "results.csv", table.str());
  int with_result = 0;
  for (const v1::JobResult& r : results.results()) {
    export_job(r, dir / "jobs" / std::to_string(r.job().job_id()));
    with_result += r.has_result();
  }
  std::cout << "exported sweep " << sweep_id << " (" << results.results_size() << " jobs, "
            << with_result << " with results) to " << dir.string() << '\n';
  return 0;
}

int export_one_job(ServiceClient& client, std::int64_t job_id, const fs::path& dir) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  v1::JobResult job;
  const grpc::Status status = client.stub->GetJob(client.context().get(), request, &job);
  if (!status.ok()) return client.report_error(status, "export");
  export_job(job, dir);
  std::cout << "exported job " << job_id << (job.has_result() ? "" : " (no result yet)") << " to "
            << dir.string() << '\n';
  return 0;
}

}  // namespace

int export_command(const Connection& connection, const ExportOptions& options) {
  auto client = connect_client(connection);
  if (!client) return kExitRpc;
  try {
    return options.job ? export_one_job(*client, options.id, options.out_dir)
                       : export_sweep(*client, options.id, options.out_dir);
  } catch (const WriteError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitRpc;
  } catch (const fs::filesystem_error& e) {
    std::cerr << "error: cannot create " << e.path1().string() << ": " << e.code().message()
              << '\n';
    return kExitRpc;
  }
}

}  // namespace hopper
