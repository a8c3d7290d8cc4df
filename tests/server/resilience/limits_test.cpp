// Request bodies the server must refuse before they cost it memory or stack: over --max-body
// (413), transfer-encoded (411: cpp-httplib 0.11.4 does not bound chunked bodies,
// CVE-2025-46728), content-encoded (415), no Content-Length (411), a 200,000-character string
// (422 with its JSON pointer), 100,000 levels of nesting (400), and malformed requests. After
// each the server still answers /healthz and no run was created.
#include "resilience_support.hpp"

namespace {

using namespace wbtest;
using namespace wbtest::res;

std::string chunked(const std::string &payload, std::size_t chunk) {
  std::string out;
  char size[32];
  for (std::size_t at = 0; at < payload.size(); at += chunk) {
    const std::size_t n = std::min(chunk, payload.size() - at);
    std::snprintf(size, sizeof size, "%zx\r\n", n);
    out += size;
    out.append(payload, at, n);
    out += "\r\n";
  }
  return out + "0\r\n\r\n";
}

std::string post_head(const std::string &path, const std::string &headers) {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n" +
         headers + "\r\n";
}

void expect_problem(const RawReply &r, int status, const std::string &what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(r.status(), status) << r.bytes.substr(0, 400);
  EXPECT_EQ(r.header("Content-Type").rfind("application/problem+json", 0), 0u) << r.head();
  const json doc = json::parse(r.body(), nullptr, false);
  EXPECT_FALSE(doc.is_discarded()) << r.body().substr(0, 200);
  if (!doc.is_discarded()) {
    EXPECT_EQ(doc.value("status", 0), status);
  }
}

void expect_problem(const httplib::Result &r, int status, const std::string &what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(r) << "no answer: " << httplib::to_string(r.error());
  EXPECT_EQ(r->status, status) << r->body.substr(0, 400);
  const json doc = problem_of(r);
  EXPECT_TRUE(doc.is_object()) << r->get_header_value("Content-Type");
  if (doc.is_object()) {
    EXPECT_EQ(doc.value("status", 0), status);
  }
}

// the server answers /healthz and holds no run (nothing refused slipped through)
void expect_up_and_empty(const ServerProcess &s) {
  EXPECT_TRUE(healthy(s)) << s.log_text();
  auto c = client_for(s);
  const auto r = c->Get("/v1/runs");
  ASSERT_TRUE(r && r->status == 200);
  EXPECT_TRUE(json::parse(r->body)["runs"].empty()) << r->body.substr(0, 300);
}

// {"preset": ..., "simulation": {...}, <key>: <value>}: a run spec with one extra member
std::string spec_with(const std::string &key, const json &value) {
  json doc = json::parse(small_spec());
  doc[key] = value;
  return doc.dump();
}

// one server without a token and one that requires `token`, on their own data folders
struct ServerPair {
  TempDir dir{"wb-lim"};
  std::unique_ptr<ServerProcess> open, guarded;
  explicit ServerPair(const std::string &token) {
    std::ofstream(dir.path / "token") << token << "\n";
    open = std::make_unique<ServerProcess>(dir.path / "open",
                                           std::vector<std::string>{"--workers", "1"});
    guarded = std::make_unique<ServerProcess>(
        dir.path / "guarded",
        std::vector<std::string>{"--workers", "1", "--token-file", (dir.path / "token").string()});
  }
};

TEST(BodyLimits, OverMaxBodyIs413) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--max-body", "10000", "--workers", "1"});
  auto c = client_for(srv);
  expect_problem(post_json(*c, "/v1/runs", spec_with("pad", std::string(20000, 'x'))), 413,
                 "20 kB body");
  // the same over a raw socket, the body sent in full
  const std::string pad = spec_with("pad", std::string(50000, 'x'));
  expect_problem(
      raw_http(srv.port(), post_head("/v1/runs", "Content-Length: " + std::to_string(pad.size()) +
                                                     "\r\nConnection: close\r\n") +
                               pad),
      413, "50 kB raw");
  // a declared 5 GB: cpp-httplib reads and discards what comes (never stores it) until its
  // read timeout; the client gives up first, and the server must not have taken it
  const RawReply huge =
      raw_http(srv.port(),
               post_head("/v1/runs", "Content-Length: 5000000000\r\nConnection: close\r\n") +
                   std::string(256 * 1024, ' '),
               2);
  EXPECT_TRUE(huge.status() == 0 || huge.status() == 413) << huge.bytes.substr(0, 300);
  // under the limit the body is read and judged on its content
  const auto under = post_json(*c, "/v1/runs", spec_with("pad", std::string(8000, 'x')));
  ASSERT_TRUE(under);
  EXPECT_NE(under->status, 413);
  expect_up_and_empty(srv);
}

