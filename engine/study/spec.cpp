#include "study/spec.hpp"

#include "core/text.hpp"
#include "study/embedded.hpp"
#include "study/spec_reader.hpp"

#include "energetics/power.hpp"

#include <cmath>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

namespace wb {
namespace {

// a number as a person writes it (6 significant digits)
std::string fmt(double x) { return number_text(x); }

// valijson context ["<root>", "[insect]", "[0]"] -> "/insect/0"
std::string to_pointer(const std::vector<std::string> &ctx) {
  std::string p;
  for (const auto &c : ctx) {
    if (c == "<root>")
      continue;
    std::string tok = c;
    if (tok.size() >= 2 && tok.front() == '[' && tok.back() == ']')
      tok = tok.substr(1, tok.size() - 2);
    p += "/" + json_pointer_token(tok);
  }
  return p;
}

std::unique_ptr<valijson::Schema> compile(const std::string &text) {
  auto s = std::make_unique<valijson::Schema>();
  const Json doc = Json::parse(text);
  valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
  valijson::adapters::NlohmannJsonAdapter adapter(doc);
  parser.populateSchema(adapter, *s);
  return s;
}

const valijson::Schema &compiled_schema() {
  static const std::unique_ptr<valijson::Schema> schema = compile(run_spec_schema_text());
  return *schema;
}

const valijson::Schema &compiled_result_schema() {
  static const std::unique_ptr<valijson::Schema> schema = compile(result_schema_text());
  return *schema;
}

// The allowed values of the enum at a document pointer, found by walking the schema document
// (properties, items, additionalProperties, $ref into #/definitions, oneOf/anyOf branches);
// empty when the schema has no enum there.
void collect_enum(const Json &root, const Json &node, std::vector<std::string> &out, int depth,
                  std::string *other = nullptr) {
  if (depth > 8 || !node.is_object())
    return;
  // a oneOf/anyOf branch that is not an enum: say what else the value may be
  if (other && !node.contains("enum") && !node.contains("oneOf") && !node.contains("anyOf")) {
    const Json *n = &node;
    if (node.contains("$ref") && node["$ref"].is_string()) {
      const std::string ref = node["$ref"].get<std::string>();
      if (ref.rfind("#", 0) == 0 && root.contains(Json::json_pointer(ref.substr(1))))
        n = &root.at(Json::json_pointer(ref.substr(1)));
    }
    if (n->contains("type") && (*n)["type"].is_string()) {
      const std::string t = (*n)["type"].get<std::string>();
      *other = t == "array" && n->contains("minItems") && n->contains("maxItems") &&
                       (*n)["minItems"] == (*n)["maxItems"]
                   ? "an array of " + (*n)["minItems"].dump() + " numbers"
                   : "a value of type " + t;
    }
    return;
  }
  if (node.contains("$ref") && node["$ref"].is_string()) {
    const std::string ref = node["$ref"].get<std::string>();
    if (ref.rfind("#", 0) == 0 && root.contains(Json::json_pointer(ref.substr(1))))
      collect_enum(root, root.at(Json::json_pointer(ref.substr(1))), out, depth + 1);
  }
  if (node.contains("enum"))
    for (const Json &v : node["enum"])
      out.push_back(v.is_string() ? v.get<std::string>() : v.dump());
  for (const char *k : {"oneOf", "anyOf"})
    if (node.contains(k))
      for (const Json &b : node[k])
        collect_enum(root, b, out, depth + 1, other);
}

const Json *schema_at(const Json &root, const Json *node, const std::string &token, int depth = 0) {
  if (depth > 8 || !node || !node->is_object())
    return nullptr;
  if (node->contains("$ref") && (*node)["$ref"].is_string()) {
    const std::string ref = (*node)["$ref"].get<std::string>();
    if (ref.rfind("#", 0) == 0 && root.contains(Json::json_pointer(ref.substr(1))))
      return schema_at(root, &root.at(Json::json_pointer(ref.substr(1))), token, depth + 1);
  }
  if (node->contains("properties") && (*node)["properties"].contains(token))
    return &(*node)["properties"][token];
  if (node->contains("items") && (*node)["items"].is_object())
    return &(*node)["items"];
  if (node->contains("additionalProperties") && (*node)["additionalProperties"].is_object())
    return &(*node)["additionalProperties"];
  return nullptr;
}

std::string enum_message(const Json &schema_doc, const std::string &pointer) {
  const Json *node = &schema_doc;
  std::size_t pos = 1;
  while (node && pos <= pointer.size() && !pointer.empty()) {
    const std::size_t next = pointer.find('/', pos);
    std::string tok =
        pointer.substr(pos, next == std::string::npos ? std::string::npos : next - pos);
    for (std::size_t i; (i = tok.find("~1")) != std::string::npos;)
      tok.replace(i, 2, "/");
    for (std::size_t i; (i = tok.find("~0")) != std::string::npos;)
      tok.replace(i, 2, "~");
    node = schema_at(schema_doc, node, tok);
    if (next == std::string::npos)
      break;
    pos = next + 1;
  }
  std::vector<std::string> values;
  std::string other;
  if (node)
    collect_enum(schema_doc, *node, values, 0, &other);
  if (values.empty())
    return "is not one of the values the schema allows";
  std::string m = "must be one of";
  for (std::size_t i = 0; i < values.size(); ++i)
    m += (i ? ", " : " ") + values[i];
  return other.empty() ? m : m + ", or " + other;
}

std::vector<Problem> problems_against(const valijson::Schema &schema, const Json &doc,
                                      const Json *schema_doc = nullptr) {
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter adapter(doc);
  std::vector<Problem> out;
  if (validator.validate(schema, adapter, &results))
    return out;
  valijson::ValidationResults::Error err;
  std::set<std::string> seen;
  while (results.popError(err)) {
    const std::string ptr = to_pointer(err.context);
    // valijson reports a failed if/then both for the branch and for the enclosing allOf:
    // keep the most specific messages
    if (err.description.find("Failed to validate against") != std::string::npos ||
        err.description.find("Failed to validate item") != std::string::npos)
      continue;
    std::string what = err.description;
    if (what.find("enum values") != std::string::npos)
      what = schema_doc ? enum_message(*schema_doc, ptr) : "is not one of the allowed values";
    if (seen.insert(ptr + "|" + what).second)
      out.push_back({ptr, what});
  }
  // a oneOf of an enum and another form reports both branches' complaints at one pointer:
  // the enum message (which names the other form too) is enough
  std::set<std::string> enum_at;
  for (const Problem &p : out)
    if (p.message.rfind("must be one of", 0) == 0)
      enum_at.insert(p.pointer);
  if (!enum_at.empty()) {
    std::vector<Problem> kept;
    for (Problem &p : out)
      if (!enum_at.count(p.pointer) || p.message.rfind("must be one of", 0) == 0)
        kept.push_back(std::move(p));
    out = std::move(kept);
  }
  if (out.empty())
    out.push_back({"", "document does not match its schema"});
  return out;
}

std::vector<std::string> split_csv_line(const std::string &line) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(line);
  while (std::getline(is, cur, ','))
    out.push_back(cur);
  for (auto &s : out) {
    while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t'))
      s.pop_back();
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
      s.erase(s.begin());
  }
  return out;
}

// a stroke reversal or wing rotation must be resolved by this many time steps
constexpr int kMinStepsPerTransition = 8;

AngleProgramPtr build_program(Reader &rd, const std::string &ptr, const std::string &which, Real f,
                              const ConventionMap &cmap, const std::filesystem::path &base_dir,
                              int steps_per_cycle) {
  const Json *node = rd.get(ptr);
  if (!node) {
    rd.fail(ptr, "required angle program is missing");
    return std::make_shared<ConstantProgram>(0.0);
  }
  const AffineMap &map = which == "phi" ? cmap.phi : which == "theta" ? cmap.theta : cmap.eta;
  const std::string type = rd.str_or(ptr + "/type", "");
  AngleProgramPtr p;
  bool physical = false; // already canonical (flip)
  try {
    if (type == "constant") {
      p = std::make_shared<ConstantProgram>(deg(rd.num(ptr + "/value_deg")));
    } else if (type == "fourier") {
      auto c = rd.nums(ptr + "/cos_deg", false), s = rd.nums(ptr + "/sin_deg", false);
      for (auto &x : c)
        x = deg(x);
      for (auto &x : s)
        x = deg(x);
      p = std::make_shared<FourierProgram>(f, deg(rd.num(ptr + "/offset_deg")), c, s,
                                           rd.num_or(ptr + "/phase_cycle", 0));
    } else if (type == "asin_cos") {
      const Real K = rd.num_or(ptr + "/K", 0.01);
      if (!(K > 0 && K <= 0.999)) {
        rd.fail(ptr + "/K", "must lie in (0, 0.999] (K = 1 is a triangle wave with infinite "
                            "acceleration at the reversals)");
        return std::make_shared<ConstantProgram>(0.0);
      }
      p = std::make_shared<AsinCosProgram>(f, deg(rd.num(ptr + "/amplitude_deg")), K,
                                           deg(rd.num_or(ptr + "/offset_deg", 0)),
                                           rd.num_or(ptr + "/phase_cycle", 0));
    } else if (type == "smoothed_triangle") {
      const Real d = rd.num(ptr + "/reversal_cycle");
      if (!(d > 0 && d <= 0.5)) {
        rd.fail(ptr + "/reversal_cycle", "must lie in (0, 0.5] cycles");
        return std::make_shared<ConstantProgram>(0.0);
      }
      if (d * steps_per_cycle < kMinStepsPerTransition)
        rd.fail(ptr + "/reversal_cycle", "a reversal of " + fmt(d) + " cycles spans fewer than " +
                                             std::to_string(kMinStepsPerTransition) + " of the " +
                                             std::to_string(steps_per_cycle) +
                                             " steps per cycle: raise /simulation/steps_per_cycle");
      p = std::make_shared<SmoothedTriangleProgram>(f, deg(rd.num(ptr + "/amplitude_deg")),
                                                    deg(rd.num_or(ptr + "/mean_deg", 0)), d,
                                                    rd.num_or(ptr + "/phase_cycle", 0));
    } else if (type == "flip") {
      if (which != "eta") {
        rd.fail(ptr + "/type", "a 'flip' program describes the feathering angle eta only");
        return std::make_shared<ConstantProgram>(0.0);
      }
      const Real dr = rd.num(ptr + "/rotation_cycle");
      if (!(dr > 0 && dr <= 0.5)) {
        rd.fail(ptr + "/rotation_cycle", "must lie in (0, 0.5] cycles");
        return std::make_shared<ConstantProgram>(0.0);
      }
      if (dr * steps_per_cycle < kMinStepsPerTransition)
        rd.fail(ptr + "/rotation_cycle", "a rotation of " + fmt(dr) + " cycles spans fewer than " +
                                             std::to_string(kMinStepsPerTransition) + " of the " +
                                             std::to_string(steps_per_cycle) +
                                             " steps per cycle: raise /simulation/steps_per_cycle");
      // physical mid-stroke angles of attack -> canonical eta (downstroke eta = AoA,
      // upstroke eta = 180 deg - AoA)
      p = std::make_shared<FlipProgram>(
          f, deg(rd.num(ptr + "/aoa_downstroke_deg")), deg(180 - rd.num(ptr + "/aoa_upstroke_deg")),
          dr, rd.num_or(ptr + "/advance_cycle", 0), rd.num_or(ptr + "/phase_cycle", 0));
      physical = true;
    } else if (type == "tabulated") {
      const std::string file = rd.str_or(ptr + "/file", "");
      const std::string col = rd.str_or(ptr + "/column", "");
      const std::string pcol = rd.str_or(ptr + "/phase_column", "phase");
      if (base_dir.empty()) {
        rd.fail(ptr + "/file", "the service does not read files from its disk; tabulated "
                               "programs are available through the wingbeat command line only");
        return std::make_shared<ConstantProgram>(0.0);
      }
      std::filesystem::path path(file);
      if (path.is_relative())
        path = base_dir / path;
      std::ifstream in(path);
      if (!in) {
        rd.fail(ptr + "/file", "cannot read '" + path.string() + "'");
        return std::make_shared<ConstantProgram>(0.0);
      }
      std::string line;
      std::getline(in, line);
      const auto header = split_csv_line(line);
      int ip = -1, ic = -1;
      for (std::size_t i = 0; i < header.size(); ++i) {
        if (header[i] == pcol)
          ip = static_cast<int>(i);
        if (header[i] == col)
          ic = static_cast<int>(i);
      }
      if (ip < 0 || ic < 0) {
        rd.fail(ptr + (ip < 0 ? "/phase_column" : "/column"), "column '" + (ip < 0 ? pcol : col) +
                                                                  "' not in the header of '" +
                                                                  path.string() + "'");
        return std::make_shared<ConstantProgram>(0.0);
      }
      std::vector<Real> ph, val;
      int row = 1;
      while (std::getline(in, line)) {
        ++row;
        if (line.find_first_not_of(" \t\r") == std::string::npos)
          continue;
        const auto cells = split_csv_line(line);
        try {
          if (cells.size() <= static_cast<std::size_t>(std::max(ip, ic)))
            throw std::invalid_argument("short row");
          std::size_t used_a = 0, used_b = 0;
          const Real a = std::stod(cells[ip], &used_a);
          const Real b = std::stod(cells[ic], &used_b);
          if (used_a != cells[ip].size() || used_b != cells[ic].size())
            throw std::invalid_argument("trailing characters");
          if (!std::isfinite(a) || !std::isfinite(b))
            throw std::invalid_argument("not finite");
          ph.push_back(a);
          val.push_back(deg(b));
        } catch (const std::exception &) {
          rd.fail(ptr + "/file", path.string() + " row " + std::to_string(row) +
                                     ": expected numbers in columns '" + pcol + "' and '" + col +
                                     "'");
          return std::make_shared<ConstantProgram>(0.0);
        }
      }
      p = std::make_shared<TabulatedProgram>(f, ph, val);
    } else {
      rd.fail(ptr + "/type", "unknown program type '" + type + "'");
      return std::make_shared<ConstantProgram>(0.0);
    }
  } catch (const std::invalid_argument &e) {
    rd.fail(ptr, e.what());
    return std::make_shared<ConstantProgram>(0.0);
  }
  if (rd.has(ptr + "/psi_add")) {
    p = std::make_shared<PsiAddProgram>(p, f, deg(rd.num(ptr + "/psi_add/amplitude_deg")),
                                        rd.num_or(ptr + "/psi_add/delay_cycle", 1.0 / 16),
                                        rd.num_or(ptr + "/psi_add/sign", 1));
  }
  if (!physical && (map.scale != 1 || map.offset_rad != 0))
    p = std::make_shared<AffineProgram>(p, map.scale, map.offset_rad);
  return p;
}

Wing build_wing(Reader &rd, int blades_override, int &blades_used) {
  const std::string w = "/insect/wing";
  const Real R = rd.num(w + "/length_m");
  const std::string pp = w + "/planform";
  const std::string type = rd.str_or(pp + "/type", "");
  Wing wing;
  wing.length_m = R;
  if (!(R > 0))
    return wing;
  if (type == "blade_table") {
    const auto r = rd.nums(pp + "/r_m"), wd = rd.nums(pp + "/width_m"),
               c = rd.nums(pp + "/chord_m"), m = rd.nums(pp + "/mass_kg");
    std::vector<Real> x0, l;
    const Json *ax = rd.get(pp + "/axis_over_chord");
    const std::size_t n = r.size();
    if (ax && ax->is_number())
      x0.assign(n, ax->get<Real>());
    else
      x0 = rd.nums(pp + "/axis_over_chord");
    l = rd.has(pp + "/com_offset_m") ? rd.nums(pp + "/com_offset_m") : std::vector<Real>(n, 0.0);
    const std::pair<const char *, std::size_t> lens[] = {{"width_m", wd.size()},
                                                         {"chord_m", c.size()},
                                                         {"mass_kg", m.size()},
                                                         {"axis_over_chord", x0.size()},
                                                         {"com_offset_m", l.size()}};
    bool ok = n > 0;
    if (n == 0)
      rd.fail(pp + "/r_m", "a blade table needs at least one blade");
    for (const auto &[name, len] : lens)
      if (len != n) {
        rd.fail(pp + "/" + name,
                "has " + std::to_string(len) + " entries but r_m has " + std::to_string(n));
        ok = false;
      }
    if (!ok)
      return wing;
    Real width_sum = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::string js = "/" + std::to_string(j);
      if (!(r[j] > 0 && r[j] <= R))
        rd.fail(pp + "/r_m" + js, "blade centre must lie in (0, length_m]");
      if (j > 0 && !(r[j] > r[j - 1]))
        rd.fail(pp + "/r_m" + js, "blade centres must increase from root to tip");
      if (!(wd[j] > 0))
        rd.fail(pp + "/width_m" + js, "blade width must be positive");
      if (!(c[j] > 0))
        rd.fail(pp + "/chord_m" + js, "chord must be positive");
      if (c[j] > R)
        rd.fail(pp + "/chord_m" + js,
                "chord " + fmt(c[j]) + " m is longer than the wing length " + fmt(R) + " m");
      if (m[j] < 0)
        rd.fail(pp + "/mass_kg" + js, "mass must not be negative");
      if (!(x0[j] >= 0 && x0[j] <= 1))
        rd.fail(pp + "/axis_over_chord" + (ax && ax->is_number() ? "" : js), "must lie in [0, 1]");
      width_sum += wd[j];
      wing.blades.push_back({r[j], wd[j], c[j], x0[j], m[j], l[j]});
    }
    if (width_sum > R * 1.01) // 1 %: published blade widths are rounded
      rd.fail(pp + "/width_m", "blade widths add up to more than the wing length");
    blades_used = blades_override > 0 ? blades_override : static_cast<int>(n);
    if (rd.problems.empty() && blades_used != static_cast<int>(n))
      wing = resample_wing(wing, blades_used);
    return wing;
  }
  const Real cbar = rd.num(pp + "/mean_chord_m");
  const Real x0 = rd.num(pp + "/axis_over_chord");
  const Real mass = rd.num(pp + "/mass_kg");
  if (mass < 0)
    rd.fail(pp + "/mass_kg", "mass must not be negative");
  if (cbar > R)
    rd.fail(pp + "/mean_chord_m", "mean chord is longer than the wing length");
  blades_used = blades_override > 0 ? blades_override : 20;
  if (!rd.problems.empty())
    return wing;
  try {
    if (type == "elliptic") {
      wing = elliptic_wing(R, cbar, x0, mass, blades_used);
    } else if (type == "beta") {
      wing = beta_wing(R, cbar, rd.num(pp + "/r1_over_R"), rd.num(pp + "/r2_over_R"), x0, mass,
                       blades_used);
    } else {
      rd.fail(pp + "/type", "unknown planform type '" + type + "'");
    }
  } catch (const std::invalid_argument &e) {
    rd.fail(pp, e.what());
  }
  for (std::size_t j = 0; j < wing.blades.size(); ++j)
    if (wing.blades[j].chord_m > R) {
      rd.fail(pp + "/mean_chord_m", "the resulting chord at r = " + fmt(wing.blades[j].r_m) +
                                        " m is longer than the wing length");
      break;
    }
  return wing;
}

