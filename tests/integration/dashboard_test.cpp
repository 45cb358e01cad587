// The web dashboard (`hopper-server --http`) against a real server and worker, over loopback HTTP
// and HTTPS: who may read it, that its answers are the gRPC service's to the byte, that its
// figures and files are those `hopper plot` and `hopper export` write, and where it refuses to
// listen. The page itself is driven in a real browser by tests/dashboard/browser_test.mjs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <nlohmann/json.hpp>

#include "service_support.hpp"

namespace service_test {
namespace {

using ::testing::HasSubstr;

class DashboardFixture : public ServiceFixture {
 public:
  void start_with_dashboard(std::vector<std::string> extra = {}) {
    std::filesystem::remove(dir_ / "http-port");
    extra.insert(extra.end(),
                 {"--http", "127.0.0.1:0", "--http-port-file", (dir_ / "http-port").string()});
    start_server(extra);
    ASSERT_TRUE(eventually([&] { return !slurp(dir_ / "http-port").empty(); }, 10s))
        << server_->log();
    http_port_ = std::stoi(slurp(dir_ / "http-port"));
  }

  httplib::Client http() const {
    httplib::Client client("127.0.0.1", http_port_);
    client.set_read_timeout(30, 0);
    return client;
  }

  // GET with the client token as a bearer header.
  httplib::Result get(const std::string& path, const std::string& token = kClientToken) const {
    return http().Get(path.c_str(), {{"Authorization", "Bearer " + token}});
  }

  std::string connection() const {
    return " --server " + address() + " --token-file " + (dir_ / "client.token").string();
  }

  int http_port_ = 0;
};

TEST_F(DashboardFixture, EveryAnswerNeedsAClientTokenOrTheCookieOfALogin) {
  start_with_dashboard();
  // Without a token: the page is the login form, the API a 401 that says how to authenticate.
  auto page = http().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 401);
  EXPECT_THAT(page->body, HasSubstr("name=\"token\""));
  for (const char* path : {"/api/sweeps", "/api/sweeps/1", "/api/jobs/1/discharge.csv",
                           "/api/sweeps/1/figures", "/dashboard.js"}) {
    auto answer = http().Get(path);
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 401) << path;
  }
  EXPECT_EQ(http().Get("/api/sweeps")->get_header_value("WWW-Authenticate"),
            "Bearer realm=\"hopper\"");
  EXPECT_EQ(get("/api/sweeps", "not-a-token-of-this-server")->status, 401);
  auto worker = get("/api/sweeps", kWorkerToken);
  EXPECT_EQ(worker->status, 403);
  EXPECT_THAT(worker->body, HasSubstr("worker token"));
  EXPECT_EQ(get("/api/sweeps")->status, 200);

  // A login takes the client token only, and sets a cookie scripts cannot read.
  EXPECT_EQ(
      http()
          .Post("/login", "token=not-a-token-of-this-server", "application/x-www-form-urlencoded")
          ->status,
      401);
  auto as_worker = http().Post("/login", std::string("token=") + kWorkerToken,
                               "application/x-www-form-urlencoded");
  EXPECT_EQ(as_worker->status, 403);
  EXPECT_THAT(as_worker->body, HasSubstr("worker&apos;s token"));
  auto login = http().Post("/login", std::string("token=") + kClientToken,
                           "application/x-www-form-urlencoded");
  ASSERT_TRUE(login);
  EXPECT_EQ(login->status, 303);
  const std::string set_cookie = login->get_header_value("Set-Cookie");
  EXPECT_THAT(set_cookie, HasSubstr("HttpOnly"));
  EXPECT_THAT(set_cookie, HasSubstr("SameSite=Strict"));
  EXPECT_THAT(set_cookie, ::testing::Not(HasSubstr(kClientToken)));
  const std::string cookie = set_cookie.substr(0, set_cookie.find(';'));
  const httplib::Headers with_cookie = {{"Cookie", cookie}};
  auto dashboard = http().Get("/", with_cookie);
  EXPECT_EQ(dashboard->status, 200);
  EXPECT_THAT(dashboard->body, HasSubstr("<script src=\"/dashboard.js\">"));
  EXPECT_EQ(http().Get("/dashboard.js", with_cookie)->status, 200);
  EXPECT_EQ(http().Get("/api/sweeps", with_cookie)->status, 200);
  EXPECT_EQ(http().Get("/api/sweeps", {{"Cookie", cookie + "0"}})->status, 401);

