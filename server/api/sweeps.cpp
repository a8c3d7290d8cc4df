// /v1/sweeps: a base spec and parameters over any JSON pointer of the (resolved) spec (and
// over /preset, which swaps the preset the base overrides), as a
// grid (cartesian product) or zip (paired lists); every member is validated before any is
// queued, and the sweep and its runs are inserted in one transaction. The table resource
// answers one row per member with chosen parameters and summary outputs, filtered and
// ordered in SQL (json_extract over the stored summary), as JSON or CSV.
#include "api/api.hpp"

#include <algorithm>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

namespace wb::api {

using nlohmann::json;

namespace {

bool valid_pointer(const std::string &p) {
  // a quote or backslash would break the table's json_extract path
  if (p.empty() || p[0] != '/' || p.find_first_of("\"\\") != std::string::npos)
    return false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p[i] == '~' && (i + 1 >= p.size() || (p[i + 1] != '0' && p[i + 1] != '1')))
      return false;
  return true;
}

// A field of the table: a summary key (letters, digits, _ . -), or a parameter pointer
bool valid_field(const std::string &f) {
  if (f.empty() || f.size() > 200)
    return false;
  for (char c : f)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ||
          c == '/' || c == '~'))
      return false;
  return true;
}

// SQL expression for a field; the name is bound as a parameter, never spliced
struct FieldExpr {
  std::string sql;
  std::string bind;
};
FieldExpr field_expr(const std::string &f, int index) {
  const std::string ph = "?" + std::to_string(index);
  if (f == "index")
    return {"sweep_index", ""};
  if (f == "run_id")
    return {"id", ""};
  if (f == "status")
    return {"state", ""};
  if (!f.empty() && f[0] == '/')
    return {"json_extract(params_json, '$.\"' || " + ph + " || '\"')", f};
  return {"json_extract(summary_json, '$.\"' || " + ph + " || '\"')", f};
}

std::vector<std::string> split(const std::string &s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep))
    if (!cur.empty())
      out.push_back(cur);
  return out;
}

std::string csv_cell(const json &v) {
  if (v.is_null())
    return "";
  if (v.is_string()) {
    const std::string &s = v.get_ref<const std::string &>();
    if (s.find_first_of(",\"\n") == std::string::npos)
      return s;
    std::string q = "\"";
    for (char c : s)
      q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return v.dump();
}

} // namespace

