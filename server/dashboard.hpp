// The web dashboard (`hopper-server --http HOST:PORT`, docs/dashboard.md): a page and a JSON API
// over HTTP(S), served by cpp-httplib.
//
// Every answer comes from the client service itself, called over the server's in-process channel
// with the caller's token: the dashboard reads the same store through the same handlers, with the
// same authorisation, validation and fits as `hopper` and the Python client. It adds only what a
// browser needs: a login that sets an HttpOnly session cookie (the token stays on the server),
// the HTTP status of each gRPC status, and the sweep's figures as `hopper plot` draws them.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

namespace server {

struct DashboardOptions {
  std::string listen;  // HOST:PORT; port 0 picks a free one
  // PEM files: HTTPS when both are given, else plain HTTP (the caller allows that on loopback
  // only, as for gRPC).
  std::string tls_cert_file;
  std::string tls_key_file;
  double session_lifetime_s = 12 * 3600;  // a login's cookie lasts this long
};

class Dashboard {
 public:
  // Binds the address; throws std::runtime_error naming it when it cannot.
  Dashboard(std::shared_ptr<grpc::Channel> client_service, const DashboardOptions& options);
  ~Dashboard();  // stops serving
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  int port() const;  // the port bound
  void stop();       // answers in flight finish; new connections are refused

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace server