// RFC 7386 merge patch, with one rule more: an object whose "type" differs from the
// preset's (a planform or angle program of another kind) replaces it whole.
void merge_override(Json &target, const Json &patch) {
  if (!patch.is_object() || !target.is_object()) {
    target = patch;
    return;
  }
  if (patch.contains("type") && target.contains("type") && patch["type"] != target["type"]) {
    target = patch;
    return;
  }
  for (auto it = patch.begin(); it != patch.end(); ++it) {
    if (it->is_null())
      target.erase(it.key());
    else if (target.contains(it.key()))
      merge_override(target[it.key()], *it);
    else
      target[it.key()] = *it;
  }
}

void resolve_into(const Json &spec, Json &out, std::set<std::string> &seen,
                  std::vector<Problem> &problems, const std::string &where) {
  if (spec.contains("preset")) {
    const Json &id = spec["preset"];
    const std::string name = id.is_string() ? id.get<std::string>() : "";
    const auto &ps = presets();
    auto it = ps.find(name);
    if (it == ps.end()) {
      std::string known;
      for (const auto &[k, v] : ps)
        known += (known.empty() ? "" : ", ") + k;
      problems.push_back(
          {where + "/preset", "unknown preset '" + name + "' (known: " + known + ")"});
      return;
    }
    if (!seen.insert(name).second) {
      problems.push_back({where + "/preset", "preset chain loops at '" + name + "'"});
      return;
    }
    resolve_into(it->second, out, seen, problems, where);
  }
  Json patch = spec;
  patch.erase("preset");
  merge_override(out, patch);
}

} // namespace