Response Api::submit_sweep(const Request &req) {
  const json body = parse_body(req, cfg_.json);
  std::vector<Problem> problems;
  if (!body.is_object())
    fail(422, "Unprocessable Content", "the body must be a JSON object",
         {{"", "expected {\"base\": SPEC, \"parameters\": [...], \"mode\": \"grid\"|\"zip\"}"}});
  for (auto it = body.begin(); it != body.end(); ++it)
    if (it.key() != "base" && it.key() != "parameters" && it.key() != "mode" &&
        it.key() != "time_limit_s")
      problems.push_back(
          {"/" + pointer_token(it.key()), "unknown member (base, parameters, mode, time_limit_s)"});
  if (!body.contains("base") || !body["base"].is_object())
    problems.push_back({"/base", "required: the run spec every member starts from"});
  const std::string mode =
      body.contains("mode") && body["mode"].is_string() ? body["mode"].get<std::string>() : "grid";
  if (body.contains("mode") && (!body["mode"].is_string() || (mode != "grid" && mode != "zip")))
    problems.push_back({"/mode", "must be \"grid\" (cartesian product) or \"zip\" (paired lists)"});
  double time_limit = cfg_.default_time_limit_s;
  if (body.contains("time_limit_s")) {
    const json &t = body["time_limit_s"];
    if (!t.is_number() || t.get<double>() <= 0 || t.get<double>() > cfg_.max_time_limit_s)
      problems.push_back({"/time_limit_s", "must be a number of seconds from 0 to " +
                                               std::to_string(cfg_.max_time_limit_s)});
    else
      time_limit = t.get<double>();
  }
  const json params = body.value("parameters", json());
  if (!params.is_array() || params.empty() ||
      static_cast<int>(params.size()) > cfg_.max_sweep_parameters) {
    problems.push_back({"/parameters", "must be an array of 1 to " +
                                           std::to_string(cfg_.max_sweep_parameters) +
                                           " {\"path\", \"values\"} objects"});
  } else {
    std::set<std::string> seen;
    for (std::size_t i = 0; i < params.size(); ++i) {
      const std::string at = "/parameters/" + std::to_string(i);
      const json &p = params[i];
      if (!p.is_object() || !p.contains("path") || !p["path"].is_string() ||
          !valid_pointer(p["path"].get<std::string>()))
        problems.push_back({at + "/path", "must be a JSON pointer into the spec, e.g. "
                                          "\"/kinematics/frequency_hz\""});
      else if (p["path"].get<std::string>().rfind("/preset/", 0) == 0)
        problems.push_back({at + "/path", "a preset is a name: sweep /preset itself"});
      else if (!seen.insert(p["path"].get<std::string>()).second)
        problems.push_back({at + "/path", "this path is already swept"});
      if (!p.is_object() || !p.contains("values") || !p["values"].is_array() || p["values"].empty())
        problems.push_back({at + "/values", "must be a non-empty array of values"});
      else if (p.contains("path") && p["path"] == "/preset") {
        for (std::size_t j = 0; j < p["values"].size(); ++j)
          if (!p["values"][j].is_string())
            problems.push_back({at + "/values/" + std::to_string(j), "a preset id (string)"});
        // a base preset that itself overrides another would lose those overrides silently
        // (unless it is one of the swept presets: then the user sweeps presets of one family)
        const json &base = body.value("base", json::object());
        const bool swept =
            base.is_object() && base.contains("preset") &&
            std::find(p["values"].begin(), p["values"].end(), base["preset"]) != p["values"].end();
        if (!swept && base.is_object() && base.contains("preset") && base["preset"].is_string())
          if (const auto it = presets().find(base["preset"].get<std::string>());
              it != presets().end() && it->second.contains("preset"))
            problems.push_back(
                {"/base/preset", "'" + it->first + "' overrides '" +
                                     it->second["preset"].get<std::string>() +
                                     "'; sweeping /preset replaces it and would drop its own "
                                     "values: put them in base (e.g. its /hinge) and name a "
                                     "plain preset"});
      }
      if (p.is_object())
        for (auto it = p.begin(); it != p.end(); ++it)
          if (it.key() != "path" && it.key() != "values")
            problems.push_back({at + "/" + pointer_token(it.key()), "unknown member"});
    }
  }
  if (!problems.empty())
    fail(422, "Unprocessable Content", "the sweep is not valid", problems);

  // member count before building anything
  std::size_t count = mode == "zip" ? params[0]["values"].size() : 1;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const std::size_t n = params[i]["values"].size();
    if (mode == "zip" && n != count)
      problems.push_back({"/parameters/" + std::to_string(i) + "/values",
                          "zip mode pairs values: " + std::to_string(n) + " values here, " +
                              std::to_string(count) + " in /parameters/0/values"});
    if (mode == "grid")
      count = count > static_cast<std::size_t>(cfg_.max_sweep_runs) ? count : count * n;
  }
  if (!problems.empty())
    fail(422, "Unprocessable Content", "the sweep is not valid", problems);
  if (count > static_cast<std::size_t>(cfg_.max_sweep_runs))
    fail(422, "Unprocessable Content", "the sweep is too large",
         {{"/parameters", "the sweep has more than " + std::to_string(cfg_.max_sweep_runs) +
                              " members (this server's limit)"}});

  // the base alone must be valid
  prepare_run(body["base"], "/base", {});

  std::vector<queue::NewRun> members;
  members.reserve(count);
  for (std::size_t m = 0; m < count; ++m) {
    std::vector<std::string> sets;
    json values = json::object();
    std::vector<std::size_t> which(params.size());
    std::size_t rest = m;
    for (std::size_t i = params.size(); i-- > 0;) {
      const std::size_t n = params[i]["values"].size();
      which[i] = mode == "zip" ? m : rest % n;
      rest = mode == "zip" ? rest : rest / n;
    }
    // /preset swaps the preset the base's overrides apply to (the six speeds of seed 000
    // Table I are six presets); every other path is set on the resolved spec
    json member_base = body["base"];
    for (std::size_t i = 0; i < params.size(); ++i) {
      const std::string path = params[i]["path"].get<std::string>();
      const json &v = params[i]["values"][which[i]];
      if (path == "/preset") {
        member_base["preset"] = v;
        values[path] = v;
        continue;
      }
      if (v.is_object() || v.is_array()) {
        if (v.dump().find("\"file\"") != std::string::npos)
          fail(422, "Unprocessable Content", "a sweep value refers to files",
               {{"/parameters/" + std::to_string(i) + "/values/" + std::to_string(which[i]),
                 "the service does not read files from its disk"}});
      }
      sets.push_back(path + "=" + v.dump());
      values[path] = v;
    }
    try {
      Prepared p = prepare_run(member_base, "", sets);
      p.run.time_limit_s = time_limit;
      p.run.sweep_index = static_cast<int>(m);
      p.run.params_json = values.dump();
      members.push_back(std::move(p.run));
    } catch (ApiError &e) {
      // say which member and which values
      std::string desc;
      for (auto it = values.begin(); it != values.end(); ++it)
        desc += (desc.empty() ? "" : ", ") + it.key() + " = " + it.value().dump();
      // point into the request: at the swept value when the problem is at (or inside) a
      // swept path, otherwise into the base
      for (auto &pr : e.errors) {
        std::string at = "/base" + pr.pointer;
        for (std::size_t i = 0; i < params.size(); ++i) {
          const std::string path = params[i]["path"].get<std::string>();
          if (pr.pointer == path || pr.pointer.rfind(path + "/", 0) == 0)
            at = "/parameters/" + std::to_string(i) + "/values/" + std::to_string(which[i]) +
                 pr.pointer.substr(path.size());
        }
        pr.message = "member " + std::to_string(m) + " (" + desc + "), " +
                     (pr.pointer.empty() ? std::string("spec") : pr.pointer) + ": " + pr.message;
        pr.pointer = at;
      }
      e.detail = "sweep member " + std::to_string(m) + " is not valid";
      throw;
    }
  }
  const auto r = q_.submit_sweep(mode, body["base"].dump(), params.dump(), std::move(members));
  if (r.queue_full) {
    ApiError e{429,
               "Too Many Requests",
               "the sweep's " + std::to_string(count) +
                   " runs would take the queue past its "
                   "limit of " +
                   std::to_string(q_.limits().max_queued) + " waiting runs",
               {},
               {{"Retry-After", "30"}}};
    throw e;
  }
  Request get;
  get.params["id"] = std::to_string(r.sweep_id);
  Response resp = get_sweep(get);
  resp.status = 202;
  resp.headers.push_back({"Location", "/v1/sweeps/" + std::to_string(r.sweep_id)});
  return resp;
}