  EXPECT_THAT(set_cookie, ::testing::Not(HasSubstr("Secure")));  // plain HTTP: it would be lost

  // What gRPC cannot carry as metadata (it aborts the process on it) is no token: 401, and the
  // server goes on. A token in the URL is not read, nor a login posted from another site.
  for (const char* body :
       {"token=%01abcdefghijklmnop", "token=caf%C3%A9-0123456789abc", "token=%", "token=%zz"}) {
    auto odd = http().Post("/login", body, "application/x-www-form-urlencoded");
    ASSERT_TRUE(odd) << body;
    EXPECT_EQ(odd->status, 401) << body;
  }
  EXPECT_EQ(get("/api/sweeps", "tab\tinside-0123456789")->status, 401);
  EXPECT_EQ(get("/api/sweeps", "caf\xc3\xa9-0123456789abc")->status, 401);
  EXPECT_EQ(http()
                .Post((std::string("/login?token=") + kClientToken).c_str(), "",
                      "application/x-www-form-urlencoded")
                ->status,
            401);
  EXPECT_EQ(http()
                .Post("/login", {{"Origin", "http://elsewhere.example"}},
                      std::string("token=") + kClientToken, "application/x-www-form-urlencoded")
                ->status,
            403);
  EXPECT_TRUE(server_->running());
  EXPECT_EQ(get("/api/sweeps")->status, 200);

  // A logout ends the session on the server, whatever the browser keeps.
  EXPECT_EQ(http().Post("/logout", with_cookie, "", "application/x-www-form-urlencoded")->status,
            303);
  EXPECT_EQ(http().Get("/api/sweeps", with_cookie)->status, 401);

  // Bad input names the parameter, its value and the range; an unknown sweep is 404.
  auto bad = get("/api/sweeps?limit=abc");
  EXPECT_EQ(bad->status, 400);
  EXPECT_THAT(bad->body, HasSubstr("limit: \\\"abc\\\"; allowed a whole number 1 to 1000"));
  EXPECT_EQ(get("/api/sweeps/1/results?offset=-1")->status, 400);
  auto unknown = get("/api/sweeps/999");
  EXPECT_EQ(unknown->status, 404);
  EXPECT_THAT(unknown->body, HasSubstr("999"));
  EXPECT_EQ(get("/no/such/page")->status, 404);
  EXPECT_EQ(get("/api/sweeps/99999999999999999999")->status, 404);  // beyond any id
  EXPECT_EQ(
      http().Post("/login", std::string(100000, 'x'), "application/x-www-form-urlencoded")->status,
      413);
}