const std::map<std::string, Json> &presets() {
  static const std::map<std::string, Json> all = [] {
    std::map<std::string, Json> m;
    for (const auto &[id, text] : embedded_presets())
      m.emplace(id, Json::parse(text));
    return m;
  }();
  return all;
}

const std::string &run_spec_schema_text() { return embedded_schema("run_spec"); }
const std::string &result_schema_text() { return embedded_schema("result"); }

std::vector<Problem> schema_problems(const Json &doc) {
  static const Json schema_doc = Json::parse(run_spec_schema_text());
  return problems_against(compiled_schema(), doc, &schema_doc);
}

std::vector<Problem> result_schema_problems(const Json &doc) {
  return problems_against(compiled_result_schema(), doc);
}

namespace {
// preset chain + overrides + --set assignments; problems that stop the merge are thrown
Json merge_spec(const Json &spec, const std::vector<std::string> &sets) {
  if (!spec.is_object())
    throw SimError(ErrorKind::kInvalidInput, "", "a run spec must be a JSON object");
  // Overrides are partial, so the schema (with its required members) applies to the merged
  // document; merging keeps every path, so the pointers are the user's own.
  std::vector<Problem> problems;
  Json out = Json::object();
  std::set<std::string> seen;
  resolve_into(spec, out, seen, problems, "");
  if (!problems.empty())
    throw SimError(ErrorKind::kInvalidInput, problems);
  if (spec.contains("preset"))
    out["preset"] = spec["preset"];
  for (const auto &s : sets)
    apply_set(out, s);
  return out;
}
} // namespace

