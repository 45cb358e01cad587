// Who holds a TCP port: read from Linux's /proc, so that a server that cannot bind can say which
// process is already listening there.
#pragma once

#include <optional>
#include <string>

namespace server {

// "pid 1234 (hopper-server)" for the process listening on the TCP port (IPv4 or IPv6), if one is
// and this user may see its descriptors; nullopt otherwise.
std::optional<std::string> process_listening_on(int port);

// The port of a "HOST:PORT" or "[V6]:PORT" address; nullopt if it has none.
std::optional<int> port_of_address(const std::string& address);

}  // namespace server
