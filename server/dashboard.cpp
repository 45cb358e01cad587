#include "dashboard.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "hopper/v1/service.grpc.pb.h"
#include "plot/sweep_figures.hpp"
#include "text/markup.hpp"
#include "wire/clock.hpp"
#include "wire/curve_csv.hpp"
#include "wire/job_state.hpp"
#include "wire/rpc.hpp"

namespace server {

// The page and its script, embedded at build time from server/dashboard/ (dashboard_assets.cpp).
extern const char* const kDashboardPage;
extern const char* const kDashboardScript;
extern const char* const kLoginPage;

namespace {

namespace v1 = hopper::v1;
using Stub = v1::HopperService::Stub;

constexpr const char* kSessionCookie = "hopper_session";
constexpr auto kCallDeadline = std::chrono::seconds(30);
constexpr std::size_t kMaxSessions = 10000;
constexpr int kMaxResultsPage = 1000;
constexpr int kMaxJobEventsPage = 5000;              // as GetJobEvents allows
constexpr std::size_t kMaxRequestBytes = 64 * 1024;  // a login form is a few hundred
constexpr std::size_t kCachedFigureSweeps = 8;

// The HTTP status that says what the gRPC status says.
int http_status(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return 200;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::OUT_OF_RANGE:
      return 400;
    case grpc::StatusCode::UNAUTHENTICATED:
      return 401;
    case grpc::StatusCode::PERMISSION_DENIED:
      return 403;
    case grpc::StatusCode::NOT_FOUND:
      return 404;
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::FAILED_PRECONDITION:
      return 409;
    // The service's RESOURCE_EXHAUSTED is a full disk or a limit of the server's own, not a
    // client's rate: for a reader, the server cannot answer now.
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::UNAVAILABLE:
      return 503;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return 504;
    default:
      return 500;
  }
}

// JSON text of our own answers (errors, the figure list); a message with bytes that are not UTF-8
// (a name as a client gave it) gets U+FFFD for them rather than failing the answer.
std::string json_text(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// A field of an application/x-www-form-urlencoded body, percent-decoded; nullopt when absent or
// badly encoded.
std::optional<std::string> form_field(const std::string& body, std::string_view name) {
  for (std::size_t at = 0; at <= body.size();) {
    std::size_t end = body.find('&', at);
    if (end == std::string::npos) end = body.size();
    const std::string_view pair(body.data() + at, end - at);
    if (pair.size() > name.size() && pair.starts_with(name) && pair[name.size()] == '=') {
      std::string value;
      for (std::size_t i = name.size() + 1; i < pair.size(); ++i) {
        if (pair[i] == '+') {
          value += ' ';
        } else if (pair[i] != '%') {
          value += pair[i];
        } else {
          unsigned byte = 0;
          if (i + 2 >= pair.size()) return std::nullopt;  // two hex digits must follow
          const auto [next, error] =
              std::from_chars(pair.data() + i + 1, pair.data() + i + 3, byte, 16);
          if (error != std::errc() || next != pair.data() + i + 3) return std::nullopt;
          value += static_cast<char>(byte);
          i += 2;
        }
      }
      return value;
    }
    at = end + 1;
  }
  return std::nullopt;
}

void answer_error(httplib::Response& response, int status, const std::string& message) {
  response.status = status;
  if (status == 401) response.set_header("WWW-Authenticate", "Bearer realm=\"hopper\"");
  response.set_content(json_text({{"error", message}}), "application/json");
}

// A whole-number query parameter in [low, high], or `fallback` when absent; nullopt after
// answering 400 naming the parameter, its value and the range.
std::optional<std::int64_t> query_integer(const httplib::Request& request,
                                          httplib::Response& response, const char* name,
                                          std::int64_t low, std::int64_t high,
                                          std::int64_t fallback) {
  if (!request.has_param(name)) return fallback;
  const std::string text = request.get_param_value(name);
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < low || value > high) {
    answer_error(response, 400,
                 std::string(name) + ": \"" + text.substr(0, 40) + "\"; allowed a whole number " +
                     std::to_string(low) + " to " + std::to_string(high));
    return std::nullopt;
  }
  return value;
}

std::int64_t path_id(const httplib::Request& request) {
  return std::stoll(request.matches[1]);
}

void answer_attachment(httplib::Response& response, const std::string& body,
                       const std::string& content_type, const std::string& file_name) {
  response.set_header("Content-Disposition", "attachment; filename=\"" + file_name + "\"");
  response.set_content(body, content_type);
}

}  // namespace