Json resolve_spec(const Json &spec, const std::vector<std::string> &sets) {
  Json out = merge_spec(spec, sets);
  const std::vector<Problem> problems = schema_problems(out);
  if (!problems.empty())
    throw SimError(ErrorKind::kInvalidInput, problems);
  return out;
}

// /hinge (seed 000 §II C): the feathering angle follows a torsional spring
void read_hinge(Reader &rd, RunConfig &cfg) {
  const std::string h = "/hinge";
  HingeConfig &hc = cfg.hinge;
  if (!rd.has(h))
    return;
  const std::string model = rd.str_or(h + "/model", "torsional_spring");
  hc.enabled = model == "torsional_spring";
  if (!hc.enabled || cfg.insect.wing.blades.empty()) // no wing: another problem says why
    return;
  if (!(cfg.insect.wing.mass_kg() > 0))
    rd.fail("/insect/wing", "a passive hinge needs a wing mass: its pitch inertia is what the "
                            "feathering equation divides by");
  hc.stiffness_from_fit = !rd.has(h + "/stiffness_N_m_per_rad");
  hc.stiffness_base_Nm_per_rad = hc.stiffness_from_fit
                                     ? combes_daniel_k_eta_Nm(cfg.insect.wing.mean_chord_m())
                                     : rd.num(h + "/stiffness_N_m_per_rad");
  hc.stiffness_factor = rd.num_or(h + "/stiffness_factor", 1.0);
  if (!(hc.stiffness_base_Nm_per_rad > 0))
    rd.fail(h + "/stiffness_N_m_per_rad", "the hinge stiffness must be positive");
  if (!(hc.stiffness_factor > 0))
    rd.fail(h + "/stiffness_factor", "must be positive");
  HingeOptions &o = hc.options;
  o.stiffness_Nm_per_rad = hc.stiffness_factor * hc.stiffness_base_Nm_per_rad;
  o.damping_Nms_per_rad = rd.num_or(h + "/damping_N_m_s_per_rad", 0.0);
  if (o.damping_Nms_per_rad < 0)
    rd.fail(h + "/damping_N_m_s_per_rad", "must not be negative");
  // the rest angle is read in the spec's angle convention, like the eta program
  const AffineMap eta_map = convention_map(cfg.convention).eta;
  o.rest_angle_rad =
      eta_map.apply(deg(rd.num_or(h + "/rest_angle_deg", eta_map.invert(kPi / 2) * kRadToDeg)));
  o.coupling = rd.str_or(h + "/coupling", "loose") == "tight" ? HingeOptions::Coupling::kTight
                                                              : HingeOptions::Coupling::kLoose;
  o.gravity = rd.bool_or(h + "/gravity", true);
  auto integer = [&](const std::string &ptr, int def, int lo, int hi) {
    if (!rd.has(ptr))
      return def;
    const double v = rd.num(ptr);
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      rd.fail(ptr, "must be an integer in [" + fmt(lo) + ", " + fmt(hi) + "]");
      return def;
    }
    return static_cast<int>(v);
  };
  hc.min_cycles = integer(h + "/min_cycles", 5, 2, kMaxCycles);
  hc.max_cycles = integer(h + "/max_cycles", 60, 2, kMaxCycles);
  if (hc.max_cycles < hc.min_cycles)
    rd.fail(h + "/max_cycles",
            "must be at least min_cycles (" + std::to_string(hc.min_cycles) + ")");
  hc.periodic_tolerance_rad = deg(rd.num_or(h + "/periodic_tolerance_deg", 0.01));
  if (!(hc.periodic_tolerance_rad > 0))
    rd.fail(h + "/periodic_tolerance_deg", "must be positive");
}

