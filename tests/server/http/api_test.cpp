// HTTP tests of /v1/runs against the real wingbeat-server: submission (bare spec and envelope,
// Idempotency-Key), the run resource (status, progress, attempt, times, links, summary, ETag,
// long poll, 304), validation errors with JSON-pointer paths, the 4xx statuses, result and
// artifacts (bytes match their listed size and sha256), and the run list (filters, keyset
// pages, bad cursors). Small runs only (a blowfly with 5 blades and 80 steps per cycle).
#include "http_support.hpp"

#include <algorithm>
#include <map>

namespace wbtest::api {
namespace {

class ApiRuns : public SharedServerTest {
protected:
  // submits a tiny run and waits for it to succeed; its final view
  json finished_run(const json &spec = tiny_spec()) {
    Client c = client();
    const std::int64_t id = submit(c, spec);
    if (id < 0)
      return json();
    json v = wait_terminal(c, id);
    EXPECT_EQ(v.value("status", ""), "succeeded") << v.dump().substr(0, 600);
    return v;
  }
};

TEST_F(ApiRuns, SubmitAnswers202WithLocationAndEtag) {
  Client c = client();
  const Reply r = c.post("/v1/runs", tiny_spec());
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_EQ(r.media_type(), "application/json");
  json v = r.doc();
  ASSERT_TRUE(v.contains("id"));
  const std::int64_t id = v["id"];
  EXPECT_GT(id, 0);
  EXPECT_EQ(r.header("Location"), run_path(id));
  const std::string etag = r.header("ETag");
  ASSERT_GE(etag.size(), 3u);
  EXPECT_EQ(etag.front(), '"');
  EXPECT_EQ(etag.back(), '"');
  EXPECT_FALSE(r.has_header("Idempotent-Replayed"));
  EXPECT_EQ(v["spec"], tiny_spec());
  EXPECT_EQ(v["kind"], "quasi_steady");
  EXPECT_EQ(v["preset"], "blowfly-lehmann");
  EXPECT_TRUE(v["status"] == "queued" || v["status"] == "running" || v["status"] == "succeeded")
      << v["status"];
  EXPECT_EQ(v["links"]["self"], run_path(id));
  EXPECT_EQ(v["links"]["cancel"], run_path(id) + "/cancel");
  // the Location can be followed
  EXPECT_EQ(c.get(r.header("Location")).status, 200);
  wait_terminal(c, id);
}

TEST_F(ApiRuns, RunReachesSucceededWithProgressTimesLinksAndSummary) {
  json v = finished_run();
  ASSERT_TRUE(v.is_object());
  const std::int64_t id = v["id"];
  EXPECT_EQ(v["cancel_requested"], false);
  EXPECT_EQ(v["attempt"], 1);
  EXPECT_TRUE(v["error"].is_null()) << v["error"];
  // progress {fraction, message, updated_at}
  ASSERT_TRUE(v["progress"].is_object());
  EXPECT_DOUBLE_EQ(v["progress"]["fraction"].get<double>(), 1.0);
  EXPECT_TRUE(v["progress"]["message"].is_string());
  EXPECT_TRUE(v["progress"]["updated_at"].is_string());
  // ISO 8601 UTC times with milliseconds, in order (they compare as strings)
  for (const char *k : {"created_at", "started_at", "finished_at", "updated_at"}) {
    ASSERT_TRUE(v[k].is_string()) << k << ": " << v[k];
    const std::string t = v[k];
    EXPECT_EQ(t.size(), 24u) << k << " " << t;
    EXPECT_EQ(t.back(), 'Z') << k << " " << t;
  }
  EXPECT_LE(v["created_at"].get<std::string>(), v["started_at"].get<std::string>());
  EXPECT_LE(v["started_at"].get<std::string>(), v["finished_at"].get<std::string>());
  // links of a succeeded run
  EXPECT_EQ(v["links"]["self"], run_path(id));
  EXPECT_EQ(v["links"]["result"], run_path(id) + "/result");
  EXPECT_EQ(v["links"]["artifacts"], run_path(id) + "/artifacts");
  // the summary of the engine's result
  ASSERT_TRUE(v.contains("summary") && v["summary"].is_object()) << v.dump().substr(0, 400);
  EXPECT_EQ(v["summary"]["blades"], 5);
  EXPECT_EQ(v["summary"]["steps_per_cycle"], 80);
  EXPECT_GT(v["summary"]["vertical_force_mean_N"].get<double>(), 0);
  EXPECT_GT(v["summary"]["total_power_mean_W"].get<double>(), 0);
}

TEST_F(ApiRuns, EnvelopeCarriesSpecTimeLimitAndPriority) {
  Client c = client();
  json spec = tiny_spec(6);
  const Reply r = c.post("/v1/runs", json{{"spec", spec}, {"time_limit_s", 42}, {"priority", 7}});
  ASSERT_EQ(r.status, 202) << r.body;
  json v = r.doc();
  EXPECT_EQ(v["spec"], spec);
  EXPECT_DOUBLE_EQ(v["time_limit_s"].get<double>(), 42.0);
  json done = wait_terminal(c, v["id"]);
  EXPECT_EQ(done["status"], "succeeded");
  EXPECT_EQ(done["summary"]["blades"], 6);
}

TEST_F(ApiRuns, EnvelopeErrorsNameTheirMember) {
  Client c = client();
  json spec = tiny_spec();
  expect_refused(c, "/v1/runs",
                 {
                     {"", {{"spec", spec}, {"bogus", 1}}, "/bogus"},
                     {"", {{"spec", spec}, {"time_limit_s", -1}}, "/time_limit_s"},
                     {"", {{"spec", spec}, {"time_limit_s", 1e9}}, "/time_limit_s"},
                     {"", {{"spec", spec}, {"time_limit_s", "long"}}, "/time_limit_s"},
                     {"", {{"spec", spec}, {"priority", 1000}}, "/priority"},
                     {"", {{"spec", "blowfly"}}, "/spec"},
                     {"",
                      {{"spec", {{"preset", "blowfly-lehmann"}, {"simulation", {{"blades", -5}}}}}},
                      "/spec/simulation/blades"},
                 });
}

TEST_F(ApiRuns, MatchingEtagWithoutWaitAnswers304) {
  Client c = client();
  json v = finished_run();
  const std::string path = run_path(v["id"]);
  const Reply first = c.get(path);
  ASSERT_EQ(first.status, 200);
  const std::string etag = first.header("ETag");
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(first.doc(), v);

  const Reply same = c.get(path + "?wait=0", {{"If-None-Match", etag}});
  EXPECT_EQ(same.status, 304);
  EXPECT_TRUE(same.body.empty()) << same.body.substr(0, 200);
  EXPECT_EQ(same.header("ETag"), etag);
  EXPECT_EQ(c.get(path, {{"If-None-Match", etag}}).status, 304);

  // another tag: the full document
  const Reply other = c.get(path + "?wait=0", {{"If-None-Match", "\"r0v0\""}});
  EXPECT_EQ(other.status, 200);
  EXPECT_EQ(other.header("ETag"), etag);

  // a finished run does not hold a long poll
  const auto t0 = Clock::now();
  EXPECT_EQ(c.get(path + "?wait=10", {{"If-None-Match", etag}}).status, 304);
  EXPECT_LT(seconds_since(t0), 5.0);
}

TEST_F(ApiRuns, LongPollAnswersWhenTheRunChanges) {
  Client c = client();
  const Reply r = c.post("/v1/runs", tiny_spec(7));
  ASSERT_EQ(r.status, 202);
  const std::string submitted = r.header("ETag");
  const auto t0 = Clock::now();
  const Reply polled = c.get(r.header("Location") + "?wait=20", {{"If-None-Match", submitted}});
  EXPECT_LT(seconds_since(t0), 15.0);
  EXPECT_EQ(polled.status, 200);
  EXPECT_NE(polled.header("ETag"), submitted);
  EXPECT_NE(polled.doc().value("status", ""), "queued");
  wait_terminal(c, r.doc()["id"]);
}

TEST_F(ApiRuns, BadWaitIs400) {
  Client c = client();
  const std::string path = run_path(finished_run()["id"]);
  for (const char *w : {"abc", "-1", "999", "", "99999999999999999999"}) {
    SCOPED_TRACE(w);
    expect_problem(c.get(path + "?wait=" + w), 400);
  }
}

// A number with more after it is not that number: wait=1e9 is not one second, limit=2x is not
// two runs.
TEST_F(ApiRuns, NumbersWithTrailingTextAre400) {
  Client c = client();
  const std::string path = run_path(finished_run()["id"]);
  for (const char *w : {"1e9", "5s", "2.5"}) {
    SCOPED_TRACE(w);
    expect_problem(c.get(path + "?wait=" + w), 400);
  }
  for (const char *q : {"/v1/runs?limit=2x", "/v1/runs?limit=1e3", "/v1/runs?sweep=1abc",
                        "/v1/sweeps?limit=2x", "/v1/sweeps?cursor=5abc"}) {
    SCOPED_TRACE(q);
    expect_problem(c.get(q), 400);
  }
}

TEST_F(ApiRuns, IdempotencyKeyReplaysTheSameRun) {
  Client c = client();
  const httplib::Headers key = {{"Idempotency-Key", "api-test-key-1"}};
  const Reply first = c.post("/v1/runs", tiny_spec(8), key);
  ASSERT_EQ(first.status, 202) << first.body;
  EXPECT_FALSE(first.has_header("Idempotent-Replayed"));
  const Reply again = c.post("/v1/runs", tiny_spec(8), key);
  ASSERT_EQ(again.status, 202) << again.body;
  EXPECT_EQ(again.header("Idempotent-Replayed"), "true");
  EXPECT_EQ(again.doc()["id"], first.doc()["id"]);
  EXPECT_EQ(again.header("Location"), first.header("Location"));
  // the same spec without the key, or with another key, is a new run
  EXPECT_NE(submit(c, tiny_spec(8)), first.doc()["id"].get<std::int64_t>());
  EXPECT_NE(submit(c, tiny_spec(8), {{"Idempotency-Key", "api-test-key-2"}}),
            first.doc()["id"].get<std::int64_t>());
  wait_terminal(c, first.doc()["id"]);
  // after it finished, the key still names it
  const Reply later = c.post("/v1/runs", tiny_spec(8), key);
  EXPECT_EQ(later.status, 202);
  EXPECT_EQ(later.doc()["id"], first.doc()["id"]);
}

TEST_F(ApiRuns, IdempotencyKeyWithAnotherSpecIs409) {
  Client c = client();
  const httplib::Headers key = {{"Idempotency-Key", "api-test-key-conflict"}};
  const std::int64_t id = submit(c, tiny_spec(9), key);
  ASSERT_GT(id, 0);
  const Reply clash = c.post("/v1/runs", tiny_spec(10), key);
  expect_problem(clash, 409);
  EXPECT_NE(clash.doc().value("detail", "").find(std::to_string(id)), std::string::npos)
      << clash.body;
  // an over-long key is refused
  expect_problem(c.post("/v1/runs", tiny_spec(9), {{"Idempotency-Key", std::string(300, 'k')}}),
                 422);
  wait_terminal(c, id);
}

// 422 with the JSON pointer of the offending member, for schema, preset, physics, file and
// size errors
TEST_F(ApiRuns, InvalidSpecsAre422WithJsonPointerPaths) {
  Client c = client();
  json negative_blades = tiny_spec();
  negative_blades["simulation"]["blades"] = -5;
  json coarse = tiny_spec();
  coarse["simulation"]["steps_per_cycle"] = 10; // shorter than the blowfly's stroke reversal
  json light = tiny_spec();
  light["insect"] = {{"body", {{"mass_kg", 1e-9}}}}; // lighter than its wings
  json zero_frequency = tiny_spec();
  zero_frequency["kinematics"] = {{"frequency_hz", 0}};
  json tabulated = tiny_spec();
  tabulated["kinematics"] = {{"phi", {{"type", "table"}, {"file", "/etc/passwd"}}}};
  json long_name = tiny_spec();
  long_name["insect"] = {{"name", std::string(200000, 'x')}};
  json too_big = tiny_spec();
  too_big["simulation"] = {{"blades", 2000}, {"steps_per_cycle", 60000}}; // 2.4e8 > 2e8
  expect_refused(c, "/v1/runs",
                 {
                     {"schema", negative_blades, "/simulation/blades"},
                     {"unknown preset", {{"preset", "no-such-insect"}}, "/preset"},
                     {"physics: time step", coarse, "/kinematics/phi/reversal_cycle"},
                     {"physics: body mass", light, "/insect/body/mass_kg"},
                     {"physics: frequency", zero_frequency, "/kinematics/frequency_hz"},
                     {"file reference", tabulated, "/kinematics/phi/file"},
                     {"200,000-character string", long_name, "/insect/name"},
                     {"string in an envelope", {{"spec", long_name}}, "/spec/insect/name"},
                     {"too much work", too_big, "/simulation"},
                     {"not an object", json::array({1, 2}), ""},
                 });
  // the unknown preset's message says which presets exist
  const Reply r = c.post("/v1/runs", json{{"preset", "no-such-insect"}});
  EXPECT_NE(r.body.find("blowfly-lehmann"), std::string::npos) << r.body;
}

TEST_F(ApiRuns, MalformedJsonIs400WithoutLibraryText) {
  Client c = client();
  for (const char *body : {"{bad", "{\"preset\": ", "", "[1,2", "{\"a\":1}}"}) {
    SCOPED_TRACE(body);
    expect_problem(c.post("/v1/runs", std::string(body)), 400);
  }
  // a number JSON cannot hold is malformed too; the answer names no library exception
  const Reply r = c.post("/v1/runs", std::string(R"({"preset":"blowfly-lehmann","x":1e999})"));
  expect_problem(r, 400);
  // JSON nested past the depth limit
  expect_problem(c.post("/v1/runs", std::string(200, '[') + std::string(200, ']')), 400);
}

TEST_F(ApiRuns, WrongContentTypeIs415) {
  Client c = client();
  const std::string body = tiny_spec().dump();
  for (const char *type : {"text/plain", "application/x-www-form-urlencoded", "application/xml"}) {
    SCOPED_TRACE(type);
    expect_problem(c.post("/v1/runs", body, type), 415);
    expect_problem(c.post("/v1/sweeps", body, type), 415);
  }
  // parameters of the JSON media type are fine
  const std::int64_t id =
      json::parse(c.post("/v1/runs", body, "application/json; charset=utf-8").body).value("id", -1);
  ASSERT_GT(id, 0);
  wait_terminal(c, id);
}

TEST_F(ApiRuns, UnknownRunsRoutesAndIdsAre404) {
  Client c = client();
  for (const char *target :
       {"/v1/runs/999999", "/v1/runs/abc", "/v1/runs/0", "/v1/runs/-3", "/v1/runs/1.5",
        "/v1/runs/99999999999999999999999", "/v1/runs/999999/result", "/v1/runs/999999/artifacts",
        "/v1/runs/abc/artifacts/result.json", "/v1/nope", "/nope", "/v1/runs/1/nope",
        "/v1/sweeps/999999", "/v1/sweeps/abc/table", "/v2/runs"}) {
    SCOPED_TRACE(target);
    expect_problem(c.get(target), 404);
  }
  expect_problem(c.post("/v1/runs/999999/cancel", std::string("{}")), 404);
  expect_problem(c.post("/v1/runs/abc/cancel", std::string("{}")), 404);
  expect_problem(c.post("/v1/nope", std::string("{}")), 404);
  // a method no route has
  const Reply del = c.send("DELETE", "/v1/runs/1");
  EXPECT_GE(del.status, 400);
  EXPECT_LT(del.status, 500);
}

TEST_F(ApiRuns, CancelOfAFinishedRunIs409) {
  Client c = client();
  json v = finished_run();
  const std::string cancel = run_path(v["id"]) + "/cancel";
  const Reply r = c.post(cancel, std::string());
  expect_problem(r, 409);
  EXPECT_NE(r.doc().value("detail", "").find("succeeded"), std::string::npos) << r.body;
  // the same without a body or Content-Length (curl -X POST)
  const Reply raw = raw_request(
      c.port(), "POST " + cancel + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  expect_problem(raw, 409);
  // the run is unchanged
  json after = c.get(run_path(v["id"])).doc();
  EXPECT_EQ(after["status"], "succeeded");
  EXPECT_EQ(after["cancel_requested"], false);
  // other POSTs still need a Content-Length
  expect_problem(raw_request(c.port(), "POST /v1/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                       "application/json\r\nConnection: close\r\n\r\n"),
                 411);
}

TEST_F(ApiRuns, ResultOfASucceededRun) {
  Client c = client();
  json v = finished_run();
  const Reply r = c.get(run_path(v["id"]) + "/result");
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  EXPECT_EQ(r.media_type(), "application/json");
  json doc = r.doc();
  EXPECT_EQ(doc["kind"], "wingbeat.result");
  EXPECT_TRUE(doc.contains("spec"));
  EXPECT_NE(r.header("Link").find(run_path(v["id"]) + "/artifacts"), std::string::npos);
}

TEST_F(ApiRuns, ArtifactsAreListedAndTheirBytesMatchSizeAndSha256) {
  // the hash function of the test itself
  ASSERT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  Client c = client();
  json v = finished_run();
  const std::int64_t id = v["id"];
  const Reply list = c.get(run_path(id) + "/artifacts");
  ASSERT_EQ(list.status, 200) << list.body;
  json doc = list.doc();
  EXPECT_EQ(doc["run_id"], id);
  ASSERT_TRUE(doc["artifacts"].is_array());
  std::set<std::string> names;
  for (const auto &a : doc["artifacts"]) {
    SCOPED_TRACE(a.dump());
    const std::string name = a.at("name");
    names.insert(name);
    EXPECT_EQ(a.at("href"), run_path(id) + "/artifacts/" + name);
    const std::string sha = a.at("sha256");
    EXPECT_EQ(sha.size(), 64u);
    const Reply file = c.get(a.at("href").get<std::string>());
    ASSERT_EQ(file.status, 200);
    EXPECT_EQ(file.media_type(), a.at("media_type").get<std::string>());
    EXPECT_EQ(static_cast<std::int64_t>(file.body.size()), a.at("size").get<std::int64_t>());
    EXPECT_EQ(sha256_hex(file.body), sha);
    EXPECT_GT(file.body.size(), 0u);
  }
  EXPECT_TRUE(names.count("result.json")) << doc.dump();
  EXPECT_TRUE(names.count("timeseries.csv")) << doc.dump();
  // the result.json artifact is the run's result document with its time series
  json result = json::parse(c.get(run_path(id) + "/artifacts/result.json").body, nullptr, false);
  EXPECT_EQ(result.value("kind", ""), "wingbeat.result");
  for (const char *bad : {"nope.txt", "result.json.bak", "..%2Fwingbeat.db", "RESULT.JSON"}) {
    SCOPED_TRACE(bad);
    expect_problem(c.get(run_path(id) + "/artifacts/" + bad), 404);
  }
}

// ------------------------------------------------------------------ the run list

TEST_F(ApiRuns, ListFiltersByStatusAndPreset) {
  Client c = client();
  // musca-engels is used by this test only
  std::vector<std::int64_t> musca;
  for (int blades : {5, 6, 7})
    musca.push_back(finished_run(tiny_spec(blades, "musca-engels")).value("id", -1));
  std::sort(musca.rbegin(), musca.rend());

  const Reply r = c.get("/v1/runs?preset=musca-engels");
  ASSERT_EQ(r.status, 200);
  json d = r.doc();
  EXPECT_EQ(ids_of(d["runs"]), musca);
  for (auto &v : d["runs"]) {
    EXPECT_EQ(v["preset"], "musca-engels");
    // the list leaves the big members out
    EXPECT_FALSE(v.contains("spec"));
    EXPECT_FALSE(v.contains("summary"));
    EXPECT_EQ(v["links"]["self"], run_path(v["id"]));
  }
  // a filter and pages together
  EXPECT_EQ(ids_of(all_pages(c, "/v1/runs?preset=musca-engels&limit=1", "runs")), musca);
  EXPECT_TRUE(c.get("/v1/runs?preset=no-such-preset").doc()["runs"].empty());
  EXPECT_EQ(ids_of(all_pages(c, "/v1/runs?preset=musca-engels&status=succeeded&limit=2", "runs")),
            musca);
  EXPECT_TRUE(c.get("/v1/runs?preset=musca-engels&status=failed").doc()["runs"].empty());

  json succeeded = all_pages(c, "/v1/runs?status=succeeded&limit=100", "runs");
  for (auto &v : succeeded)
    EXPECT_EQ(v["status"], "succeeded") << v["id"];
  const auto ids = ids_of(succeeded);
  for (auto id : musca)
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << id;
  EXPECT_TRUE(c.get("/v1/runs?status=failed").doc()["runs"].empty());
  expect_problem(c.get("/v1/runs?status=bogus"), 400);
  expect_problem(c.get("/v1/runs?sweep=abc"), 400);
}

TEST_F(ApiRuns, KeysetPagesCoverEveryRunOnceNewestFirst) {
  Client c = client();
  std::vector<std::int64_t> mine;
  for (int i = 0; i < 5; ++i)
    mine.push_back(submit(c, tiny_spec(5 + i)));
  for (auto id : mine)
    wait_terminal(c, id);

  json whole = c.get("/v1/runs?limit=500").doc();
  ASSERT_TRUE(whole["next_cursor"].is_null()) << "more than 500 runs in the test server";
  const std::vector<std::int64_t> expected = ids_of(whole["runs"]);
  ASSERT_GE(expected.size(), mine.size());
  for (int limit : {1, 2, 3, 7}) {
    SCOPED_TRACE("limit " + std::to_string(limit));
    // by next_cursor
    json paged = all_pages(c, "/v1/runs?limit=" + std::to_string(limit), "runs");
    EXPECT_EQ(ids_of(paged), expected);
    // newest first: (created_at, id) strictly decreasing
    for (std::size_t i = 1; i < paged.size(); ++i) {
      const auto a = std::make_pair(paged[i - 1]["created_at"].get<std::string>(),
                                    paged[i - 1]["id"].get<std::int64_t>());
      const auto b = std::make_pair(paged[i]["created_at"].get<std::string>(),
                                    paged[i]["id"].get<std::int64_t>());
      EXPECT_GT(a, b) << "positions " << i - 1 << ", " << i;
    }
  }
  // every page of limit 2 is full but the last, and links.next is the next page
  std::string target = "/v1/runs?limit=2";
  std::vector<std::int64_t> by_links;
  for (int page = 0; page < 1000 && !target.empty(); ++page) {
    json d = c.get(target).doc();
    const auto ids = ids_of(d["runs"]);
    by_links.insert(by_links.end(), ids.begin(), ids.end());
    if (d["next_cursor"].is_null()) {
      EXPECT_FALSE(d.contains("links") && d["links"].contains("next"));
      target.clear();
    } else {
      EXPECT_EQ(ids.size(), 2u);
      target = d["links"]["next"];
    }
  }
  EXPECT_EQ(by_links, expected);
  // the runs of this test are there, newest first
  std::vector<std::ptrdiff_t> positions;
  for (auto id : mine) {
    positions.push_back(std::find(expected.begin(), expected.end(), id) - expected.begin());
    EXPECT_LT(positions.back(), static_cast<std::ptrdiff_t>(expected.size())) << id;
  }
  EXPECT_TRUE(std::is_sorted(positions.rbegin(), positions.rend()));
}

TEST_F(ApiRuns, BadCursorOrLimitIs400) {
  Client c = client();
  for (const char *q :
       {"limit=0", "limit=-1", "limit=501", "limit=abc", "limit=", "cursor=abc", "cursor=12",
        "cursor=1.x", "cursor=x.1", "cursor=.", "cursor=1.2.3", "limit=2&cursor=%00"}) {
    SCOPED_TRACE(q);
    expect_problem(c.get(std::string("/v1/runs?") + q), 400);
  }
  // a well-formed cursor below every run is an empty last page
  json d = c.get("/v1/runs?cursor=0.0").doc();
  EXPECT_TRUE(d["runs"].empty());
  EXPECT_TRUE(d["next_cursor"].is_null());
}

} // namespace
} // namespace wbtest::api