struct Dashboard::Impl {
  std::unique_ptr<Stub> stub;
  DashboardOptions options;
  std::unique_ptr<httplib::Server> http;
  std::thread listener;
  std::atomic<bool> listening_ended{false};
  int port = 0;

  struct Session {
    std::string token;
    double expires_at = 0;  // Unix s
  };
  std::mutex sessions_mutex;
  std::map<std::string, Session> sessions;  // by the cookie's random id

  bool secure() const { return !options.tls_cert_file.empty(); }

  // The value of the session cookie, if the request carries one.
  static std::optional<std::string> session_id_of(const httplib::Request& request) {
    const std::string cookies = request.get_header_value("Cookie");
    const std::string key = std::string(kSessionCookie) + "=";
    for (std::size_t at = 0; at < cookies.size();) {
      std::size_t end = cookies.find(';', at);
      if (end == std::string::npos) end = cookies.size();
      std::string_view cookie(cookies.data() + at, end - at);
      while (cookie.starts_with(' ')) cookie.remove_prefix(1);
      if (cookie.starts_with(key)) return std::string(cookie.substr(key.size()));
      at = end + 1;
    }
    return std::nullopt;
  }

  // The caller's token: an `Authorization: Bearer` header, else the session of a login cookie.
  // A header that is not token text is no token (gRPC would abort the call it went into).
  std::optional<std::string> token_of(const httplib::Request& request) {
    const std::string authorization = request.get_header_value("Authorization");
    constexpr std::string_view bearer = "Bearer ";
    if (authorization.starts_with(bearer)) {
      std::string token = authorization.substr(bearer.size());
      if (!wire::is_token_text(token)) return std::nullopt;
      return token;
    }
    const std::optional<std::string> id = session_id_of(request);
    if (!id) return std::nullopt;
    std::lock_guard lock(sessions_mutex);
    const auto found = sessions.find(*id);
    if (found == sessions.end()) return std::nullopt;
    if (found->second.expires_at < wire::now_s()) {
      sessions.erase(found);
      return std::nullopt;
    }
    return found->second.token;
  }