// /disturbance (seed 000 eqs. 12-16); needs the hinge: with a prescribed feathering angle a
// force on the wing changes nothing
void read_disturbance(Reader &rd, RunConfig &cfg) {
  const std::string d = "/disturbance";
  if (!rd.has(d))
    return;
  DisturbanceConfig &dc = cfg.disturbance;
  dc.enabled = true;
  if (!cfg.hinge.enabled)
    rd.fail(d, "an impulse disturbance needs a passive hinge (/hinge/model = "
               "\"torsional_spring\"): with a prescribed feathering angle it changes nothing");
  const Json *dir = rd.get(d + "/direction");
  if (dir && dir->is_string()) {
    const std::string s = dir->get<std::string>();
    if (s == "down")
      dc.direction = Vec3(0, 0, -1);
    else if (s == "up")
      dc.direction = Vec3(0, 0, 1);
    else if (s == "forward")
      dc.direction = Vec3(1, 0, 0);
    else if (s == "backward")
      dc.direction = Vec3(-1, 0, 0);
    else
      rd.fail(d + "/direction", "must be down, up, forward, backward or a vector");
  } else if (dir) {
    const Vec3 v = rd.vec3_or(d + "/direction", dc.direction);
    if (!(v.norm() > 0))
      rd.fail(d + "/direction", "must not be the zero vector");
    else
      dc.direction = v.normalized();
  }
  dc.magnitude_wing_weights = rd.num_or(d + "/magnitude_wing_weights", 150);
  if (!(dc.magnitude_wing_weights >= 0) || dc.magnitude_wing_weights > 1e6)
    rd.fail(d + "/magnitude_wing_weights", "must be in [0, 1e6]");
  const Real sc = rd.num_or(d + "/start_cycle", 3);
  if (!(sc >= 1 && sc <= 100) || sc != std::floor(sc))
    rd.fail(d + "/start_cycle", "must be an integer in [1, 100]");
  else
    dc.start_cycle = static_cast<int>(sc);
  dc.start_phase_cycle = rd.num_or(d + "/start_phase_cycle", 0.25);
  if (!(dc.start_phase_cycle >= 0 && dc.start_phase_cycle < 1))
    rd.fail(d + "/start_phase_cycle", "must be in [0, 1) (0.25 = mid-downstroke)");
  dc.duration_cycle = rd.num_or(d + "/duration_cycle", 0.1);
  if (!(dc.duration_cycle > 0 && dc.duration_cycle <= 10))
    rd.fail(d + "/duration_cycle", "must be in (0, 10] cycles");
  const Real nc = rd.num_or(d + "/cycles", 10);
  if (!(nc >= 1 && nc <= kMaxCycles) || nc != std::floor(nc))
    rd.fail(d + "/cycles", "must be an integer in [1, " + std::to_string(kMaxCycles) + "]");
  else
    dc.cycles = static_cast<int>(nc);
  if ((dc.start_cycle - 1) + dc.start_phase_cycle + dc.duration_cycle + 1 > dc.cycles)
    rd.fail(d + "/cycles", "must leave at least one cycle after the impulse ends (start_cycle " +
                               std::to_string(dc.start_cycle) + ")");
  dc.recovery_tolerance = rd.num_or(d + "/recovery_tolerance", 0.01);
  if (!(dc.recovery_tolerance > 0 && dc.recovery_tolerance < 1))
    rd.fail(d + "/recovery_tolerance", "must be in (0, 1)");
}

