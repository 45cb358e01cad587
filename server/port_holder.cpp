#include "port_holder.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace server {
namespace {

constexpr const char* kListenState = "0A";  // TCP_LISTEN in /proc/net/tcp's "st" column

// Socket inodes listening on the port, from /proc/net/tcp and /proc/net/tcp6.
std::vector<std::string> listening_inodes(int port) {
  std::vector<std::string> inodes;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // the column names
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
      fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >>
          timeout >> inode;
      const std::size_t colon = local.rfind(':');
      if (!fields || state != kListenState || colon == std::string::npos) continue;
      if (std::stoi(local.substr(colon + 1), nullptr, 16) == port) inodes.push_back(inode);
    }
  }
  return inodes;
}

}  // namespace

std::optional<std::string> process_listening_on(int port) {
  const std::vector<std::string> inodes = listening_inodes(port);
  if (inodes.empty()) return std::nullopt;
  std::error_code error;
  for (const auto& process : std::filesystem::directory_iterator("/proc", error)) {
    const std::string pid = process.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    try {
      for (const auto& fd : std::filesystem::directory_iterator(process.path() / "fd")) {
        std::error_code link_error;
        const std::string target = std::filesystem::read_symlink(fd.path(), link_error).string();
        for (const std::string& inode : inodes) {
          if (target != "socket:[" + inode + "]") continue;
          std::string name;
          std::ifstream comm(process.path() / "comm");
          std::getline(comm, name);
          return "pid " + pid + (name.empty() ? "" : " (" + name + ")");
        }
      }
    } catch (const std::filesystem::filesystem_error&) {
      // Another user's process, or one that exited while we looked: not the one we can name.
    }
  }
  return "a process this user cannot see";
}

std::optional<int> port_of_address(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon + 1 == address.size()) return std::nullopt;
  const std::string digits = address.substr(colon + 1);
  if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 5) {
    return std::nullopt;
  }
  return std::stoi(digits);
}

}  // namespace server
