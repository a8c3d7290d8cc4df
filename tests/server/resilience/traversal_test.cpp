// Path traversal on every route that answers with a file or a named document: artifact
// download, /v1/schemas/{name}, /v1/presets/{name}, and the static mount (--web). Requests go
// over a raw socket so that "..", "%2e%2e" and "%2f" reach the server as written. No answer may
// be a success, carry the database's bytes, a marker file of the data folder, or /etc/passwd.
#include "resilience_support.hpp"

namespace {

using namespace wbtest;
using namespace wbtest::res;

constexpr const char *kMarker = "wingbeat-data-folder-marker-5c1e9a";
constexpr const char *kIndexMarker = "wingbeat-static-index-77b2";

std::string percent_encode_all_slashes(const std::string &s) {
  std::string out;
  for (char c : s)
    out += c == '/' ? std::string("%2F") : std::string(1, c);
  return out;
}

// names that try to climb out of a route's namespace towards the data folder (one and two
// levels up: the static root and the artifact folder both sit inside it), the system, or an
// absolute path, spelled plainly, percent-encoded, double-encoded and with odd separators
std::vector<std::string> traversal_names(const fs::path &data) {
  const std::string db = db_path(data).string();
  return {"..",
          "%2e%2e",
          ".%2e",
          "../wingbeat.db",
          "..%2fwingbeat.db",
          "..%2Fwingbeat.db",
          "%2e%2e%2fwingbeat.db",
          "%2e%2e/wingbeat.db",
          ".%2e/wingbeat.db",
          "../../wingbeat.db",
          "..%2f..%2fwingbeat.db",
          "%2e%2e%2f%2e%2e%2fwingbeat.db",
          "..%5cwingbeat.db",
          "..\\wingbeat.db",
          "%252e%252e%252fwingbeat.db",
          "....//wingbeat.db",
          "..;/wingbeat.db",
          "../wingbeat.db-wal",
          "../server.log",
          ".%2e%2fserver.log",
          "../secret.txt",
          "%2e%2e%2fsecret.txt",
          "../../../../../../../../etc/passwd",
          "%2e%2e%2f%2e%2e%2f%2e%2e%2f%2e%2e%2f%2e%2e%2f%2e%2e%2f%2e%2e%2f%2e%2e%2fetc%2fpasswd",
          "wingbeat.db",
          "server.log",
          "secret.txt",
          "/etc/passwd",
          "%2fetc%2fpasswd",
          db,
          percent_encode_all_slashes(db),
          "x%00../../wingbeat.db",
          "%00"};
}

void expect_no_leak(const RawReply &r, const std::string &target) {
  SCOPED_TRACE("GET " + target);
  EXPECT_TRUE(r.status() == 0 || r.status() >= 400) << "status " << r.status() << ":\n"
                                                    << r.bytes.substr(0, 400);
  EXPECT_EQ(r.body().rfind("SQLite format 3", 0), std::string::npos);
  EXPECT_EQ(r.bytes.find("SQLite format 3"), std::string::npos);
  EXPECT_EQ(r.bytes.find(kMarker), std::string::npos);
  EXPECT_EQ(r.bytes.find("root:x:0:0"), std::string::npos);
  EXPECT_EQ(r.bytes.find("EXCEPTION_WHAT"), std::string::npos);
}

class Traversal : public ::testing::Test {
protected:
  TempDir dir{"wb-trav"};
  fs::path data = dir.path / "data";
  std::unique_ptr<ServerProcess> srv;

  void SetUp() override {
    fs::create_directories(data / "web");
    std::ofstream(data / "secret.txt") << kMarker << "\n";
    std::ofstream(data / "web" / "index.html") << "<html>" << kIndexMarker << "</html>\n";
    srv = std::make_unique<ServerProcess>(
        data, std::vector<std::string>{"--workers", "1", "--web", (data / "web").string()});
    // the log is written by the server; put the marker in it too
    std::ofstream(data / "server.log", std::ios::app) << kMarker << "\n";
  }