Response Api::get_sweep(const Request &req) {
  const std::int64_t id = id_param(req, "sweep");
  auto db = readers_.acquire();
  json out;
  {
    auto s = db->prepare(
        "SELECT id, created_at, mode, base_json, parameters_json, size FROM sweeps WHERE id=?");
    s.bind(1, id);
    if (!s.step())
      fail(404, "Not Found", "no sweep " + std::to_string(id));
    out = {{"id", s.i64(0)},
           {"created_at", iso8601_ms(s.i64(1))},
           {"mode", s.text(2)},
           {"base", json::parse(s.text(3))},
           {"parameters", json::parse(s.text(4))},
           {"size", s.i64(5)}};
  }
  json counts = json::object();
  for (const char *st : queue::kStates)
    counts[st] = 0;
  std::int64_t terminal = 0;
  {
    auto s = db->prepare("SELECT state, COUNT(*) FROM runs WHERE sweep_id=? GROUP BY state");
    s.bind(1, id);
    while (s.step()) {
      counts[s.text(0)] = s.i64(1);
      if (queue::is_terminal(s.text(0)))
        terminal += s.i64(1);
    }
  }
  out["counts"] = counts;
  out["done"] = terminal == out["size"].get<std::int64_t>();
  const std::string href = "/v1/sweeps/" + std::to_string(id);
  out["links"] = {
      {"self", href}, {"table", href + "/table"}, {"runs", "/v1/runs?sweep=" + std::to_string(id)}};
  return json_response(200, out);
}