// One source of truth: each answer is the gRPC service's message as JSON, byte for byte; the
// figures are `hopper plot`'s files and M(t) is `hopper export`'s file.
TEST_F(DashboardFixture, AnswersAreTheServicesAndTheFiguresAndFilesTheClientsOwn) {
  start_with_dashboard();
  start_worker();
  v1::SweepSpec spec = seed_sweep(2);
  auto* widths = spec.add_axes();
  widths->set_key("hopper.outlet_width_m");
  for (const double width_m : {0.008, 0.01, 0.012}) widths->add_values(width_m);
  const auto submitted = submit(spec, "dashboard");
  ASSERT_EQ(submitted.jobs(), 6);
  ASSERT_TRUE(finished_within(submitted.sweep_id(), 120s)) << server_->log();
  const std::string id = std::to_string(submitted.sweep_id());

  v1::GetFitRequest fit_request;
  fit_request.set_sweep_id(submitted.sweep_id());
  v1::SweepFit fit;
  ASSERT_TRUE(client_->GetFit(call().get(), fit_request, &fit).ok());
  auto fit_answer = get("/api/sweeps/" + id + "/fit");
  ASSERT_EQ(fit_answer->status, 200) << fit_answer->body;
  EXPECT_EQ(fit_answer->body, wire::message_json(fit));
  EXPECT_EQ(fit_answer->get_header_value("Content-Type"), "application/json");
  auto fit_file = get("/api/sweeps/" + id + "/fit.json");
  EXPECT_EQ(fit_file->body, fit_answer->body);
  EXPECT_THAT(fit_file->get_header_value("Content-Disposition"), HasSubstr("attachment"));
  EXPECT_EQ(get("/api/sweeps/" + id + "/fit?form=cubic")->status, 400);

  EXPECT_EQ(get("/api/sweeps/" + id)->body, wire::message_json(sweep(submitted.sweep_id())));

  // A page of the job table: jobs 1 and 2 (from 0), without their curves.
  auto page = get("/api/sweeps/" + id + "/results?offset=1&limit=2");
  ASSERT_EQ(page->status, 200) << page->body;
  const auto rows = nlohmann::json::parse(page->body)["results"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["job"]["index"], 1);
  EXPECT_EQ(rows[1]["job"]["index"], 2);
  EXPECT_EQ(rows[0]["result"]["summary"]["curve"].size(), 0u);
  EXPECT_EQ(rows[0]["result"]["summary"]["status"], "RUN_STATUS_COMPLETED");

  const CliOutcome plotted =
      hopper_cli(dir_, "plot " + id + " --out " + (dir_ / "plots").string() + connection());
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;
  auto listed = get("/api/sweeps/" + id + "/figures");
  ASSERT_EQ(listed->status, 200);
  const auto figures = nlohmann::json::parse(listed->body)["figures"];
  ASSERT_GE(figures.size(), 2u);  // M(t) and the rate against the outlet width at least
  for (const auto& figure : figures) {
    const std::string name = figure["name"];
    const std::string svg = slurp(dir_ / "plots" / (name + ".svg"));
    ASSERT_FALSE(svg.empty()) << name << ": hopper plot did not draw it";
    EXPECT_EQ(figure["svg"], "/api/sweeps/" + id + "/figures/" + name + ".svg");
    auto single = get(figure["svg"]);
    EXPECT_EQ(single->body, svg) << name;
    EXPECT_EQ(single->get_header_value("Content-Type"), "image/svg+xml");
    EXPECT_EQ(get(figure["csv"])->body, slurp(dir_ / "plots" / (name + ".csv"))) << name;
  }
  EXPECT_EQ(get("/api/sweeps/" + id + "/figures/no-such-figure.svg")->status, 404);

  const std::int64_t job_id = results(submitted.sweep_id()).at(0).job().job_id();
  const std::string job = std::to_string(job_id);
  const CliOutcome exported = hopper_cli(
      dir_, "export --job " + job + " --out " + (dir_ / "export").string() + connection());
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  auto csv = get("/api/jobs/" + job + "/discharge.csv");
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->body, slurp(dir_ / "export" / "discharge.csv"));
  v1::GetJobRequest job_request;
  job_request.set_job_id(job_id);
  v1::JobResult job_result;
  ASSERT_TRUE(client_->GetJob(call().get(), job_request, &job_result).ok());
  EXPECT_EQ(get("/api/jobs/" + job)->body, wire::message_json(job_result));
  EXPECT_EQ(get("/api/jobs/" + job + "/job.json")->body, wire::message_json(job_result));

  // The job's events: its transitions and its progress samples (the worker sends one at least at
  // the start), as GetJobEvents gives them.
  v1::GetJobEventsRequest events_request;
  events_request.set_job_id(job_id);
  v1::GetJobEventsResponse events;
  ASSERT_TRUE(client_->GetJobEvents(call().get(), events_request, &events).ok());
  int samples = 0;
  for (const v1::Event& event : events.events()) {
    EXPECT_EQ(event.job_id(), job_id);
    samples += event.has_sample();
  }
  EXPECT_GE(samples, 1);
  EXPECT_EQ(get("/api/jobs/" + job + "/events")->body, wire::message_json(events));
  const std::string first_cursor = std::to_string(events.events(0).cursor());
  const auto after_first =
      nlohmann::json::parse(get("/api/jobs/" + job + "/events?after=" + first_cursor)->body);
  EXPECT_EQ(after_first["events"].size(), static_cast<std::size_t>(events.events_size() - 1));
}