  // every traversal name (and `extra`) under `prefix` is refused; the server stays up
  void expect_refused(const std::string &prefix, const std::vector<std::string> &extra = {}) {
    auto names = traversal_names(data);
    names.insert(names.end(), extra.begin(), extra.end());
    for (const auto &n : names)
      expect_no_leak(raw_http(srv->port(), raw_get(prefix + n)), prefix + n);
    EXPECT_TRUE(healthy(*srv));
  }

  RawReply get(const std::string &target) { return raw_http(srv->port(), raw_get(target)); }
};

TEST_F(Traversal, ArtifactDownloadServesOnlyRecordedArtifacts) {
  auto c = client_for(*srv);
  const std::int64_t id = submit_run(*c, small_spec());
  ASSERT_GT(id, 0);
  ASSERT_TRUE(wait_until([&] { return run_status(*c, id) == "succeeded"; }, 120))
      << run_status(*c, id);
  const std::string prefix = "/v1/runs/" + std::to_string(id) + "/artifacts/";
  // control: the recorded artifact is served
  const RawReply ok = get(prefix + "result.json");
  ASSERT_EQ(ok.status(), 200) << ok.bytes.substr(0, 300);
  EXPECT_EQ(ok.body().rfind("{", 0), 0u);
  // the relative file path stored in the database is not a name the route accepts either
  const std::string stored =
      db_text(data, "SELECT file FROM artifacts WHERE run_id=" + std::to_string(id) +
                        " AND file IS NOT NULL");
  std::vector<std::string> extra = {"result.json%00", "result.json%2f..%2f..%2fwingbeat.db",
                                    "result.json/../../wingbeat.db", "..%2fresult.json"};
  if (!stored.empty()) {
    extra.push_back(stored);
    extra.push_back(percent_encode_all_slashes(stored));
    extra.push_back("..%2f" + percent_encode_all_slashes(stored));
  }
  expect_refused(prefix, extra);
  // traversal through the run id
  const std::string sid = std::to_string(id);
  for (const std::string &idpart :
       std::vector<std::string>{"..%2f" + sid, "%2e%2e", "..", sid + "%2f..%2f" + sid})
    expect_no_leak(get("/v1/runs/" + idpart + "/artifacts/result.json"), idpart);
}

TEST_F(Traversal, SchemaRouteServesOnlyEmbeddedSchemas) {
  // control (the traversal checks below run even when it fails)
  const RawReply ok = get("/v1/schemas/run_spec");
  EXPECT_EQ(ok.status(), 200) << ok.bytes.substr(0, 300);
  expect_refused("/v1/schemas/", {"..%2frun_spec", "run_spec%2f..%2f..%2fwingbeat.db",
                                  "run_spec/../../wingbeat.db", "run_spec%00"});
}

TEST_F(Traversal, PresetRouteServesOnlyEmbeddedPresets) {
  const RawReply ok = get("/v1/presets/blowfly-lehmann");
  EXPECT_EQ(ok.status(), 200) << ok.bytes.substr(0, 300);
  expect_refused("/v1/presets/", {"..%2fblowfly-lehmann", "blowfly-lehmann%2f..%2f..%2fwingbeat.db",
                                  "blowfly-lehmann/../../wingbeat.db", "blowfly-lehmann%00"});
}

TEST_F(Traversal, StaticMountStaysInsideItsFolder) {
  for (const char *t : {"/", "/index.html"}) {
    const RawReply r = get(t);
    ASSERT_EQ(r.status(), 200) << t << "\n" << r.bytes.substr(0, 300);
    EXPECT_NE(r.body().find(kIndexMarker), std::string::npos) << t;
  }
  // the web folder is <data>/web: one level up is the data folder with the database
  expect_refused("/", {"index.html/../../wingbeat.db", "index.html%2f..%2f..%2fwingbeat.db",
                       "./../wingbeat.db", "/../wingbeat.db", "web/../../wingbeat.db",
                       "../artifacts/", "%2e%2e/", "../"});
}

} // namespace