  // One call of the client service with the token and the dashboard's deadline.
  template <typename Request, typename Reply>
  grpc::Status invoke(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Reply*),
                      const std::string& token, const Request& request, Reply& reply) {
    grpc::ClientContext context;
    wire::prepare_call(context, token, kCallDeadline);
    return (stub.get()->*method)(&context, request, &reply);
  }

  // The same; on a refusal answers with its HTTP status
  // and message and returns nullopt.
  template <typename Request, typename Reply>
  std::optional<Reply> call(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                         Reply*),
                            const std::string& token, const Request& request,
                            httplib::Response& response) {
    Reply reply;
    const grpc::Status status = invoke(method, token, request, reply);
    if (!status.ok()) {
      answer_error(response, http_status(status.error_code()), status.error_message());
      return std::nullopt;
    }
    return reply;
  }

  // Whether the service takes the token as a client's: the cheapest call it answers.
  grpc::Status check_token(const std::string& token) {
    v1::ListSweepsRequest probe;
    probe.set_limit(1);
    v1::ListSweepsResponse ignored;
    return invoke(&Stub::ListSweeps, token, probe, ignored);
  }

  // The reply of one call as the answer, in JSON; with a `download` name, as a file of that name.
  template <typename Request, typename Reply>
  void answer_call(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Reply*),
                   const std::string& token, const Request& request, httplib::Response& response,
                   const std::string& download = "") {
    if (auto reply = call(method, token, request, response)) {
      if (download.empty()) {
        response.set_content(wire::message_json(*reply), "application/json");
      } else {
        answer_attachment(response, wire::message_json(*reply), "application/json", download);
      }
    }
  }

  // Registers an API route whose handler gets the caller's token; a request without one is 401.
  template <typename Handler>
  void api(const std::string& pattern, Handler handler) {
    http->Get(
        pattern, [this, handler](const httplib::Request& request, httplib::Response& response) {
          const std::optional<std::string> token = token_of(request);
          if (!token) {
            answer_error(response, 401,
                         "log in at / or send the client token as 'Authorization: Bearer TOKEN'");
            return;
          }
          handler(*token, request, response);
        });
  }

  void answer_login_page(httplib::Response& response, int status, const std::string& message) {
    std::string page = kLoginPage;
    const std::string slot = "<!-- message -->";
    page.replace(page.find(slot), slot.size(), text::escape_markup(message));
    response.status = status;
    response.set_content(page, "text/html; charset=utf-8");
  }

  std::string new_session(const std::string& token) {
    const std::string id = wire::random_id() + wire::random_id();
    const double now = wire::now_s();
    std::lock_guard lock(sessions_mutex);
    std::erase_if(sessions, [&](const auto& entry) { return entry.second.expires_at < now; });
    if (sessions.size() >= kMaxSessions) {  // the oldest login goes first
      sessions.erase(std::min_element(
          sessions.begin(), sessions.end(),
          [](const auto& a, const auto& b) { return a.second.expires_at < b.second.expires_at; }));
    }
    sessions[id] = {token, now + options.session_lifetime_s};
    return id;
  }

  // A form's POST from another site's page: refused (the cookie is SameSite=Strict already; this
  // also stops a login forged from elsewhere). Browsers send Origin with every POST.
  bool from_another_origin(const httplib::Request& request) const {
    if (!request.has_header("Origin")) return false;
    return request.get_header_value("Origin") !=
           (secure() ? "https://" : "http://") + request.get_header_value("Host");
  }

  std::string cookie(const std::string& value, double max_age_s) const {
    return std::string(kSessionCookie) + "=" + value + "; Path=/; HttpOnly; SameSite=Strict" +
           "; Max-Age=" + std::to_string(static_cast<long long>(max_age_s)) +
           (secure() ? "; Secure" : "");
  }

  // The figures of a sweep as `hopper plot` draws them, rendered: from the cache while no run
  // of the sweep has succeeded since, else drawn anew; nullopt after answering a refusal.
  struct RenderedFigure {
    std::string name, title, svg, csv;
  };
  struct FigureCacheEntry {
    std::int64_t sweep_id;
    int succeeded;  // the sweep's succeeded runs when they were drawn
    std::shared_ptr<const std::vector<RenderedFigure>> figures;
  };
  std::mutex figures_mutex;
  std::vector<FigureCacheEntry> figure_cache;  // oldest first
  std::optional<std::shared_ptr<const std::vector<RenderedFigure>>> figures_of(
      const std::string& token, std::int64_t sweep_id, httplib::Response& response);

  void routes();
  void figure_routes();
  void job_routes();
};