TEST(BodyLimits, TransferEncodedBodiesAre411) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  // a valid run spec, chunked: refused, no run created
  const std::string spec = small_spec();
  const RawReply one = raw_http(
      srv.port(), post_head("/v1/runs", "Transfer-Encoding: chunked\r\n") + chunked(spec, 16));
  expect_problem(one, 411, "chunked run spec");
  // 8 MB in 64 kB chunks, eight times the default body limit
  std::string big = "[";
  while (big.size() < 8u * 1024 * 1024)
    big += "1,";
  big += "1]";
  const RawReply large =
      raw_http(srv.port(),
               post_head("/v1/runs", "Transfer-Encoding: chunked\r\n") + chunked(big, 64 * 1024));
  EXPECT_EQ(large.status(), 411) << large.bytes.substr(0, 300);
  ASSERT_TRUE(healthy(srv));
  // other spellings, and both framings at once
  for (const std::string &h :
       {std::string("Transfer-Encoding: gzip, chunked\r\n"),
        std::string("transfer-encoding: CHUNKED\r\n"),
        "Content-Length: " + std::to_string(spec.size()) + "\r\nTransfer-Encoding: chunked\r\n"})
    expect_problem(raw_http(srv.port(),
                            post_head("/v1/runs", h + "Connection: close\r\n") + chunked(spec, 16)),
                   411, h);
  // a sweep, the other route with a body
  expect_problem(raw_http(srv.port(), post_head("/v1/sweeps", "Transfer-Encoding: chunked\r\n"
                                                              "Connection: close\r\n") +
                                          chunked(big, 64 * 1024)),
                 411, "chunked sweep");
  expect_up_and_empty(srv);
}

// A request the front refuses before reading its body (411 chunked, 415 encoded, 401 no
// token) leaves the body on the connection. The body must not then be read as the next
// request on that connection: behind a proxy that frames the body correctly, a request hidden
// in it would reach the server unseen by the proxy (request smuggling) and the extra answer
// would desynchronise the proxy's responses. The body arrives a moment after the head, as it
// does through a proxy.
TEST(BodyLimits, RefusedBodiesAreNotAnsweredAsRequests) {
  const ServerPair pair("smuggle-test-token");
  const ServerProcess &open_srv = *pair.open, &token_srv = *pair.guarded;
  const std::string inner = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  char size_line[32];
  std::snprintf(size_line, sizeof size_line, "%zx\r\n", inner.size());
  const std::string length = "Content-Length: " + std::to_string(inner.size()) + "\r\n";
  struct Case {
    std::string what;
    const ServerProcess *srv;
    std::vector<std::string> parts;
    int status;
  };
  const std::vector<Case> cases = {
      {"chunked",
       &open_srv,
       {post_head("/v1/runs", "Transfer-Encoding: chunked\r\n") + size_line,
        inner + "\r\n0\r\n\r\n"},
       411},
      {"gzip",
       &open_srv,
       {post_head("/v1/runs", "Content-Encoding: gzip\r\n" + length), inner},
       415},
      {"no token", &token_srv, {post_head("/v1/runs", length), inner}, 401},
  };
  for (const auto &c : cases) {
    const RawReply r = raw_exchange(c.srv->port(), c.parts, 300, 1.5, 15);
    EXPECT_EQ(r.status(), c.status) << c.what << "\n" << r.bytes.substr(0, 300);
    EXPECT_EQ(r.responses(), 1) << c.what << ": the refused body was answered as a request:\n"
                                << r.bytes.substr(0, 1200);
    EXPECT_TRUE(healthy(*c.srv));
  }
}

TEST(BodyLimits, ContentEncodedBodiesAre415) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  auto c = client_for(srv);
  const std::string gz("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03\x03\x00\x00\x00\x00\x00\x00\x00"
                       "\x00\x00",
                       20);
  for (const char *enc : {"gzip", "deflate", "br"}) {
    httplib::Headers h = {{"Content-Encoding", enc}};
    expect_problem(c->Post("/v1/runs", h, gz, "application/json"), 415, enc);
  }
  // an encoded valid spec is refused too, not decoded
  httplib::Headers h = {{"Content-Encoding", "gzip"}};
  expect_problem(c->Post("/v1/runs", h, small_spec(), "application/json"), 415, "plain as gzip");
  expect_up_and_empty(srv);
}