// /bending (seed 002): the stiffness distribution and the analysis options
void read_bending(Reader &rd, RunConfig &cfg) {
  const std::string b = "/bending";
  if (!rd.has(b))
    return;
  BendingConfig &bc = cfg.bending;
  bc.enabled = true;
  if (cfg.hinge.enabled)
    rd.fail(b, "the bending analysis takes the prescribed (rigid) feathering; it does not "
               "combine with /hinge");
  BendingOptions &o = bc.options;
  o.steps_per_cycle = cfg.sim.steps_per_cycle;
  const std::string st = b + "/stiffness";
  const std::string type = rd.str_or(st + "/type", "calliphora_seed002");
  if (type == "logistic") {
    const Real root = rd.num(st + "/root_EI_N_m2"), slope = rd.num(st + "/slope_per_mm"),
               mid = rd.num(st + "/midpoint_mm");
    o.stiffness = SpanwiseStiffness::logistic(root, slope, mid);
  } else if (type == "table") {
    o.stiffness = SpanwiseStiffness::table(rd.nums(st + "/r_m"), rd.nums(st + "/EI_N_m2"));
  } else if (type != "calliphora_seed002") {
    rd.fail(st + "/type", "must be calliphora_seed002, logistic or table");
  }
  if (rd.has(b + "/thickness_m"))
    o.thickness_m = rd.nums(b + "/thickness_m");
  o.elastic_efficiency = rd.num_or(b + "/elastic_efficiency", 0.8);
  o.magnus_in_load = rd.bool_or(b + "/magnus_in_load", false);
  const Real bins = rd.num_or(b + "/profile_bins", 10);
  if (!(bins >= 1 && bins <= 1000) || bins != std::floor(bins))
    rd.fail(b + "/profile_bins", "must be an integer in [1, 1000]");
  else
    o.profile_bins = static_cast<int>(bins);
  o.reversal_window_cycle = rd.num_or(b + "/reversal_window_cycle", 0.1);
  if (rd.problems.empty())
    for (const Problem &p : bending_problems(cfg.insect.wing, cfg.frequency_hz, o)) {
      // pointers relative to the options: the wing's into /insect, the frequency's into
      // /kinematics, the stiffness's with the spec's key names, the rest into /bending
      std::string ptr = p.pointer;
      for (const auto &[from, to] :
           {std::pair<std::string, std::string>{"ei_root_Nm2", "root_EI_N_m2"},
            {"ei_Nm2", "EI_N_m2"}})
        if (const auto i = ptr.find(from); i != std::string::npos)
          ptr.replace(i, from.size(), to);
      if (ptr.rfind("/wing", 0) == 0)
        rd.fail("/insect" + ptr, p.message);
      else if (ptr == "/frequency_hz")
        rd.fail("/kinematics/frequency_hz", p.message);
      else
        rd.fail(b + ptr, p.message);
    }
}

// /chordwise (seed 001 eq. A3): the beam, its material and the coupling
void read_chordwise(Reader &rd, RunConfig &cfg) {
  const std::string c = "/chordwise";
  if (!rd.has(c))
    return;
  ChordwiseConfig &cc = cfg.chordwise;
  cc.enabled = true;
  if (cfg.hinge.enabled || cfg.bending.enabled)
    rd.fail(c, "the chordwise beam sets its own passive pitch; it does not combine with /hinge "
               "or /bending");
  ChordwiseOptions &o = cc.options;
  o.steps_per_cycle = cfg.sim.steps_per_cycle;
  auto positive = [&](const std::string &key, Real def, Real hi) {
    const Real v = rd.num_or(c + "/" + key, def);
    if (!(v > 0 && v <= hi))
      rd.fail(c + "/" + key, "must be in (0, " + fmt(hi) + "]");
    return v;
  };
  if (rd.has(c + "/youngs_modulus_Pa") && rd.has(c + "/frequency_ratio"))
    rd.fail(c + "/frequency_ratio", "give Young's modulus or the frequency ratio f/f1, not both");
  o.youngs_modulus_Pa = positive("youngs_modulus_Pa", o.youngs_modulus_Pa, 1e13);
  if (rd.has(c + "/frequency_ratio"))
    cc.frequency_ratio = positive("frequency_ratio", 1, 100);
  o.thickness_over_chord = positive("thickness_over_chord", o.thickness_over_chord, 0.5);
  o.wing_density_kg_m3 = positive("wing_density_kg_m3", o.wing_density_kg_m3, 1e5);
  const Real el = rd.num_or(c + "/elements", o.elements);
  if (!(el >= 1 && el <= 200) || el != std::floor(el))
    rd.fail(c + "/elements", "must be an integer in [1, 200]");
  else
    o.elements = static_cast<int>(el);
  o.leading_edge = rd.str_or(c + "/leading_edge", "clamped") == "hinged" ? LeadingEdge::kHinged
                                                                         : LeadingEdge::kClamped;
  o.hinge_stiffness = rd.num_or(c + "/hinge_stiffness", 0);
  if (!(o.hinge_stiffness >= 0))
    rd.fail(c + "/hinge_stiffness", "must not be negative");
  o.load_distribution = rd.str_or(c + "/load_distribution", "centre_of_pressure") == "uniform"
                            ? ChordLoadDistribution::kUniform
                            : ChordLoadDistribution::kCentreOfPressure;
  o.passive_angle = rd.str_or(c + "/passive_angle", "fitted_chord_line") == "trailing_edge"
                        ? PassiveAngle::kTrailingEdge
                        : PassiveAngle::kFittedChordLine;
  o.rayleigh_mass = rd.num_or(c + "/rayleigh_mass", 0);
  o.rayleigh_stiffness = rd.num_or(c + "/rayleigh_stiffness", 0);
  if (!(o.rayleigh_mass >= 0))
    rd.fail(c + "/rayleigh_mass", "must not be negative");
  if (!(o.rayleigh_stiffness >= 0))
    rd.fail(c + "/rayleigh_stiffness", "must not be negative");
  const Real mn = rd.num_or(c + "/min_cycles", 3), mx = rd.num_or(c + "/max_cycles", 60);
  if (!(mn >= 1 && mn <= kMaxCycles) || mn != std::floor(mn))
    rd.fail(c + "/min_cycles", "must be an integer in [1, " + std::to_string(kMaxCycles) + "]");
  else
    cc.min_cycles = static_cast<int>(mn);
  if (!(mx >= mn && mx <= kMaxCycles) || mx != std::floor(mx))
    rd.fail(c + "/max_cycles",
            "must be an integer in [min_cycles, " + std::to_string(kMaxCycles) + "]");
  else
    cc.max_cycles = static_cast<int>(mx);
  cc.periodic_tolerance_rad = deg(positive("periodic_tolerance_deg", 0.01, 90));
  if (static_cast<double>(cfg.sim.blades) * cfg.sim.steps_per_cycle * cc.max_cycles > kMaxWork)
    rd.fail(c + "/max_cycles", "blades x steps_per_cycle x max_cycles exceeds the limit of 2e8 "
                               "element evaluations per wing");
}

