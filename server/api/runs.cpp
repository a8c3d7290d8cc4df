// /v1/runs: submit, get (ETag, long poll), list (keyset pages), cancel, result, artifacts.
#include "api/api.hpp"
#include "study/cfd_run.hpp"
#include "study/flexible_wing_run.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace wb::api {

using nlohmann::json;

namespace {

// The service never reads files named by a request (tabulated angle programs name CSV files
// on the engine's disk): every member called "file" is refused, with its pointer.
void refuse_file_references(const json &doc, const std::string &base, std::vector<Problem> &out) {
  if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string p = base + "/" + pointer_token(it.key());
      if (it.key() == "file")
        out.push_back({p, "the service does not read files from its disk; tabulated programs "
                          "are available through the wingbeat command line only"});
      else
        refuse_file_references(*it, p, out);
    }
  } else if (doc.is_array()) {
    for (std::size_t i = 0; i < doc.size(); ++i)
      refuse_file_references(doc[i], base + "/" + std::to_string(i), out);
  }
}

std::vector<Problem> prefixed(const std::vector<Problem> &ps, const std::string &where) {
  std::vector<Problem> out;
  for (const auto &p : ps)
    out.push_back({where + p.pointer, p.message});
  return out;
}

std::string run_state(store::Db &db, std::int64_t id) { return run_state_or_404(db, id); }

double number_member(const json &env, const char *key, double def, double lo, double hi,
                     std::vector<Problem> &problems) {
  if (!env.contains(key))
    return def;
  const json &v = env[key];
  if (!v.is_number() || v.get<double>() < lo || v.get<double>() > hi) {
    problems.push_back({std::string("/") + key, "must be a number from " + std::to_string(lo) +
                                                    " to " + std::to_string(hi)});
    return def;
  }
  return v.get<double>();
}

} // namespace

Api::Prepared Api::prepare_run(const json &spec, const std::string &where,
                               const std::vector<std::string> &sets) {
  std::vector<Problem> problems;
  refuse_file_references(spec, where, problems);
  if (!problems.empty())
    fail(422, "Unprocessable Content", "the run spec refers to files", problems);
  RunConfig cfg;
  try {
    cfg = load_config(spec, "", sets); // empty base dir: file references are refused
  } catch (const SimError &e) {
    fail(422, "Unprocessable Content", "the run spec is not valid", prefixed(e.problems(), where));
  }
  // blade-element evaluations of one pass (both wings, every step of every cycle, the hinge's
  // cycles until periodic): the size limit. The stored estimate that picks the executor
  // counts every possible repetition (study/run.hpp estimate_work).
  const WorkEstimate est = estimate_work(cfg);
  const double per_pass = est.pass, work = est.total;
  if (cfg.cfd.enabled) { // memory and cell steps (one unit of work per kCellStepsPerWork)
    const std::vector<Problem> over =
        cfd_limit_problems(cfg.cfd, cfg_.max_cfd_memory_bytes, cfg_.max_work);
    if (!over.empty())
      fail(422, "Unprocessable Content", "the CFD run is larger than this server accepts",
           prefixed(over, where));
  } else if (cfg.flexible_wing.enabled) { // the same limits, by its grid and wingbeats
    const std::vector<Problem> over =
        flexible_wing_limit_problems(cfg.flexible_wing, cfg_.max_cfd_memory_bytes, cfg_.max_work);
    if (!over.empty())
      fail(422, "Unprocessable Content",
           "the flexible-wing CFD run is larger than this server accepts", prefixed(over, where));
  } else if (per_pass > cfg_.max_work)
    fail(422, "Unprocessable Content", "the run is larger than this server accepts",
         {{where + (cfg.hinge.enabled ? "/hinge/max_cycles" : "/simulation"),
           "blades x steps_per_cycle x cycles x 2 wings = " + std::to_string(per_pass) +
               " blade-element evaluations" +
               (cfg.hinge.enabled ? " (cycles: the hinge's max_cycles and the disturbed ones)"
                                  : "") +
               "; this server's limit is " + std::to_string(cfg_.max_work)}});
  Prepared p;
  p.run.preset = spec.contains("preset") && spec["preset"].is_string()
                     ? spec["preset"].get<std::string>()
                     : "";
  p.run.spec_json = spec.dump();
  p.run.resolved_json = cfg.spec.dump();
  p.run.spec_hash = spec_hash(cfg.spec);
  p.run.work = work;
  p.run.time_limit_s = cfg_.default_time_limit_s;
  return p;
}