TEST(BodyLimits, PostWithoutContentLengthIs411) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  for (const char *path : {"/v1/runs", "/v1/sweeps"})
    expect_problem(raw_http(srv.port(), post_head(path, "Connection: close\r\n")), 411, path);
  expect_up_and_empty(srv);
}

TEST(JsonLimits, LongStringIs422WithItsPointer) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  auto c = client_for(srv);
  const std::string longs(200000, 'w');
  auto expect_pointer = [&](const std::string &path, const std::string &body,
                            const std::string &pointer) {
    const auto r = post_json(*c, path, body);
    expect_problem(r, 422, pointer);
    const json doc = problem_of(r);
    bool found = false;
    if (doc.is_object() && doc.contains("errors"))
      for (const auto &e : doc["errors"])
        found = found || e.value("path", "") == pointer;
    EXPECT_TRUE(found) << "no error at " << pointer << ": " << (r ? r->body.substr(0, 400) : "");
    // the 200,000 characters are not echoed back
    if (r) {
      EXPECT_LT(r->body.size(), 10000u);
    }
  };
  json spec = json::parse(small_spec());
  spec["simulation"]["label"] = longs;
  expect_pointer("/v1/runs", spec.dump(), "/simulation/label");
  expect_pointer("/v1/runs", spec_with("tags", json::array({"a", longs})), "/tags/1");
  expect_pointer("/v1/runs", spec_with("a/b~c", longs), "/a~1b~0c");
  expect_pointer("/v1/runs", json{{"spec", json::parse(small_spec())}, {"note", longs}}.dump(),
                 "/note");
  const json sweep = {{"base", json::parse(spec_with("note", longs))},
                      {"parameters", {{{"path", "/simulation/blades"}, {"values", {5, 6}}}}},
                      {"mode", "grid"}};
  expect_pointer("/v1/sweeps", sweep.dump(), "/base/note");
  // a 200,000-character member name
  const auto key = post_json(*c, "/v1/runs", spec_with(longs, 1));
  expect_problem(key, 422, "long key");
  expect_up_and_empty(srv);
}

TEST(JsonLimits, DeepNestingIs400) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  auto c = client_for(srv);
  const int depth = 100000;
  const std::string open_only(depth, '[');
  const std::string balanced = open_only + std::string(depth, ']');
  std::string objects;
  for (int i = 0; i < depth; ++i)
    objects += "{\"a\":";
  objects += "1" + std::string(depth, '}');
  const std::string in_spec =
      R"({"preset":"blowfly-lehmann","simulation":{"blades":5,"steps_per_cycle":80},"x":)" +
      balanced + "}";
  for (const auto &[what, body] :
       std::vector<std::pair<std::string, std::string>>{{"100,000 [", open_only},
                                                        {"balanced arrays", balanced},
                                                        {"nested objects", objects},
                                                        {"inside a run spec", in_spec}})
    for (const char *path : {"/v1/runs", "/v1/sweeps"}) {
      expect_problem(post_json(*c, path, body), 400, what + " to " + path);
      ASSERT_TRUE(healthy(srv)) << what << "\n" << srv.log_text();
    }
  expect_up_and_empty(srv);
}