RunConfig build_config(const Json &resolved, const std::filesystem::path &base_dir) {
  Reader rd(resolved);
  RunConfig cfg;
  cfg.spec = resolved;

  // simulation size and limits
  // counts are read as doubles and range-checked before the cast (a cast of 1e308 is UB)
  auto count = [&](const char *ptr, double def, double lo, double hi) {
    if (!rd.has(ptr))
      return static_cast<int>(def);
    const double v = rd.num(ptr);
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      rd.fail(ptr, "must be an integer in [" + fmt(lo) + ", " + fmt(hi) + "]");
      return static_cast<int>(def);
    }
    return static_cast<int>(v);
  };
  const int blades_override = count("/simulation/blades", 0, 1, kMaxBlades);
  cfg.sim.steps_per_cycle = count("/simulation/steps_per_cycle", 200, 8, kMaxStepsPerCycle);
  cfg.sim.cycles = count("/simulation/cycles", 1, 1, kMaxCycles);
  cfg.sim.time_series = rd.bool_or("/output/time_series", true);
  cfg.sim.csv = rd.bool_or("/output/csv", true);
  cfg.sim.plots = rd.bool_or("/output/plots", true);

  // a CFD run (/cfd) has bodies in a flow instead of an insect and its kinematics
  if (rd.has("/cfd")) {
    read_cfd(rd, cfg);
    cfg.insect.name = rd.str_or("/name", "cfd");
    if (!rd.problems.empty())
      throw SimError(ErrorKind::kInvalidInput, rd.problems);
    return cfg;
  }
  // a flexible-wing CFD run (/flexible_wing): the strip of seed 001 in its own flow
  if (rd.has("/flexible_wing")) {
    read_flexible_wing(rd, cfg);
    cfg.insect.name = rd.str_or("/name", "flexible wing");
    if (!rd.problems.empty())
      throw SimError(ErrorKind::kInvalidInput, rd.problems);
    return cfg;
  }

  // morphology
  cfg.insect.name = rd.str_or("/insect/name", rd.str_or("/name", "insect"));
  cfg.insect.body.mass_kg = rd.num("/insect/body/mass_kg");
  if (!(cfg.insect.body.mass_kg > 0))
    rd.fail("/insect/body/mass_kg", "body mass must be positive");
  cfg.insect.body.pitch_inertia_kg_m2 = rd.num_or("/insect/body/pitch_inertia_kg_m2", 0);
  if (cfg.insect.body.pitch_inertia_kg_m2 < 0)
    rd.fail("/insect/body/pitch_inertia_kg_m2", "must not be negative");
  cfg.insect.body.length_m = rd.num_or("/insect/body/length_m", 0);
  cfg.insect.body.hinge_right_m = rd.vec3_or("/insect/body/hinge_right_m", Vec3::Zero());
  int blades_used = 0;
  cfg.insect.wing = build_wing(rd, blades_override, blades_used);
  cfg.sim.blades = blades_used;
  if (rd.problems.empty() && 2 * cfg.insect.wing.mass_kg() > cfg.insect.body.mass_kg)
    rd.fail("/insect/body/mass_kg",
            "body mass (wings included) is less than the mass of the two wings");
  if (static_cast<double>(blades_used) * cfg.sim.steps_per_cycle * cfg.sim.cycles > kMaxWork)
    rd.fail(
        "/simulation",
        "blades x steps_per_cycle x cycles exceeds the limit of 2e8 element evaluations per wing");

  // kinematics
  const std::string k = "/kinematics";
  cfg.frequency_hz = rd.num(k + "/frequency_hz");
  if (!(cfg.frequency_hz > 0))
    rd.fail(k + "/frequency_hz", "frequency must be positive");
  const std::string conv = rd.str_or(k + "/convention", "wingbeat");
  if (auto c = parse_convention(conv))
    cfg.convention = *c;
  else
    rd.fail(k + "/convention", "unknown convention '" + conv + "'");
  const ConventionMap cmap = convention_map(cfg.convention);
  const Real f = cfg.frequency_hz > 0 ? cfg.frequency_hz : 1;
  const int spc = cfg.sim.steps_per_cycle;
  cfg.angles.phi = build_program(rd, k + "/phi", "phi", f, cmap, base_dir, spc);
  cfg.angles.theta = build_program(rd, k + "/theta", "theta", f, cmap, base_dir, spc);
  cfg.angles.eta = build_program(rd, k + "/eta", "eta", f, cmap, base_dir, spc);
  const Real chi = deg(rd.num_or(k + "/body_angle_deg", 0));
  const Real beta = cmap.stroke_plane.apply(deg(rd.num_or(k + "/stroke_plane_deg", 0)));
  const std::string ref = rd.str_or(k + "/stroke_plane_reference", "horizontal");
  cfg.body.body_angle_rad = chi;
  cfg.body.stroke_plane_body_rad = ref == "body" ? beta : beta + chi;
  cfg.body.pitch_rate_rad_s = rd.num_or(k + "/body_pitch_rate_rad_s", 0);
  cfg.body.velocity_m_s = rd.vec3_or(k + "/body_velocity_m_s", Vec3::Zero());
  cfg.body.wind_m_s = rd.vec3_or(k + "/wind_m_s", Vec3::Zero());

  // aerodynamics
  const std::string a = "/aero";
  cfg.aero.air_density_kg_m3 = rd.num_or(a + "/air_density_kg_m3", kAirDensity_kg_m3);
  cfg.air_viscosity_m2_s = rd.num_or(a + "/air_viscosity_m2_s", kAirViscosity_m2_s);
  const std::string coef = rd.str_or(a + "/coefficients", "dickinson1999");
  if (auto c = TranslationalCoefficients::by_name(coef))
    cfg.aero.coefficients = *c;
  else
    rd.fail(a + "/coefficients", "unknown coefficient set '" + coef + "'");
  const std::string rot = rd.str_or(a + "/rotational", "theory");
  cfg.aero.rotational = rot == "off"        ? RotationalModel::kOff
                        : rot == "measured" ? RotationalModel::kMeasured
                                            : RotationalModel::kTheory;
  cfg.aero.added_mass = rd.bool_or(a + "/added_mass", true);
  cfg.aero.added_mass_coefficient = rd.num_or(a + "/added_mass_coefficient", 1.0);
  cfg.aero.magnus = rd.bool_or(a + "/magnus", false);
  cfg.aero.translational = rd.bool_or(a + "/translational", true);
  cfg.aero.inertia = rd.bool_or(a + "/inertia", true);
  cfg.induced_velocity = rd.str_or(a + "/induced_velocity", "none") == "rankine_froude";
  const std::string amf = rd.str_or(a + "/added_mass_acceleration", "material");
  cfg.aero.added_mass_form = amf == "impulse" ? AeroOptions::AddedMassForm::kImpulse
                             : amf == "normal_velocity_rate"
                                 ? AeroOptions::AddedMassForm::kNormalRate
                                 : AeroOptions::AddedMassForm::kMaterial;
  cfg.aero.three_quarter_chord_stream =
      rd.str_or(a + "/stream_point", "axis") == "three_quarter_chord";
  cfg.aero.center_of_pressure =
      rd.str_or(a + "/center_of_pressure", "quarter_chord") == "whitney_wood2010"
          ? AeroOptions::CenterOfPressure::kWhitneyWood2010
          : AeroOptions::CenterOfPressure::kQuarterChord;

  read_hinge(rd, cfg);
  read_disturbance(rd, cfg);
  read_bending(rd, cfg);
  read_chordwise(rd, cfg);
  read_flight(rd, cfg);
  read_control(rd, cfg, base_dir);
  if (cfg.hinge.enabled) {
    const int cycles =
        cfg.hinge.max_cycles + (cfg.disturbance.enabled ? cfg.disturbance.cycles : 0);
    if (static_cast<double>(cfg.sim.blades) * cfg.sim.steps_per_cycle * cycles > kMaxWork)
      rd.fail("/hinge/max_cycles", "blades x steps_per_cycle x (max_cycles + disturbance cycles) "
                                   "exceeds the limit of 2e8 element evaluations per wing");
  }

  if (!rd.problems.empty())
    throw SimError(ErrorKind::kInvalidInput, rd.problems);
  return cfg;
}