// a bare run spec or an envelope {spec, time_limit_s, priority}, validated completely
Api::Prepared Api::parse_submission(const Request &req) {
  const json body = parse_body(req, cfg_.json);
  if (!body.is_object())
    fail(422, "Unprocessable Content", "the body must be a JSON object",
         {{"", "expected a run spec or {\"spec\": ..., \"time_limit_s\": ...}"}});
  const bool envelope = body.contains("spec");
  std::vector<Problem> problems;
  double time_limit = cfg_.default_time_limit_s, priority = 0;
  if (envelope) {
    for (auto it = body.begin(); it != body.end(); ++it)
      if (it.key() != "spec" && it.key() != "time_limit_s" && it.key() != "priority")
        problems.push_back({"/" + pointer_token(it.key()),
                            "unknown member; the envelope has spec, time_limit_s, priority"});
    time_limit =
        number_member(body, "time_limit_s", time_limit, 0.001, cfg_.max_time_limit_s, problems);
    priority = number_member(body, "priority", 0, -100, 100, problems);
    if (!body["spec"].is_object())
      problems.push_back({"/spec", "must be a run spec object"});
  }
  const std::string idem = req.header("idempotency-key");
  if (idem.size() > 200)
    problems.push_back({"", "Idempotency-Key header longer than 200 characters"});
  if (!problems.empty())
    fail(422, "Unprocessable Content", "the request is not valid", problems);

  Prepared p = prepare_run(envelope ? body["spec"] : body, envelope ? "/spec" : "", {});
  p.run.time_limit_s = time_limit;
  p.run.priority = static_cast<int>(priority);
  if (!idem.empty())
    p.run.idempotency_key = idem;
  return p;
}

Response Api::validate_run(const Request &req) {
  const Prepared p = parse_submission(req);
  return json_response(200, {{"valid", true},
                             {"kind", p.run.kind},
                             {"preset", p.run.preset.empty() ? json(nullptr) : json(p.run.preset)},
                             {"resolved", json::parse(p.run.resolved_json)},
                             {"spec_hash", p.run.spec_hash},
                             {"time_limit_s", p.run.time_limit_s},
                             {"work_blade_element_evaluations_max", p.run.work}});
}

Response Api::submit_run(const Request &req) {
  Prepared p = parse_submission(req);
  const std::string idem = p.run.idempotency_key.value_or("");
  const queue::SubmitResult r = q_.submit(p.run);
  switch (r.status) {
  case queue::SubmitResult::kQueueFull: {
    ApiError e{429,
               "Too Many Requests",
               "the queue holds its limit of " + std::to_string(q_.limits().max_queued) +
                   " waiting runs; try again later",
               {},
               {{"Retry-After", "5"}}};
    throw e;
  }
  case queue::SubmitResult::kConflict:
    fail(409, "Conflict",
         "Idempotency-Key '" + idem + "' was used for run " + std::to_string(r.id) +
             " with a different spec");
  default:
    break;
  }
  auto db = readers_.acquire();
  std::string etag;
  json view = run_view(*db, r.id, &etag);
  Response resp = json_response(202, view);
  resp.headers.push_back({"Location", run_href(r.id)});
  resp.headers.push_back({"ETag", etag});
  if (r.status == queue::SubmitResult::kDuplicate)
    resp.headers.push_back({"Idempotent-Replayed", "true"});
  return resp;
}