// Thousands of jobs: the table's page is the rows asked for, whatever the sweep's size.
TEST_F(DashboardFixture, AJobTablePageOfALargeSweepHoldsItsRowsOnly) {
  start_with_dashboard();
  v1::SweepSpec spec = seed_sweep(1000);  // an axis holds at most 1000 values
  auto* widths = spec.add_axes();
  widths->set_key("hopper.outlet_width_m");
  for (const double width_m : {0.008, 0.01, 0.012}) widths->add_values(width_m);
  const auto submitted = submit(spec, "large");
  ASSERT_EQ(submitted.jobs(), 3000);
  const std::string id = std::to_string(submitted.sweep_id());
  auto last = get("/api/sweeps/" + id + "/results?offset=2990&limit=50");
  ASSERT_EQ(last->status, 200) << last->body;
  const auto rows = nlohmann::json::parse(last->body)["results"];
  ASSERT_EQ(rows.size(), 10u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i]["job"]["index"], 2990 + static_cast<int>(i));
  }
  auto first = get("/api/sweeps/" + id + "/results");  // 50 by default
  EXPECT_EQ(nlohmann::json::parse(first->body)["results"].size(), 50u);
  EXPECT_EQ(get("/api/sweeps/" + id + "/results?limit=1001")->status, 400);
  const auto sweep_answer = nlohmann::json::parse(get("/api/sweeps")->body)["sweeps"];
  ASSERT_EQ(sweep_answer.size(), 1u);
  EXPECT_EQ(sweep_answer[0]["jobs"], 3000);
  EXPECT_FALSE(sweep_answer[0].contains("spec"));  // the list leaves each spec to the sweep
}

TEST_F(DashboardFixture, RefusesPlainHttpBeyondLoopbackAndAPortInUse) {
  Process open_http({HOPPER_SERVER_BINARY, "--db", (dir_ / "other.db").string(), "--tokens",
                     (dir_ / "tokens").string(), "--listen", "127.0.0.1:0", "--http", "0.0.0.0:0"},
                    dir_ / "open.log");
  EXPECT_EQ(open_http.wait_exit(20s), 2);
  EXPECT_THAT(open_http.log(),
              HasSubstr("refusing to serve the dashboard on 0.0.0.0:0 without TLS"));

  start_with_dashboard();
  Process second({HOPPER_SERVER_BINARY, "--db", (dir_ / "other.db").string(), "--tokens",
                  (dir_ / "tokens").string(), "--listen", "127.0.0.1:0", "--http",
                  "127.0.0.1:" + std::to_string(http_port_)},
                 dir_ / "second.log");
  EXPECT_EQ(second.wait_exit(20s), 1);
  EXPECT_THAT(second.log(), HasSubstr("cannot listen on 127.0.0.1:" + std::to_string(http_port_)));
  EXPECT_EQ(get("/api/sweeps")->status, 200);  // the first one still answers
}

TEST_F(DashboardFixture, ServesHttpsWithTheServersCertificate) {
  ASSERT_TRUE(make_certificates(dir_)) << slurp(dir_ / "openssl.log");
  start_with_dashboard(
      {"--tls-cert", (dir_ / "server.crt").string(), "--tls-key", (dir_ / "server.key").string()});
  httplib::SSLClient https("localhost", http_port_);
  https.set_ca_cert_path((dir_ / "ca.crt").string().c_str());
  https.enable_server_certificate_verification(true);
  auto answer =
      https.Get("/api/sweeps", {{"Authorization", std::string("Bearer ") + kClientToken}});
  ASSERT_TRUE(answer) << httplib::to_string(answer.error());
  EXPECT_EQ(answer->status, 200);
  auto login = https.Post("/login", std::string("token=") + kClientToken,
                          "application/x-www-form-urlencoded");
  ASSERT_TRUE(login);
  EXPECT_THAT(login->get_header_value("Set-Cookie"), HasSubstr("; Secure"));
  // Plain HTTP to the same port gets no answer.
  EXPECT_FALSE(get("/api/sweeps"));
}

}  // namespace
}  // namespace service_test