TEST(MalformedRequests, ServerStaysUp) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  const std::string long_line(100000, 'h');
  std::string many_headers;
  for (int i = 0; i < 500; ++i)
    many_headers += "X-H" + std::to_string(i) + ": v\r\n";
  const std::vector<std::string> requests = {
      "GARBAGE\r\n\r\n",
      "GET\r\n\r\n",
      "\r\n\r\n\r\n",
      std::string("\x00\x01\x02\xff\xfe\r\n\r\n", 8),
      "GET /" + long_line + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
      "GET /healthz HTTP/1.1\r\nX-Long: " + long_line + "\r\nConnection: close\r\n\r\n",
      "GET /healthz HTTP/1.1\r\n" + many_headers + "Connection: close\r\n\r\n",
      "POST /v1/runs HTTP/1.1\r\nContent-Type: application/json\r\nContent-Length: abc\r\n"
      "Connection: close\r\n\r\n{}",
      "POST /v1/runs HTTP/1.1\r\nContent-Type: application/json\r\nContent-Length: -1\r\n"
      "Connection: close\r\n\r\n{}",
      "POST /v1/runs HTTP/1.1\r\nContent-Type: application/json\r\nContent-Length: 2\r\n"
      "Content-Length: 900000\r\nConnection: close\r\n\r\n{}",
      "POST /v1/runs HTTP/1.1\r\nContent-Type: application/json\r\nContent-Length: 100\r\n"
      "Connection: close\r\n\r\n{\"truncated\":",
      "POST /v1/runs HTTP/1.1\r\nContent-Type: application/json\r\nIdempotency-Key: " + long_line +
          "\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}",
      raw_get("/v1/runs/-1"),
      raw_get("/v1/runs?limit=99999999999999999999999"),
      raw_get("/v1/runs?cursor=%00"),
      raw_get("/%"),
      raw_get("/v1/runs/%zz"),
      "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Nul: " + std::string("a\0b", 3) +
          "\r\nConnection: close\r\n\r\n",
  };
  for (const auto &req : requests) {
    const RawReply r = raw_http(srv.port(), req, 0.5, 15);
    SCOPED_TRACE(req.substr(0, 80));
    EXPECT_LT(r.status(), 500) << r.bytes.substr(0, 300);
    EXPECT_EQ(r.bytes.find("EXCEPTION_WHAT"), std::string::npos) << r.head();
    ASSERT_TRUE(healthy(srv)) << srv.log_text();
  }
  expect_up_and_empty(srv);
}

// Ids longer than any run id: a 404, computed without overflow (UBSan aborts on a signed
// overflow, so under the sanitizers this catches arithmetic that Release silently wraps).
TEST(MalformedRequests, OverlongIdsAre404) {
  TempDir dir("wb-lim");
  ServerProcess srv(dir.path, {"--workers", "1"});
  for (const char *t :
       {"/v1/runs/99999999999999999999999999", "/v1/runs/9223372036854775808",
        "/v1/runs/99999999999999999999/result", "/v1/runs/99999999999999999999/artifacts",
        "/v1/sweeps/99999999999999999999", "/v1/sweeps/99999999999999999999/table"}) {
    const RawReply r = raw_http(srv.port(), raw_get(t));
    EXPECT_EQ(r.status(), 404) << t << "\n" << r.bytes.substr(0, 300);
    ASSERT_TRUE(healthy(srv)) << t << "\n" << srv.log_text();
  }
}

// Bytes that are not UTF-8 in a path, query or header end up in error details; the answer
// must still be a 4xx problem and the server must live on. A token does not protect the routes
// outside /v1, so an anonymous client could otherwise stop a protected server.
TEST(MalformedRequests, InvalidUtf8IsAnsweredNotFatal) {
  const ServerPair pair("utf8-test-token");
  const ServerProcess &open_srv = *pair.open, &token_srv = *pair.guarded;
  const std::string bearer = "Authorization: Bearer utf8-test-token\r\n";
  const std::vector<std::pair<std::string, int>> cases = {
      {raw_get("/%ff"), 404},
      {raw_get("/no-such-page-%c3%28"), 404},
      {raw_get("/v1/presets/%ff", bearer), 404},
      {raw_get("/v1/schemas/%fe%ff", bearer), 404},
      {raw_get("/v1/runs/%ff", bearer), 404},
      {raw_get("/v1/runs/1/artifacts/%ff%fe", bearer), 404},
      {raw_get("/v1/runs?status=%ff", bearer), 400},
      {"POST /v1/runs HTTP/1.1\r\nHost: x\r\n" + bearer +
           "Content-Type: text/\xff\xfe\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}",
       415},
  };
  // the protected server first: "/%ff" needs no token
  for (const ServerProcess *srv : {&token_srv, &open_srv})
    for (const auto &[req, want] : cases) {
      SCOPED_TRACE((srv == &token_srv ? "token server: " : "open server: ") +
                   req.substr(0, req.find("\r\n")));
      const RawReply r = raw_http(srv->port(), req);
      EXPECT_EQ(r.status(), want) << r.bytes.substr(0, 300);
      ASSERT_TRUE(healthy(*srv)) << "the server died:\n" << srv->log_text();
    }
}

} // namespace
