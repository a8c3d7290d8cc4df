// Plots of runs and sweeps (docs/API.md "Plots"). The standard plots of a run are rendered by
// its worker and stored as artifacts; other sizes, cycles and quantities are rendered here on
// the renderer's threads and kept in the PlotCache. Rendering never runs on an HTTP thread.
#include "api/api.hpp"

#include "report/run_plots.hpp"

#include <sstream>

namespace wb::api {

using nlohmann::json;

namespace {

int int_query(const Request &req, const char *key, int def, int lo, int hi) {
  if (!req.has_query(key))
    return def;
  long long v = 0;
  if (!whole_number(req.q(key), v) || v < lo || v > hi)
    fail(400, "Bad Request",
         std::string(key) + " must be a whole number from " + std::to_string(lo) + " to " +
             std::to_string(hi),
         {{std::string("/query/") + key, "got '" + req.q(key).substr(0, 40) + "'"}});
  return int(v);
}

std::vector<std::string> list_query(const Request &req, const char *key) {
  std::vector<std::string> out;
  const std::string v = req.q(key);
  std::size_t at = 0;
  while (at < v.size()) {
    const std::size_t comma = std::min(v.find(',', at), v.size());
    if (comma > at)
      out.push_back(v.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

// a SimError about plot options becomes 400 (query) or 409 (the stored result cannot give it)
[[noreturn]] void plot_problem(const SimError &e) {
  std::vector<Problem> errors;
  bool query = false;
  for (const auto &p : e.problems()) {
    // pointers into the stored result or sweep documents are not the client's query
    const bool q = p.pointer.rfind("/time_series", 0) != 0 && p.pointer.rfind("/spec", 0) != 0 &&
                   p.pointer.rfind("/parameters", 0) != 0 && p.pointer.rfind("/rows", 0) != 0 &&
                   p.pointer.rfind("/analysis", 0) != 0 && p.pointer.rfind("/tables", 0) != 0;
    query = query || q;
    errors.push_back({q ? "/query" + p.pointer : p.pointer, p.message});
  }
  if (e.kind() == ErrorKind::kIo)
    throw std::runtime_error(e.what()); // OSMesa or the font missing: a server fault
  fail(query ? 400 : 409, query ? "Bad Request" : "Conflict", "the plot cannot be drawn", errors);
}

// PNG with its sha256 as ETag; 304 when the client has it. Run plots never change; a sweep
// plot changes while members finish, so it is revalidated every time.
Response png_response(const Request &req, const PlotCache::Entry &e, bool immutable) {
  Response r;
  const std::string etag = "\"" + e.sha256 + "\"";
  r.headers.push_back({"ETag", etag});
  r.headers.push_back({"Cache-Control", immutable ? "private, max-age=3600" : "private, no-cache"});
  if (req.header("if-none-match") == etag) {
    r.status = 304;
    return r;
  }
  r.content_type = "image/png";
  r.body = e.bytes;
  return r;
}

// renders a request's figure behind the runs' plots; a full request queue is 503
std::string render_request(workers::PlotRenderer &r, render::Figure fig) {
  try {
    return r.png(std::move(fig), workers::PlotRenderer::Priority::kRequest);
  } catch (const workers::RendererBusy &) {
    ApiError e{503,
               "Service Unavailable",
               "the plot renderer is busy; try again shortly",
               {},
               {{"Retry-After", "2"}}};
    throw e;
  }
}

// a quantity list from the query names time-series columns: letters, digits, '_'
void check_names(const std::vector<std::string> &names, const char *key) {
  for (std::size_t i = 0; i < names.size(); ++i)
    for (char c : names[i])
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        fail(400, "Bad Request", std::string(key) + " names time-series columns",
             {{"/query/" + std::string(key) + "/" + std::to_string(i),
               "'" + names[i].substr(0, 60) + "' is not a column name"}});
}

} // namespace

workers::PlotRenderer &Api::renderer() const {
  if (!plots_)
    fail(503, "Service Unavailable",
         "this server was started without plot rendering "
         "(--plot-threads 0)");
  return *plots_;
}

json Api::load_result_document(std::int64_t id) {
  auto db = readers_.acquire();
  const std::string state = run_state_or_404(*db, id);
  StoredArtifact a;
  if (state != "succeeded" || !load_artifact(*db, id, "result.json", a))
    fail(409, "Conflict",
         "run " + std::to_string(id) + " is " + state + "; plots exist once it succeeded");
  return json::parse(a.bytes);
}

Response Api::list_plots(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  const json doc = load_result_document(id);
  json plots = json::array();
  auto db = readers_.acquire();
  for (const auto &p : report::run_plot_catalog(doc)) {
    StoredArtifact a;
    const std::string artifact = "plot_" + p.name + ".png";
    const bool stored = load_artifact(*db, id, artifact, a);
    plots.push_back(
        {{"name", p.name},
         {"title", p.title},
         {"quantities", p.quantities},
         {"href", run_href(id) + "/plots/" + p.name + ".png"},
         {"artifact", stored ? json(run_href(id) + "/artifacts/" + artifact) : json(nullptr)}});
  }
  json columns = json::array();
  for (const auto &[name, unit] : report::time_series_columns(doc))
    columns.push_back({{"name", name}, {"unit", unit}});
  return json_response(200, {{"run_id", id},
                             {"plots", plots},
                             {"quantities", columns},
                             {"options",
                              {{"width", "200..4000 px, default 1200"},
                               {"height", "150..4000 px, default 800"},
                               {"cycles", "1..20 repetitions of the stored cycle, default 1"},
                               {"quantities", "comma-separated time-series columns of one "
                                              "unit (default: the plot's own)"}}}});
}

Response Api::get_plot(const Request &req) {
  const std::int64_t id = id_param(req, "run");
  const std::string name = req.params.count("name") ? req.params.at("name") : "";
  report::PlotOptions opt;
  opt.width_px = int_query(req, "width", 1200, 200, 4000);
  opt.height_px = int_query(req, "height", 800, 150, 4000);
  opt.cycles = int_query(req, "cycles", 1, 1, 20);
  opt.quantities = list_query(req, "quantities");
  check_names(opt.quantities, "quantities");
  opt.footnote = "run " + std::to_string(id);
  const bool standard =
      opt.width_px == 1200 && opt.height_px == 800 && opt.cycles == 1 && opt.quantities.empty();
  if (standard) { // the worker's artifact, when it rendered one
    auto db = readers_.acquire();
    StoredArtifact a;
    if (load_artifact(*db, id, "plot_" + name + ".png", a))
      return png_response(req, {std::move(a.bytes), a.sha256}, true);
  }
  std::ostringstream key;
  key << "run/" << id << "/" << name << "/" << opt.width_px << "x" << opt.height_px << "/c"
      << opt.cycles << "/";
  for (const auto &q : opt.quantities)
    key << q << ",";
  if (auto hit = plot_cache_.get(key.str()))
    return png_response(req, *hit, true);
  const json doc = load_result_document(id);
  PlotCache::Entry e;
  try {
    e.bytes = render_request(renderer(), report::run_figure(doc, name, opt));
  } catch (const SimError &err) {
    if (!err.problems().empty() && err.problems().front().pointer == "/name")
      fail(404, "Not Found", err.problems().front().message);
    plot_problem(err);
  }
  e.sha256 = workers::sha256_hex(e.bytes);
  plot_cache_.put(key.str(), e);
  return png_response(req, e, true);
}

Response Api::sweep_plot(const Request &req) {
  const std::int64_t id = id_param(req, "sweep");
  report::SweepPlotOptions opt;
  opt.y = req.q("y");
  opt.x = req.q("x");
  opt.series = req.q("series");
  const std::string kind = req.q("kind", "lines");
  if (kind != "lines" && kind != "map")
    fail(400, "Bad Request", "kind is lines or map",
         {{"/query/kind", "got '" + kind.substr(0, 20) + "'"}});
  opt.map = kind == "map";
  opt.width_px = int_query(req, "width", 1200, 200, 4000);
  opt.height_px = int_query(req, "height", 800, 150, 4000);
  opt.footnote = "sweep " + std::to_string(id);
  check_names(opt.y.empty() ? std::vector<std::string>{} : std::vector<std::string>{opt.y}, "y");
  // the sweep first: its state counts are part of the key, so a finished member makes a new
  // plot, and a cache hit needs no table
  Request sub;
  sub.params["id"] = std::to_string(id);
  const json sweep = json::parse(get_sweep(sub).body);
  const bool done = sweep.value("done", false);
  std::ostringstream key;
  key << "sweep/" << id << "/" << json(sweep.value("counts", json::object())).dump() << "/" << opt.y
      << "/" << opt.x << "/" << opt.series << "/" << kind << "/" << opt.width_px << "x"
      << opt.height_px;
  if (auto hit = plot_cache_.get(key.str()))
    return png_response(req, *hit, done);
  if (!opt.y.empty())
    sub.query["fields"] = opt.y;
  const json table = json::parse(sweep_table(sub).body);
  PlotCache::Entry e;
  try {
    e.bytes = render_request(renderer(), report::sweep_figure(sweep, table, opt));
  } catch (const SimError &err) {
    plot_problem(err);
  }
  e.sha256 = workers::sha256_hex(e.bytes);
  plot_cache_.put(key.str(), e);
  return png_response(req, e, done);
}

} // namespace wb::api