void Dashboard::Impl::routes() {
  http->set_payload_max_length(kMaxRequestBytes);
  http->set_exception_handler(
      [](const httplib::Request& request, httplib::Response& response, std::exception_ptr error) {
        std::string what = "unknown error";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::error("dashboard: {} {}: {}", request.method, request.path, what);
        answer_error(response, 500, "the dashboard failed on this request: " + what);
      });
  http->set_default_headers({
      {"Cache-Control", "no-store"},
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "same-origin"},  // no-referrer would make our own form's Origin "null"
      {"Content-Security-Policy",
       "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data:; "
       "frame-ancestors 'none'; form-action 'self'"},
  });

  // The page and its script need the token as every answer does: without it, the login form.
  const auto page = [this](const char* body, const char* content_type) {
    return
        [this, body, content_type](const httplib::Request& request, httplib::Response& response) {
          const std::optional<std::string> token = token_of(request);
          if (!token) {
            answer_login_page(response, 401, "");
            return;
          }
          const grpc::Status status = check_token(*token);
          if (!status.ok()) {
            answer_login_page(response, http_status(status.error_code()), status.error_message());
            return;
          }
          response.set_content(body, content_type);
        };
  };
  http->Get("/", page(kDashboardPage, "text/html; charset=utf-8"));
  http->Get("/dashboard.js", page(kDashboardScript, "text/javascript; charset=utf-8"));

  http->Post("/login", [this](const httplib::Request& request, httplib::Response& response) {
    if (from_another_origin(request)) {
      answer_login_page(response, 403, "A login from another site's page is refused.");
      return;
    }
    // From the form's body only: a token in the URL would end up in logs and histories.
    const std::optional<std::string> token = form_field(request.body, "token");
    if (!token || token->empty()) {
      answer_login_page(response, 401, "Give the client token.");
      return;
    }
    if (!wire::is_token_text(*token)) {
      answer_login_page(response, 401,
                        "That is not a token: tokens are printable ASCII without spaces.");
      return;
    }
    const grpc::Status status = check_token(*token);
    if (!status.ok()) {
      answer_login_page(response, http_status(status.error_code()),
                        status.error_code() == grpc::StatusCode::PERMISSION_DENIED
                            ? "That is a worker's token: the dashboard takes a client token."
                            : status.error_message());
      return;
    }
    response.set_header("Set-Cookie", cookie(new_session(*token), options.session_lifetime_s));
    response.set_redirect("/", 303);
  });
  http->Post("/logout", [this](const httplib::Request& request, httplib::Response& response) {
    if (const std::optional<std::string> id = session_id_of(request)) {
      std::lock_guard lock(sessions_mutex);
      sessions.erase(*id);
    }
    response.set_header("Set-Cookie", cookie("", 0));
    response.set_redirect("/", 303);
  });

  api("/api/sweeps", [this](const std::string& token, const httplib::Request& request,
                            httplib::Response& response) {
    const auto limit = query_integer(request, response, "limit", 1, 1000, 100);
    if (!limit) return;
    v1::ListSweepsRequest list;
    list.set_limit(static_cast<int>(*limit));
    if (auto reply = call(&Stub::ListSweeps, token, list, response)) {
      // The list shows names and progress; each sweep's spec comes with the sweep itself.
      for (v1::Sweep& sweep : *reply->mutable_sweeps()) sweep.clear_spec();
      response.set_content(wire::message_json(*reply), "application/json");
    }
  });
  api(R"(/api/sweeps/(\d{1,18}))", [this](const std::string& token, const httplib::Request& request,
                                          httplib::Response& response) {
    v1::GetSweepRequest get;
    get.set_sweep_id(path_id(request));
    answer_call(&Stub::GetSweep, token, get, response);
  });
  api(R"(/api/sweeps/(\d{1,18})/results)",
      [this](const std::string& token, const httplib::Request& request,
             httplib::Response& response) {
        const auto offset = query_integer(request, response, "offset", 0, 1 << 30, 0);
        if (!offset) return;
        const auto limit = query_integer(request, response, "limit", 1, kMaxResultsPage, 50);
        if (!limit) return;
        v1::GetResultsRequest get;
        get.set_sweep_id(path_id(request));
        get.set_offset(static_cast<int>(*offset));
        get.set_limit(static_cast<int>(*limit));
        get.set_omit_curves(true);
        answer_call(&Stub::GetResults, token, get, response);
      });
  for (const bool download : {false, true}) {
    api(download ? R"(/api/sweeps/(\d{1,18})/fit\.json)" : R"(/api/sweeps/(\d{1,18})/fit)",
        [this, download](const std::string& token, const httplib::Request& request,
                         httplib::Response& response) {
          v1::GetFitRequest get;
          get.set_sweep_id(path_id(request));
          // Passed on as they are: GetFit validates them, and its message names the field.
          get.set_form(request.get_param_value("form"));
          if (request.has_param("angle_threshold_fraction")) {
            const std::string text = request.get_param_value("angle_threshold_fraction");
            double fraction = 0;
            const auto [end, error] =
                std::from_chars(text.data(), text.data() + text.size(), fraction);
            if (error != std::errc() || end != text.data() + text.size()) {
              answer_error(response, 400,
                           "angle_threshold_fraction: \"" + text.substr(0, 40) +
                               "\"; allowed a number from 0.001 to 10");
              return;
            }
            get.set_angle_threshold_fraction(fraction);
          }
          get.set_include_jammed(request.get_param_value("include_jammed") == "true");
          answer_call(&Stub::GetFit, token, get, response,
                      download ? "sweep-" + std::to_string(get.sweep_id()) + "-fit.json" : "");
        });
  }
  figure_routes();
  job_routes();
}