json Api::run_view(store::Db &db, std::int64_t id, std::string *etag) {
  auto s = db.prepare(
      "SELECT id, kind, preset, state, spec_json, sweep_id, sweep_index, params_json, attempt, "
      "retries, max_retries, cancel_requested, progress, progress_message, progress_at, "
      "time_limit_s, error_code, error_message, created_at, started_at, finished_at, "
      "updated_at, version, summary_json, work FROM runs WHERE id=?");
  s.bind(1, id);
  if (!s.step())
    fail(404, "Not Found", "no run " + std::to_string(id));
  auto time_or_null = [&](int c) -> json {
    return s.is_null(c) ? json(nullptr) : json(iso8601_ms(s.i64(c)));
  };
  const std::string href = run_href(id);
  json v = {{"id", s.i64(0)},
            {"kind", s.text(1)},
            {"preset", s.is_null(2) ? json(nullptr) : json(s.text(2))},
            {"status", s.text(3)},
            {"spec", json::parse(s.text(4))},
            {"attempt", s.i64(8)},
            {"retries", s.i64(9)},
            {"max_retries", s.i64(10)},
            {"cancel_requested", s.i64(11) != 0},
            {"progress",
             {{"fraction", s.real(12)}, {"message", s.text(13)}, {"updated_at", time_or_null(14)}}},
            {"time_limit_s", s.real(15)},
            {"work_blade_element_evaluations_max", s.real(24)},
            {"created_at", time_or_null(18)},
            {"started_at", time_or_null(19)},
            {"finished_at", time_or_null(20)},
            {"updated_at", time_or_null(21)}};
  v["sweep"] = s.is_null(5) ? json(nullptr)
                            : json{{"id", s.i64(5)},
                                   {"index", s.i64(6)},
                                   {"href", "/v1/sweeps/" + std::to_string(s.i64(5))}};
  if (!s.is_null(7))
    v["parameters"] = json::parse(s.text(7));
  v["error"] = s.is_null(16) ? json(nullptr) : json{{"code", s.text(16)}, {"message", s.text(17)}};
  json links = {{"self", href}, {"cancel", href + "/cancel"}};
  if (s.text(3) == "succeeded") {
    links["result"] = href + "/result";
    links["artifacts"] = href + "/artifacts";
  }
  v["links"] = links;
  if (!s.is_null(23))
    v["summary"] = json::parse(s.text(23));
  if (etag)
    *etag = "\"r" + std::to_string(id) + "v" + std::to_string(s.i64(22)) + "\"";
  return v;
}

