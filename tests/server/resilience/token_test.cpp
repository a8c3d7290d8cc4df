// Bearer token: with --token-file (or WINGBEAT_TOKEN) every /v1 route and /metrics needs
// "Authorization: Bearer <token>"; a missing or wrong token is 401 with WWW-Authenticate and
// changes nothing; /healthz and /readyz stay open; encoded spellings of /v1 do not slip past
// the check; the token never appears in the log.
#include "resilience_support.hpp"

#include <cstdlib>

namespace {

using namespace wbtest;
using namespace wbtest::res;

constexpr const char *kToken = "wb-test-token-3f9c61d0e2";

// 401 with a Bearer challenge (and a problem document unless the request was a HEAD)
void expect_401(const httplib::Result &r, const std::string &what, bool with_body = true) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 401) << r->body.substr(0, 300);
  EXPECT_EQ(r->get_header_value("WWW-Authenticate").rfind("Bearer", 0), 0u)
      << "WWW-Authenticate: '" << r->get_header_value("WWW-Authenticate") << "'";
  if (with_body) {
    EXPECT_TRUE(problem_of(r).is_object()) << r->get_header_value("Content-Type");
  }
}

void expect_not_ok(const RawReply &r, const std::string &what) {
  EXPECT_TRUE(r.status() == 401 || r.status() == 404 || r.status() == 400 || r.status() == 0)
      << what << ": " << r.bytes.substr(0, 300);
}

// the checks shared by both ways of configuring the token
void expect_token_enforced(const ServerProcess &srv) {
  auto anon = client_for(srv);
  auto wrong = client_for(srv, std::string(kToken) + "x");
  auto prefix = client_for(srv, std::string(kToken).substr(0, 10));
  auto good = client_for(srv, kToken);

  // open without a token
  for (const char *p : {"/healthz", "/readyz"}) {
    const auto r = anon->Get(p);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << p;
  }
  // refused without or with a wrong token
  for (const char *p : {"/v1", "/v1/runs", "/v1/runs/1", "/v1/presets", "/v1/schemas/run_spec",
                        "/v1/sweeps", "/metrics"}) {
    expect_401(anon->Get(p), std::string("no token GET ") + p);
    expect_401(wrong->Get(p), std::string("wrong token GET ") + p);
    expect_401(prefix->Get(p), std::string("token prefix GET ") + p);
  }
  expect_401(anon->Head("/v1/runs"), "HEAD without token", false);
  expect_401(post_json(*anon, "/v1/runs", small_spec()), "POST without token");
  expect_401(post_json(*wrong, "/v1/runs", small_spec()), "POST wrong token");
  expect_401(anon->Post("/v1/runs/1/cancel"), "cancel without token");
  httplib::Headers basic = {{"Authorization", std::string("Basic ") + kToken}};
  expect_401(anon->Get("/v1/runs", basic), "Basic scheme");
  httplib::Headers bare = {{"Authorization", kToken}};
  expect_401(anon->Get("/v1/runs", bare), "no scheme");
  httplib::Headers empty = {{"Authorization", "Bearer "}};
  expect_401(anon->Get("/v1/runs", empty), "empty bearer");

  // encoded or roundabout spellings of a protected path
  for (const char *t :
       {"/%76%31/runs", "/v1%2fruns", "/%2fv1/runs", "//v1/runs", "/healthz/../v1/runs",
        "/readyz/..%2fv1%2fruns", "/%6detrics", "/./v1/runs"})
    expect_not_ok(raw_http(srv.port(), raw_get(t)), t);

  // accepted with the right token
  for (const char *p : {"/v1", "/v1/runs", "/v1/presets", "/metrics"}) {
    const auto r = good->Get(p);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << p << " " << r->body.substr(0, 200);
  }
  const std::int64_t id = submit_run(*good, small_spec());
  EXPECT_GT(id, 0);
  // none of the refused submissions created a run
  const auto states = run_states(*good);
  EXPECT_EQ(states.size(), 1u);
  EXPECT_EQ(srv.log_text().find(kToken), std::string::npos) << "the token is in the log";
}

TEST(Token, FileTokenGuardsV1AndMetrics) {
  TempDir dir("wb-tok");
  const fs::path file = dir.path / "token";
  std::ofstream(file) << kToken << "\n";
  ServerProcess srv(dir.path / "data", {"--token-file", file.string(), "--workers", "1"});
  expect_token_enforced(srv);
}

TEST(Token, EnvironmentTokenGuardsV1AndMetrics) {
  TempDir dir("wb-tok");
  ::setenv("WINGBEAT_TOKEN", kToken, 1);
  std::unique_ptr<ServerProcess> srv;
  try {
    srv = std::make_unique<ServerProcess>(dir.path, std::vector<std::string>{"--workers", "1"});
  } catch (...) {
    ::unsetenv("WINGBEAT_TOKEN");
    throw;
  }
  ::unsetenv("WINGBEAT_TOKEN");
  expect_token_enforced(*srv);
}

TEST(Token, UnreadableTokenFileRefusesToStart) {
  TempDir dir("wb-tok");
  const fs::path empty = dir.path / "empty-token";
  std::ofstream(empty) << "";
  for (const fs::path &f : {empty, dir.path / "missing-token"})
    EXPECT_THROW(ServerProcess(dir.path / "data", {"--token-file", f.string()}), std::runtime_error)
        << f;
}

// No internal column, boot id or server path in what the API answers about a finished run.
TEST(Exposure, RunDocumentsHoldNoInternalState) {
  TempDir dir("wb-exp");
  ServerProcess srv(dir.path, {"--workers", "1"});
  auto c = client_for(srv);
  const std::int64_t id = submit_run(*c, small_spec());
  ASSERT_TRUE(wait_until([&] { return run_status(*c, id) == "succeeded"; }, 120));
  const std::string boot = db_text(dir.path, "SELECT id FROM boots");
  ASSERT_FALSE(boot.empty());
  const std::string run = "/v1/runs/" + std::to_string(id);
  for (const std::string &p : {run, std::string("/v1/runs"), run + "/result", run + "/artifacts",
                               std::string("/metrics"), std::string("/readyz")}) {
    const auto r = c->Get(p.c_str());
    ASSERT_EQ(status_of(r), 200) << p;
    for (const std::string &secret :
         {std::string("lease_owner"), std::string("lease_expires"), std::string("resolved_json"),
          std::string("idempotency_key"), boot, dir.path.string(), std::string("/nonexistent")})
      EXPECT_EQ(r->body.find(secret), std::string::npos) << p << " shows '" << secret << "'";
  }
}

} // namespace