// The figures `hopper plot` draws, of the fit GetFit reports by default (the C(Bo) form of least
// AIC, theta_c at 10% above the plateau, jammed runs left out).
void Dashboard::Impl::figure_routes() {
  api(R"(/api/sweeps/(\d{1,18})/figures)",
      [this](const std::string& token, const httplib::Request& request,
             httplib::Response& response) {
        const auto drawn = figures_of(token, path_id(request), response);
        if (!drawn) return;
        const std::string base = "/api/sweeps/" + request.matches[1].str() + "/figures/";
        nlohmann::json figures = nlohmann::json::array();
        for (const RenderedFigure& figure : **drawn) {
          figures.push_back({{"name", figure.name},
                             {"title", figure.title},
                             {"svg", base + figure.name + ".svg"},
                             {"csv", base + figure.name + ".csv"}});
        }
        response.set_content(json_text({{"figures", figures}}), "application/json");
      });
  api(R"(/api/sweeps/(\d{1,18})/figures/([a-z-]+)\.(svg|csv))",
      [this](const std::string& token, const httplib::Request& request,
             httplib::Response& response) {
        const auto drawn = figures_of(token, path_id(request), response);
        if (!drawn) return;
        const std::string name = request.matches[2];
        for (const RenderedFigure& figure : **drawn) {
          if (figure.name != name) continue;
          if (request.matches[3] == "svg") {
            response.set_content(figure.svg, "image/svg+xml");
          } else {
            answer_attachment(response, figure.csv, "text/csv", name + ".csv");
          }
          return;
        }
        answer_error(response, 404,
                     "sweep " + request.matches[1].str() + " has no figure '" + name +
                         "' (yet): see /api/sweeps/ID/figures");
      });
}

std::optional<std::shared_ptr<const std::vector<Dashboard::Impl::RenderedFigure>>>
Dashboard::Impl::figures_of(const std::string& token, std::int64_t sweep_id,
                            httplib::Response& response) {
  // The sweep first, with the caller's token: a cached figure is shown only to a reader the
  // service lets read the sweep, and the succeeded count says whether the cache is current.
  v1::GetSweepRequest get_sweep;
  get_sweep.set_sweep_id(sweep_id);
  const auto sweep = call(&Stub::GetSweep, token, get_sweep, response);
  if (!sweep) return std::nullopt;
  int succeeded = 0;
  for (const v1::StateCount& count : sweep->counts()) {
    if (count.state() == v1::SUCCEEDED) succeeded = count.jobs();
  }
  std::lock_guard lock(figures_mutex);  // one drawing at a time: each reads every run
  for (const FigureCacheEntry& entry : figure_cache) {
    if (entry.sweep_id == sweep_id && entry.succeeded == succeeded) return entry.figures;
  }
  v1::GetResultsRequest get_results;
  get_results.set_sweep_id(sweep_id);
  const auto results = call(&Stub::GetResults, token, get_results, response);
  if (!results) return std::nullopt;
  v1::GetFitRequest get_fit;  // the page's fit: the service's default choices
  get_fit.set_sweep_id(sweep_id);
  const auto fit = call(&Stub::GetFit, token, get_fit, response);
  if (!fit) return std::nullopt;
  auto rendered = std::make_shared<std::vector<RenderedFigure>>();
  for (const auto& [name, figure] : hopper::plot::sweep_figures(*results, *fit)) {
    rendered->push_back(
        {name, figure.title, hopper::plot::render_svg(figure), hopper::plot::render_csv(figure)});
  }
  std::erase_if(figure_cache, [&](const FigureCacheEntry& e) { return e.sweep_id == sweep_id; });
  if (figure_cache.size() >= kCachedFigureSweeps) figure_cache.erase(figure_cache.begin());
  figure_cache.push_back({sweep_id, succeeded, rendered});
  return rendered;
}

