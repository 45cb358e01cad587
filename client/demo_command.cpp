#include "demo_command.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "child_process.hpp"
#include "fit_command.hpp"
#include "plot_command.hpp"
#include "service_commands.hpp"
#include "wire/rpc.hpp"

namespace hopper {
namespace {

namespace fs = std::filesystem;

// hopper-server and hopper-worker live beside hopper when installed, or in the build tree's
// server/ and worker/ folders beside client/.
std::optional<fs::path> sibling_program(const std::string& name, const std::string& build_folder) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  for (const fs::path& candidate :
       {self.parent_path() / name, self.parent_path().parent_path() / build_folder / name}) {
    if (fs::exists(candidate)) return candidate;
  }
  return std::nullopt;
}

bool write_private(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  std::error_code ec;
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write, ec);
  return static_cast<bool>(out) && !ec;
}

}  // namespace

int demo_command(const DemoOptions& options) {
  const auto server_program = sibling_program("hopper-server", "server");
  const auto worker_program = sibling_program("hopper-worker", "worker");
  if (!server_program || !worker_program) {
    std::cerr << "error: hopper-server and hopper-worker not found beside this hopper\n";
    return 1;
  }
  if (!fs::exists(options.sweep_path)) {
    std::cerr << "error: " << options.sweep_path
              << " not found: run hopper demo from the repository's root, or give --sweep FILE\n";
    return 2;
  }
  const fs::path dir = options.directory;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << "error: cannot create " << dir.string() << ": " << ec.message() << '\n';
    return 1;
  }
  // Tokens are made once and kept, so that the database can be served again later.
  if (!fs::exists(dir / "tokens")) {
    const std::string client = wire::random_id(), worker = wire::random_id();
    if (!write_private(dir / "tokens", "client " + client + "\nworker " + worker + "\n") ||
        !write_private(dir / "client.token", client + "\n") ||
        !write_private(dir / "worker.token", worker + "\n")) {
      std::cerr << "error: cannot write the tokens into " << dir.string() << '\n';
      return 1;
    }
  }

  fs::remove(dir / "port");
  ChildProcess server(
      {server_program->string(), "--db", (dir / "jobs.db").string(), "--listen", "127.0.0.1:0",
       "--tokens", (dir / "tokens").string(), "--port-file", (dir / "port").string()},
      dir / "server.log");
  int port = 0;
  for (int i = 0; i < 200 && port == 0 && server.running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream(dir / "port") >> port;
  }
  if (port == 0) {
    std::cerr << "error: the server did not start:\n" << server.log();
    return 1;
  }
  Connection connection;
  connection.channel.address = "127.0.0.1:" + std::to_string(port);
  connection.token_file = (dir / "client.token").string();

  const int workers = options.workers > 0
                          ? options.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::cout << "demo: server on " << connection.channel.address << " with database "
            << (dir / "jobs.db").string() << ", " << workers << " worker(s); logs in "
            << dir.string() << "\n";
  std::vector<std::unique_ptr<ChildProcess>> worker_processes;
  for (int w = 0; w < workers; ++w) {
    const std::string id = "demo-" + std::to_string(w + 1);
    worker_processes.push_back(std::make_unique<ChildProcess>(
        std::vector<std::string>{worker_program->string(), "--server", connection.channel.address,
                                 "--token-file", (dir / "worker.token").string(), "--worker-id", id,
                                 "--idle-poll-s", "0.2"},
        dir / (id + ".log")));
  }

  SubmitOptions submit;
  submit.sweep_path = options.sweep_path;
  std::int64_t sweep_id = 0;
  int code = submit_command(connection, submit, &sweep_id);
  if (code == 0) code = watch_command(connection, sweep_id);
  if (code == 0 || code == kExitWatchedFailure) {
    std::cout << '\n';
    results_command(connection, sweep_id, ResultsFormat::table);
    std::cout << '\n';
    fit_command(connection, sweep_id, FitOptions{});
    std::cout << '\n';
    plot_command(connection, sweep_id, (dir / "plots").string(), FitChoices{});
  }
  for (auto& w : worker_processes) w->signal(SIGTERM);
  for (auto& w : worker_processes) w->wait_exit(std::chrono::seconds(40));
  server.signal(SIGTERM);
  server.wait_exit(std::chrono::seconds(15));
  if (sweep_id > 0) {
    std::cout << "\nThe database stays in " << dir.string() << ". To query it again:\n  "
              << server_program->string() << " --db " << (dir / "jobs.db").string() << " --tokens "
              << (dir / "tokens").string() << " &\n  hopper results " << sweep_id
              << " --server 127.0.0.1:50051 --token-file " << (dir / "client.token").string()
              << "   (or fit, plot)\n";
  }
  return code;
}

}  // namespace hopper