Response Api::list_sweeps(const Request &req) {
  const int limit = page_limit(req);
  std::int64_t before = INT64_MAX;
  if (req.has_query("cursor")) {
    long long b = 0;
    if (!whole_number(req.q("cursor"), b))
      fail(400, "Bad Request", "cursor is not one this server gave out");
    before = b;
  }
  auto db = readers_.acquire();
  std::vector<std::int64_t> ids;
  {
    auto s = db->prepare("SELECT id FROM sweeps WHERE id < ? ORDER BY id DESC LIMIT ?");
    s.bind(1, before).bind(2, limit + 1);
    while (s.step())
      ids.push_back(s.i64(0));
  }
  const bool more = static_cast<int>(ids.size()) > limit;
  if (more)
    ids.pop_back();
  json out = {{"sweeps", json::array()}};
  for (auto id : ids) {
    Request g;
    g.params["id"] = std::to_string(id);
    json v = json::parse(get_sweep(g).body);
    v.erase("base");
    out["sweeps"].push_back(std::move(v));
  }
  out["next_cursor"] = more ? json(std::to_string(ids.back())) : json(nullptr);
  return json_response(200, out);
}

Response Api::sweep_table(const Request &req) {
  const std::int64_t id = id_param(req, "sweep");
  auto db = readers_.acquire();
  json parameters;
  {
    auto s = db->prepare("SELECT parameters_json FROM sweeps WHERE id=?");
    s.bind(1, id);
    if (!s.step())
      fail(404, "Not Found", "no sweep " + std::to_string(id));
    parameters = json::parse(s.text(0));
  }
  // columns: index, run_id, status, every swept path, then the chosen summary fields
  std::vector<std::string> fields = {"index", "run_id", "status"};
  for (const auto &p : parameters)
    fields.push_back(p["path"].get<std::string>());
  std::vector<std::string> chosen;
  if (req.has_query("fields"))
    chosen = split(req.q("fields"), ',');
  if (!req.has_query("fields")) {
    auto s = db->prepare("SELECT summary_json FROM runs WHERE sweep_id=? AND summary_json IS "
                         "NOT NULL ORDER BY sweep_index LIMIT 1");
    s.bind(1, id);
    if (s.step()) {
      const json first = json::parse(s.text(0));
      for (auto it = first.begin(); it != first.end(); ++it)
        chosen.push_back(it.key());
    }
  }
  std::vector<Problem> problems;
  for (const auto &f : chosen) {
    if (!valid_field(f))
      problems.push_back(
          {"", "fields: '" + f.substr(0, 60) + "' is not a summary key or parameter path"});
    else if (std::find(fields.begin(), fields.end(), f) == fields.end())
      fields.push_back(f);
  }

  std::string sql = "SELECT ";
  struct Bind {
    int index;
    std::string text;
    std::optional<double> number; // a numeric where-value binds as REAL
  };
  std::vector<Bind> binds;
  int n = 1; // ?1 is the sweep id
  for (std::size_t i = 0; i < fields.size(); ++i) {
    FieldExpr e = field_expr(fields[i], n + 1);
    if (!e.bind.empty())
      binds.push_back({++n, e.bind, std::nullopt});
    sql += (i ? ", " : "") + e.sql;
  }
  sql += " FROM runs WHERE sweep_id = ?1";
  // where=FIELD OP VALUE[;...] with OP one of = != < <= > >=; VALUE a number or a word
  if (req.has_query("where")) {
    static const std::regex cond(R"(^([A-Za-z0-9_.\-/~]+)(<=|>=|!=|=|<|>)(.+)$)");
    for (const auto &c : split(req.q("where"), ';')) {
      std::smatch m;
      if (c.size() > 300 || !std::regex_match(c, m, cond)) {
        problems.push_back({"", "where: '" + c.substr(0, 60) +
                                    "' is not FIELD OP VALUE (OP one of = != < <= > >=)"});
        continue;
      }
      FieldExpr e = field_expr(m[1], n + 1);
      if (!e.bind.empty())
        binds.push_back({++n, e.bind, std::nullopt});
      const std::string value = m[3];
      char *end = nullptr;
      const double number = std::strtod(value.c_str(), &end);
      const bool numeric = end && *end == '\0';
      sql += " AND " + e.sql + " " + m[2].str() + " ?" + std::to_string(++n);
      binds.push_back({n, value, numeric ? std::optional<double>(number) : std::nullopt});
    }
  }
  if (!problems.empty())
    fail(400, "Bad Request", "the table query is not valid", problems);
  std::string order = req.q("order", "index");
  bool desc = false;
  if (!order.empty() && order[0] == '-') {
    desc = true;
    order = order.substr(1);
  }
  if (!valid_field(order))
    fail(400, "Bad Request", "order: '" + order.substr(0, 60) + "' is not a field");
  {
    FieldExpr e = field_expr(order, n + 1);
    if (!e.bind.empty())
      binds.push_back({++n, e.bind, std::nullopt});
    sql += " ORDER BY " + e.sql + (desc ? " DESC" : " ASC") + ", sweep_index";
  }
  auto s = db->prepare_uncached(sql);
  s.bind(1, id);
  for (const auto &b : binds) {
    if (b.number)
      s.bind(b.index, *b.number);
    else
      s.bind(b.index, b.text);
  }
  json rows = json::array();
  while (s.step()) {
    json row = json::object();
    for (int c = 0; c < static_cast<int>(fields.size()); ++c) {
      json v;
      if (s.is_null(c))
        v = nullptr;
      else if (fields[c] == "status")
        v = s.text(c);
      else if (fields[c] == "index" || fields[c] == "run_id")
        v = s.i64(c);
      else {
        // json_extract gives SQL values: numbers as REAL/INTEGER, JSON text for composites
        const std::string t = s.text(c);
        try {
          v = json::parse(t);
        } catch (...) {
          v = t;
        }
      }
      row[fields[c]] = v;
    }
    rows.push_back(std::move(row));
  }
  const std::string format = req.q("format", "json");
  if (format == "csv") {
    Response r;
    r.content_type = "text/csv";
    std::string out;
    for (std::size_t i = 0; i < fields.size(); ++i)
      out += (i ? "," : "") + csv_cell(fields[i]);
    out += "\n";
    for (const auto &row : rows) {
      for (std::size_t i = 0; i < fields.size(); ++i)
        out += (i ? "," : "") + csv_cell(row[fields[i]]);
      out += "\n";
    }
    r.body = std::move(out);
    return r;
  }
  if (format != "json")
    fail(400, "Bad Request", "format must be json or csv");
  return json_response(200, {{"sweep_id", id}, {"columns", fields}, {"rows", rows}});
}

} // namespace wb::api