Response Api::get_run(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  const std::string inm = req.header("if-none-match");
  int wait_s = 0;
  if (req.has_query("wait")) {
    long long w = -1;
    if (!whole_number(req.q("wait"), w))
      fail(400, "Bad Request", "wait must be a whole number of seconds");
    wait_s = static_cast<int>(std::clamp<long long>(w, -1, 1 << 20));
    if (wait_s < 0 || wait_s > cfg_.max_wait_s)
      fail(400, "Bad Request", "wait must be from 0 to " + std::to_string(cfg_.max_wait_s) + " s");
  }
  // a long poll answers when the run changes (its ETag differs from If-None-Match, or from
  // the state at the first look) or when the wait is over
  struct PollSlot {
    std::atomic<int> &n;
    bool held;
    explicit PollSlot(std::atomic<int> &c, int max) : n(c), held(c.fetch_add(1) < max) {}
    ~PollSlot() { n.fetch_sub(1); }
  };
  std::optional<PollSlot> slot;
  if (wait_s > 0) {
    slot.emplace(long_polls_, cfg_.max_long_polls);
    if (!slot->held)
      wait_s = 0; // too many waiting: answer now
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(wait_s);
  std::string first_etag;
  for (;;) {
    const std::uint64_t seen = q_.change_count();
    std::string etag;
    json view;
    {
      auto db = readers_.acquire();
      view = run_view(*db, id, &etag);
    }
    if (first_etag.empty())
      first_etag = etag;
    const std::string baseline = inm.empty() ? first_etag : inm;
    const auto now = std::chrono::steady_clock::now();
    const bool changed = etag != baseline;
    if (changed || now >= deadline || wait_s == 0 || !ready_.load() ||
        queue::is_terminal(view.value("status", ""))) {
      Response r;
      if (!changed && !inm.empty() && etag == inm) {
        r.status = 304;
        r.body.clear();
      } else {
        r = json_response(200, view);
      }
      r.headers.push_back({"ETag", etag});
      r.headers.push_back({"Cache-Control", "no-cache"});
      return r;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    q_.wait_for_change(seen, static_cast<int>(std::min<long long>(left, 1000)));
  }
}

Response Api::list_runs(const Request &req) {
  std::string sql = "SELECT id, created_at FROM runs WHERE 1=1";
  int n = 0;
  std::vector<std::function<void(store::Stmt &)>> binders;
  auto add_text = [&](const std::string &clause, const std::string &v) {
    sql += " AND " + clause;
    const int i = ++n;
    binders.push_back([i, v](store::Stmt &s) { s.bind(i, v); });
  };
  auto add_int = [&](const std::string &clause, std::int64_t v) {
    sql += " AND " + clause;
    const int i = ++n;
    binders.push_back([i, v](store::Stmt &s) { s.bind(i, v); });
  };
  if (req.has_query("status")) {
    const std::string st = req.q("status");
    bool known = false;
    for (const char *k : queue::kStates)
      known = known || st == k;
    if (!known)
      fail(400, "Bad Request",
           "unknown status '" + st.substr(0, 40) +
               "' (queued, running, retry_wait, succeeded, failed, cancelled, timed_out)");
    add_text("state = ?" + std::to_string(n + 1), st);
  }
  if (req.has_query("preset"))
    add_text("preset = ?" + std::to_string(n + 1), req.q("preset"));
  if (req.has_query("sweep")) {
    long long sid = 0;
    if (!whole_number(req.q("sweep"), sid))
      fail(400, "Bad Request", "sweep must be a sweep id");
    add_int("sweep_id = ?" + std::to_string(n + 1), sid);
  }
  const int limit = page_limit(req);
  if (req.has_query("cursor")) {
    // opaque to clients: "<created_at ms>.<id>" of the last row of the previous page
    const std::string c = req.q("cursor");
    const auto dot = c.find('.');
    std::int64_t t = 0, id = 0;
    try {
      if (dot == std::string::npos)
        throw 0;
      std::size_t used = 0;
      t = std::stoll(c.substr(0, dot), &used);
      if (used != dot)
        throw 0;
      id = std::stoll(c.substr(dot + 1), &used);
      if (used != c.size() - dot - 1)
        throw 0;
    } catch (...) {
      fail(400, "Bad Request", "cursor is not one this server gave out");
    }
    const int i1 = n + 1, i2 = n + 2;
    sql += " AND (created_at, id) < (?" + std::to_string(i1) + ", ?" + std::to_string(i2) + ")";
    n += 2;
    binders.push_back([i1, t](store::Stmt &s) { s.bind(i1, t); });
    binders.push_back([i2, id](store::Stmt &s) { s.bind(i2, id); });
  }
  sql += " ORDER BY created_at DESC, id DESC LIMIT " + std::to_string(limit + 1);
  auto db = readers_.acquire();
  std::vector<std::pair<std::int64_t, std::int64_t>> rows;
  {
    auto s = db->prepare_uncached(sql);
    for (auto &b : binders)
      b(s);
    while (s.step())
      rows.push_back({s.i64(0), s.i64(1)});
  }
  json out = {{"runs", json::array()}};
  const bool more = static_cast<int>(rows.size()) > limit;
  if (more)
    rows.pop_back();
  for (const auto &[id, created] : rows) {
    json v = run_view(*db, id, nullptr);
    v.erase("spec");
    v.erase("summary");
    out["runs"].push_back(std::move(v));
  }
  if (more) {
    const std::string cursor =
        std::to_string(rows.back().second) + "." + std::to_string(rows.back().first);
    out["next_cursor"] = cursor;
    std::string next = "/v1/runs?limit=" + std::to_string(limit) + "&cursor=" + cursor;
    for (const char *k : {"status", "preset", "sweep"})
      if (req.has_query(k))
        next += std::string("&") + k + "=" + url_encode(req.q(k));
    out["links"] = {{"next", next}};
  } else {
    out["next_cursor"] = nullptr;
  }
  return json_response(200, out);
}

Response Api::cancel_run(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  const queue::CancelResult r = q_.cancel(id);
  if (r == queue::CancelResult::kNotFound)
    fail(404, "Not Found", "no run " + std::to_string(id));
  auto db = readers_.acquire();
  std::string etag;
  json view = run_view(*db, id, &etag);
  if (r == queue::CancelResult::kFinished)
    fail(409, "Conflict",
         "run " + std::to_string(id) + " already ended " + view.value("status", "") +
             "; only queued and running runs can be cancelled");
  Response resp = json_response(r == queue::CancelResult::kRequested ? 202 : 200, view);
  resp.headers.push_back({"ETag", etag});
  return resp;
}

Response Api::get_result(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  auto db = readers_.acquire();
  const std::string state = run_state(*db, id);
  auto s = db->prepare("SELECT result_json FROM runs WHERE id=? AND result_json IS NOT NULL");
  s.bind(1, id);
  if (!s.step())
    fail(409, "Conflict",
         "run " + std::to_string(id) + " is " + state + "; a result exists only once it succeeded");
  Response r;
  r.body = s.text(0);
  r.headers.push_back({"Link", "<" + run_href(id) + "/artifacts>; rel=\"artifacts\""});
  return r;
}

Response Api::list_artifacts(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  auto db = readers_.acquire();
  run_state(*db, id);
  json out = {{"run_id", id}, {"artifacts", json::array()}};
  auto s = db->prepare(
      "SELECT name, media_type, size, sha256 FROM artifacts WHERE run_id=? ORDER BY name");
  s.bind(1, id);
  while (s.step())
    out["artifacts"].push_back({{"name", s.text(0)},
                                {"media_type", s.text(1)},
                                {"size", s.i64(2)},
                                {"sha256", s.text(3)},
                                {"href", run_href(id) + "/artifacts/" + s.text(0)}});
  return json_response(200, out);
}

bool Api::load_artifact(store::Db &db, std::int64_t id, const std::string &name,
                        StoredArtifact &out) const {
  // looked up by (run, name) in the database; the name is never used as a path
  auto s = db.prepare(
      "SELECT media_type, sha256, file, content FROM artifacts WHERE run_id=? AND name=?");
  s.bind(1, id).bind(2, name);
  if (!s.step())
    return false;
  out.media_type = s.text(0);
  out.sha256 = s.text(1);
  if (!s.is_null(3)) {
    out.bytes = s.text(3);
    return true;
  }
  const std::string rel = s.text(2);
  if (rel.find("..") != std::string::npos || rel.empty() || rel[0] == '/')
    throw std::runtime_error("artifact path in the database is not relative: " + rel);
  std::ifstream in(artifacts_.path_of(rel), std::ios::binary);
  if (!in)
    throw std::runtime_error("artifact file missing: " + rel);
  std::ostringstream ss;
  ss << in.rdbuf();
  out.bytes = ss.str();
  return true;
}

Response Api::get_artifact(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  const auto it = req.params.find("name");
  const std::string name = it == req.params.end() ? "" : it->second;
  auto db = readers_.acquire();
  StoredArtifact a;
  if (!load_artifact(*db, id, name, a))
    fail(404, "Not Found",
         "run " + std::to_string(id) + " has no artifact '" + name.substr(0, 80) + "'");
  Response r;
  r.content_type = a.media_type;
  r.body = std::move(a.bytes);
  r.headers.push_back({"ETag", "\"" + a.sha256 + "\""});
  r.headers.push_back({"Content-Disposition", "attachment; filename=\"" + name + "\""});
  return r;
}

} // namespace wb::api