void Dashboard::Impl::job_routes() {
  api(R"(/api/jobs/(\d{1,18}))", [this](const std::string& token, const httplib::Request& request,
                                        httplib::Response& response) {
    v1::GetJobRequest get;
    get.set_job_id(path_id(request));
    answer_call(&Stub::GetJob, token, get, response);
  });
  api(R"(/api/jobs/(\d{1,18})/job\.json)",
      [this](const std::string& token, const httplib::Request& request,
             httplib::Response& response) {
        v1::GetJobRequest get;
        get.set_job_id(path_id(request));
        answer_call(&Stub::GetJob, token, get, response,
                    "job-" + std::to_string(get.job_id()) + ".json");
      });
  api(R"(/api/jobs/(\d{1,18})/discharge\.csv)",
      [this](const std::string& token, const httplib::Request& request,
             httplib::Response& response) {
        v1::GetJobRequest get;
        get.set_job_id(path_id(request));
        auto reply = call(&Stub::GetJob, token, get, response);
        if (!reply) return;
        if (!reply->has_result()) {
          answer_error(response, 404,
                       "job " + std::to_string(get.job_id()) + " has no result yet (it is " +
                           std::string(wire::job_state_name(reply->job().state())) +
                           "): its live M(t) is in /api/jobs/" + std::to_string(get.job_id()) +
                           "/events");
          return;
        }
        answer_attachment(response, wire::curve_csv(reply->result().summary()), "text/csv",
                          "job-" + std::to_string(get.job_id()) + "-discharge.csv");
      });
  api(R"(/api/jobs/(\d{1,18})/events)", [this](const std::string& token,
                                               const httplib::Request& request,
                                               httplib::Response& response) {
    const auto after =
        query_integer(request, response, "after", 0, std::numeric_limits<std::int64_t>::max(), 0);
    if (!after) return;
    const auto limit = query_integer(request, response, "limit", 1, kMaxJobEventsPage, 1000);
    if (!limit) return;
    v1::GetJobEventsRequest get;
    get.set_job_id(path_id(request));
    get.set_after_cursor(*after);
    get.set_limit(static_cast<int>(*limit));
    answer_call(&Stub::GetJobEvents, token, get, response);
  });
}

Dashboard::Dashboard(std::shared_ptr<grpc::Channel> client_service, const DashboardOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->stub = v1::HopperService::NewStub(client_service);
  impl_->options = options;
  if (impl_->secure()) {
    auto https = std::make_unique<httplib::SSLServer>(options.tls_cert_file.c_str(),
                                                      options.tls_key_file.c_str());
    if (!https->is_valid()) {
      throw std::runtime_error("--http: cannot use " + options.tls_cert_file + " and " +
                               options.tls_key_file +
                               " for HTTPS (not a PEM certificate and key?)");
    }
    impl_->http = std::move(https);
  } else {
    impl_->http = std::make_unique<httplib::Server>();
  }
  // Not httplib's default, SO_REUSEPORT: a second server on a busy port would share it, as gRPC's
  // would (server/main.cpp). SO_REUSEADDR alone lets a restart bind past TIME_WAIT.
  impl_->http->set_socket_options([](socket_t socket) {
    const int yes = 1;
    setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  impl_->routes();

  const std::size_t colon = options.listen.rfind(':');
  std::string host = colon == std::string::npos ? "" : options.listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  int wanted = -1;
  if (colon != std::string::npos) {
    const std::string port_text = options.listen.substr(colon + 1);
    const auto [end, error] =
        std::from_chars(port_text.data(), port_text.data() + port_text.size(), wanted);
    if (error != std::errc() || end != port_text.data() + port_text.size()) wanted = -1;
  }
  if (host.empty() || wanted < 0 || wanted > 65535) {
    throw std::runtime_error("--http: \"" + options.listen +
                             "\" is not HOST:PORT (port 0 to 65535)");
  }
  impl_->port = wanted == 0 ? impl_->http->bind_to_any_port(host)
                            : (impl_->http->bind_to_port(host, wanted) ? wanted : -1);
  if (impl_->port <= 0) {
    throw std::runtime_error("--http: cannot listen on " + options.listen +
                             " (in use, or not an address of this host)");
  }
  impl_->listener = std::thread([this] {
    impl_->http->listen_after_bind();
    impl_->listening_ended = true;
  });
}

Dashboard::~Dashboard() {
  stop();
}

int Dashboard::port() const {
  return impl_->port;
}

void Dashboard::stop() {
  if (!impl_->listener.joinable()) return;
  // httplib's stop() does nothing before its loop has started: asked again until the loop ends,
  // a stop right after the start cannot leave the join waiting for ever.
  while (!impl_->listening_ended) {
    impl_->http->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  impl_->listener.join();
}

}  // namespace server