RunConfig load_config(const Json &spec, const std::filesystem::path &base_dir,
                      const std::vector<std::string> &sets) {
  // schema and physics problems together: the physics reader checks every type itself, so it
  // runs on a document that failed the schema; a pointer the schema named is not named twice
  const Json merged = merge_spec(spec, sets);
  std::vector<Problem> problems = schema_problems(merged);
  try {
    RunConfig cfg = build_config(merged, base_dir);
    if (problems.empty())
      return cfg;
  } catch (const SimError &e) {
    std::set<std::string> named;
    for (const auto &p : problems)
      named.insert(p.pointer);
    for (const auto &p : e.problems())
      if (!named.count(p.pointer))
        problems.push_back(p);
  }
  throw SimError(ErrorKind::kInvalidInput, problems);
}

void apply_set(Json &spec, const std::string &assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || assignment.empty() || assignment[0] != '/')
    throw SimError(ErrorKind::kInvalidInput, "--set",
                   "expected /json/pointer=value, got '" + assignment + "'");
  const std::string ptr = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  if (ptr == "/preset" || ptr.rfind("/preset/", 0) == 0)
    throw SimError(ErrorKind::kInvalidInput, ptr,
                   "the preset is chosen with --preset or the spec's \"preset\" member, not --set");
  Json value;
  try {
    value = Json::parse(text);
  } catch (const Json::out_of_range &) {
    throw SimError(ErrorKind::kInvalidInput, ptr, "number out of range: " + text);
  } catch (const Json::parse_error &) {
    value = text; // a bare word is a string
  }
  try {
    const Json::json_pointer jp(ptr);
    // an array index may name an element or the end, not leave a gap of nulls
    const Json::json_pointer parent = jp.parent_pointer();
    if (!jp.empty() && spec.contains(parent) && spec.at(parent).is_array()) {
      const std::string last = jp.back();
      const std::size_t size = spec.at(parent).size();
      if (last != "-" &&
          (last.empty() || last.find_first_not_of("0123456789") != std::string::npos ||
           std::stoull(last) > size))
        throw SimError(ErrorKind::kInvalidInput, ptr,
                       "index " + last + " is outside the array of " + std::to_string(size) +
                           " entries");
    }
    spec[jp] = value;
  } catch (const Json::exception &e) {
    throw SimError(ErrorKind::kInvalidInput, ptr, std::string("cannot set: ") + e.what());
  }
}

Json read_json_file(const std::filesystem::path &path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw SimError(ErrorKind::kIo, "", "cannot read '" + path.string() + "': not a file");
  std::ifstream in(path);
  if (!in)
    throw SimError(ErrorKind::kIo, "", "cannot read '" + path.string() + "'");
  try {
    return Json::parse(in);
  } catch (const Json::exception &e) { // parse errors and numbers out of range (1e400)
    throw SimError(ErrorKind::kInvalidInput, "",
                   "'" + path.string() + "' is not valid JSON: " + e.what());
  }
}

std::string json_pointer_token(const std::string &t) {
  std::string s;
  for (char ch : t) {
    if (ch == '~')
      s += "~0";
    else if (ch == '/')
      s += "~1";
    else
      s += ch;
  }
  return s;
}

} // namespace wb
