#include "report/run_plots.hpp"

#include "core/text.hpp"
#include "render/gl_context.hpp"
#include "render/plots.hpp"
#include "render/renderer.hpp"
#include "render/ticks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace wb::report {

namespace {

using render::Figure;

[[noreturn]] void bad(const std::string &pointer, const std::string &message) {
  throw SimError(ErrorKind::kInvalidInput, pointer, message);
}

struct Column {
  std::string unit;
  const Json *values = nullptr;
};

std::map<std::string, Column> columns_of(const Json &result) {
  std::map<std::string, Column> out;
  const auto ts = result.find("time_series");
  if (ts == result.end() || !ts->is_object() || !ts->contains("columns") ||
      !(*ts)["columns"].is_object())
    return out;
  for (const auto &[name, col] : (*ts)["columns"].items()) {
    if (!col.is_object() || !col.contains("values") || !col["values"].is_array())
      continue;
    out[name] = Column{col.value("unit", ""), &col["values"]};
  }
  return out;
}

std::vector<double> numbers(const Json &arr) {
  std::vector<double> v;
  v.reserve(arr.size());
  for (const auto &x : arr)
    v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

// readable legend names of the common columns
std::string curve_label(const std::string &column) {
  static const std::map<std::string, std::string> kNames = {
      {"phi_deg", "stroke angle \xCF\x86"},
      {"theta_deg", "deviation \xCE\xB8"},
      {"eta_deg", "feathering \xCE\xB7"},
      {"aoa_r2_deg", "angle of attack at r\xE2\x82\x82"},
      {"force_z_N", "vertical, both wings"},
      {"force_x_N", "horizontal, both wings"},
      {"left_force_z_N", "vertical, left wing"},
      {"right_force_z_N", "vertical, right wing"},
      {"aero_power_W", "aerodynamic"},
      {"inertial_power_W", "inertial"},
      {"total_power_W", "total (aerodynamic + inertial)"},
      {"eta_rigid_deg", "feathering \xCE\xB7, rigid program"},
      {"left_eta_deg", "feathering \xCE\xB7, left wing"},
      {"eta_reference_deg", "feathering \xCE\xB7, undisturbed cycle"},
      {"right_hinge_torque_N_m", "spring and damper torque (right wing)"},
      {"right_hinge_aero_torque_N_m", "aerodynamic torque about the axis (right wing)"},
      {"right_hinge_motor_torque_N_m", "flight motor torque magnitude (right wing)"},
      {"cz_e", "C_z,e, one-period mean / undisturbed mean"},
      {"force_z_reference_N", "vertical, undisturbed cycle"},
      {"passive_pitch_deg", "passive pitch \xCE\xB4 (right wing)"},
      {"left_passive_pitch_deg", "passive pitch \xCE\xB4 (left wing)"},
      {"bending_root_moment_N_m", "total load"},
      {"bending_root_moment_aero_N_m", "aerodynamic load"},
      {"bending_root_moment_inertial_N_m", "inertial load"},
      {"bending_tip_deflection_deg", "seed 002 eq. A11 (blade sum)"},
      {"bending_tip_deflection_beam_deg", "beam (M / EI integrated twice)"},
      {"bending_epe_J", "EPE, seed 002 eq. 2 (blade sum)"},
      {"bending_strain_energy_beam_J", "strain energy of the beam"},
  };
  if (auto it = kNames.find(column); it != kNames.end())
    return it->second;
  return split_unit(column).first;
}

struct Kind {
  const char *name, *title, *quantity;
  std::array<const char *, 4> defaults;
  const char *needs = nullptr; // the plot fits a result only with this column
};
constexpr std::array<Kind, 11> kCycleKinds = {{
    {"kinematics", "Wing kinematics", "angle", {"phi_deg", "theta_deg", "eta_deg", "aoa_r2_deg"}},
    {"forces",
     "Aerodynamic forces",
     "force",
     {"force_z_N", "left_force_z_N", "right_force_z_N", "force_x_N"}},
    {"power", "Power", "power", {"aero_power_W", "inertial_power_W", "total_power_W", nullptr}},
    // passive feathering hinge (seed 000 Fig. 4): eta against the rigid program
    {"feathering",
     "Passive feathering against the rigid program",
     "angle",
     {"eta_deg", "eta_rigid_deg", "eta_reference_deg", nullptr},
     "eta_rigid_deg"},
    // chordwise beam (seed 001 eq. A3 on the blade-element model)
    {"passive_pitch",
     "Passive pitch of the chordwise-flexible wing",
     "angle",
     {"passive_pitch_deg", "left_passive_pitch_deg", nullptr, nullptr},
     "passive_pitch_deg"},
    {"hinge",
     "Feathering hinge torques",
     "torque",
     {"right_hinge_torque_N_m", "right_hinge_aero_torque_N_m", nullptr, nullptr},
     "right_hinge_torque_N_m"},
    // impulse disturbance (seed 000 eq. 16, Fig. 15)
    {"recovery",
     "Vertical force after the impulse, C_z,e (seed 000 eq. 16)",
     "C_z,e",
     {"cz_e", nullptr, nullptr, nullptr},
     "cz_e"},
    {"disturbed_force",
     "Vertical force, disturbed and undisturbed",
     "force",
     {"force_z_N", "force_z_reference_N", nullptr, nullptr},
     "force_z_reference_N"},
    // spanwise bending (seed 002 Figs. 4-5), right wing
    {"bending_moment",
     "Bending moment at the wing root (right wing)",
     "moment",
     {"bending_root_moment_N_m", "bending_root_moment_aero_N_m", "bending_root_moment_inertial_N_m",
      nullptr},
     "bending_root_moment_N_m"},
    {"tip_deflection",
     "Wing-tip deflection (right wing)",
     "angle",
     {"bending_tip_deflection_deg", "bending_tip_deflection_beam_deg", nullptr, nullptr},
     "bending_tip_deflection_deg"},
    {"elastic_energy",
     "Elastic potential energy over the cycle (right wing)",
     "energy",
     {"bending_epe_J", "bending_strain_energy_beam_J", nullptr, nullptr},
     "bending_epe_J"},
}};

// spanwise profiles of a bending analysis (seed 002 Figs. 6-7): one line per time bin
struct ProfileKind {
  const char *name, *title, *quantity, *column, *x_column;
};
constexpr std::array<ProfileKind, 3> kProfileKinds = {{
    {"spanwise_moment", "Local bending moment along the span, by time bin (seed 002 Fig. 6)",
     "moment", "moment_N_m", "station_m"},
    {"spanwise_epe", "Elastic potential energy along the span, by time bin (seed 002 Fig. 7)",
     "energy", "epe_J", "r_m"},
    {"spanwise_load", "Normal load along the span, by time bin", "force", "normal_aero_force_N",
     "r_m"},
}};

std::vector<std::string> present(const std::map<std::string, Column> &cols, const Kind &k) {
  std::vector<std::string> out;
  for (const char *c : k.defaults)
    if (c && cols.count(c))
      out.push_back(c);
  return out;
}

const Json *find_pointer(const Json &doc, const char *pointer) {
  const Json::json_pointer p(pointer);
  return doc.contains(p) ? &doc.at(p) : nullptr;
}

double number_at(const Json &doc, const char *pointer, double fallback) {
  const Json *v = find_pointer(doc, pointer);
  return v && v->is_number() ? v->get<double>() : fallback;
}

// downstroke: where the stroke angle increases (forward, KINEMATICS.md), as t/T intervals
std::vector<std::pair<double, double>> downstroke_of(const std::vector<double> &t,
                                                     const std::vector<double> &phi) {
  std::vector<std::pair<double, double>> out;
  const std::size_t n = std::min(t.size(), phi.size());
  if (n < 2)
    return out;
  auto rising = [&](std::size_t i) { return phi[(i + 1) % n] > phi[i]; };
  // the end of the record: one period for a periodic cycle, the last sample's end otherwise
  const double end = t[n - 1] > 1.0 ? t[n - 1] + (t[n - 1] - t[n - 2]) : 1.0;
  auto time = [&](std::size_t i) { return i < n ? t[i] : end; };
  std::size_t i = 0;
  while (i < n) {
    if (!rising(i)) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < n && rising(i))
      ++i;
    out.emplace_back(time(start), time(i));
  }
  return out;
}

std::string plain(double v) { return number_text(v); }

std::string footnote_of(const Json &result, const PlotOptions &opt) {
  std::string s = opt.footnote;
  const Json *preset = find_pointer(result, "/spec/preset");
  if (preset && preset->is_string())
    s += (s.empty() ? "" : " \xC2\xB7 ") + preset->get<std::string>();
  const Json *hash = find_pointer(result, "/metadata/spec_hash");
  if (hash && hash->is_string())
    s += (s.empty() ? "" : " \xC2\xB7 ") + std::string("spec ") + hash->get<std::string>();
  const Json *model = find_pointer(result, "/metadata/model");
  if (model && model->is_string())
    s += (s.empty() ? "" : " \xC2\xB7 ") + model->get<std::string>();
  return s + (s.empty() ? "" : " \xC2\xB7 ") + "wingbeat";
}

Figure cycle_figure(const Json &result, const Kind &kind, const PlotOptions &opt) {
  const auto cols = columns_of(result);
  std::vector<std::string> qs = opt.quantities.empty() ? present(cols, kind) : opt.quantities;
  if (qs.empty())
    bad("/time_series", "the result has no time series columns for the " + std::string(kind.name) +
                            " plot (output.time_series off?)");
  std::string unit;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const auto it = cols.find(qs[i]);
    if (it == cols.end())
      bad("/quantities/" + std::to_string(i), "no time series column '" + qs[i] + "'");
    if (i == 0)
      unit = it->second.unit;
    else if (it->second.unit != unit)
      bad("/quantities/" + std::to_string(i), "'" + qs[i] + "' is in " + it->second.unit +
                                                  ", the plot's first quantity in " + unit +
                                                  "; one plot shows one unit");
  }
  const auto t_col = cols.find("t_s");
  if (t_col == cols.end())
    bad("/time_series/columns/t_s", "the time series has no time column t_s");
  const std::vector<double> t = numbers(*t_col->second.values);
  const double f = number_at(result, "/spec/kinematics/frequency_hz", 0);
  if (!(f > 0))
    bad("/spec/kinematics/frequency_hz", "the result has no wingbeat frequency");
  std::vector<double> tau(t.size());
  const double t0 = t.empty() ? 0 : t.front();
  for (std::size_t i = 0; i < t.size(); ++i)
    tau[i] = (t[i] - t0) * f;

  render::CyclePlot p;
  // a record of several cycles (a disturbance) is not periodic: drawn once, over its span
  const double span = tau.empty() ? 0 : tau.back() + (tau.size() > 1 ? tau[1] - tau[0] : 0);
  if (span > 1.0 + 1e-6) {
    p.periodic = false;
    if (opt.cycles != 1)
      bad("/cycles", "this time series covers " + plain(span) +
                         " cycles of a non-periodic record; cycles must be 1");
    const auto fp = cols.find("disturbance_force_N");
    if (fp != cols.end()) {
      const std::vector<double> f_p = numbers(*fp->second.values);
      for (std::size_t i = 0; i < f_p.size() && i < tau.size(); ++i)
        if (f_p[i] > 0 && (i == 0 || !(f_p[i - 1] > 0))) {
          std::size_t j = i;
          while (j + 1 < f_p.size() && f_p[j + 1] > 0)
            ++j;
          p.marks.emplace_back(tau[i], j + 1 < tau.size() ? tau[j + 1] : tau[j]);
        }
      p.mark_label = "impulse";
    } else if (const auto phi = cols.find("phi_deg"); phi != cols.end()) {
      p.marks = downstroke_of(tau, numbers(*phi->second.values));
      p.mark_label = "downstroke";
    }
  }
  p.title = kind.title;
  p.zero_line = std::string(kind.name) != "recovery";
  if (!opt.quantities.empty()) // the plot's own curves are replaced: its title would mislead
    p.title = "Time series";
  p.quantity = opt.quantities.empty() ? kind.quantity : "value";
  if (!opt.quantities.empty() && qs.size() == 1)
    p.quantity = split_unit(qs[0]).first;
  p.unit = unit;
  p.t_over_T = tau;
  p.cycles = opt.cycles;
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.footnote = footnote_of(result, opt);
  if (const auto phi = cols.find("phi_deg"); phi != cols.end())
    p.downstroke = downstroke_of(tau, numbers(*phi->second.values));
  for (std::size_t i = 0; i < qs.size(); ++i) {
    render::Curve c;
    c.label = curve_label(qs[i]);
    c.y = numbers(*cols.at(qs[i]).values);
    c.dashed = qs[i].rfind("right_", 0) == 0;
    if (qs[i] == "total_power_W") {
      c.shade_negative = true;
      c.negative_label = "negative total power (elastic storage)";
    }
    p.curves.push_back(std::move(c));
  }
  return render::cycle_plot(p);
}

// the right wing seen from its side: arc lengths at radius r along and normal to the stroke
// plane, chords through the rotation axis (KINEMATICS.md: eta = 0 chord in the stroke plane,
// leading edge forward; 90 deg normal to it, leading edge up)
Figure stroke_figure(const Json &result, const PlotOptions &opt) {
  const auto cols = columns_of(result);
  for (const char *c : {"phi_deg", "theta_deg", "eta_deg"})
    if (!cols.count(c))
      bad("/time_series/columns/" + std::string(c), "the stroke diagram needs " + std::string(c));
  const std::vector<double> phi = numbers(*cols.at("phi_deg").values),
                            theta = numbers(*cols.at("theta_deg").values),
                            eta = numbers(*cols.at("eta_deg").values);
  const double R_mm = 1e3 * number_at(result, "/spec/insect/wing/length_m", 0);
  if (!(R_mm > 0))
    bad("/spec/insect/wing/length_m", "the result has no wing length");
  const double r2 = number_at(result, "/summary/r2_over_R", 0.55);
  const double chord_mm = 1e3 * number_at(result, "/summary/mean_chord_m", R_mm * 0.3e-3);
  const double axis = number_at(result, "/spec/insect/wing/planform/axis_over_chord", 0.25);
  render::StrokePlot p;
  p.title = "Stroke diagram: wing tip path and chords at r\xE2\x82\x82";
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.footnote = footnote_of(result, opt);
  std::size_t n = std::min({phi.size(), theta.size(), eta.size()});
  // a record of several cycles (a disturbance): the diagram draws its first cycle
  const double f = number_at(result, "/spec/kinematics/frequency_hz", 0);
  if (const auto tc = cols.find("t_s"); tc != cols.end() && f > 0) {
    const std::vector<double> t = numbers(*tc->second.values);
    std::size_t m = 0;
    while (m < t.size() && (t[m] - t.front()) * f < 1.0 - 1e-9)
      ++m;
    n = std::min(n, std::max<std::size_t>(m, 2));
  }
  for (std::size_t i = 0; i < n; ++i) {
    p.tip_x.push_back(R_mm * phi[i] * M_PI / 180);
    p.tip_y.push_back(R_mm * theta[i] * M_PI / 180);
  }
  // with little deviation the two half strokes would draw over each other: the upstroke row
  // is then drawn 1.6 chords lower, and the legend says so
  double dev = 0;
  for (std::size_t i = 0; i < n; ++i)
    dev = std::max(dev, std::abs(r2 * R_mm * theta[i] * M_PI / 180));
  const double up_offset = dev < 0.5 * chord_mm ? -1.6 * chord_mm : 0.0;
  if (up_offset != 0)
    p.upstroke_note = " (drawn 1.6 chords lower)";
  const std::size_t chords = 24;
  for (std::size_t k = 0; k < chords && n > 1; ++k) {
    const std::size_t i = k * n / chords;
    const bool down = phi[(i + 1) % n] > phi[i];
    const double x = r2 * R_mm * phi[i] * M_PI / 180,
                 y = r2 * R_mm * theta[i] * M_PI / 180 + (down ? 0.0 : up_offset);
    const double e = eta[i] * M_PI / 180, cx = std::cos(e), cy = std::sin(e);
    p.le_x.push_back(x + axis * chord_mm * cx);
    p.le_y.push_back(y + axis * chord_mm * cy);
    p.te_x.push_back(x - (1 - axis) * chord_mm * cx);
    p.te_y.push_back(y - (1 - axis) * chord_mm * cy);
    p.chord_downstroke.push_back(down);
  }
  return render::stroke_plot(p);
}

const Json *profile_table(const Json &result) {
  const Json *t = find_pointer(result, "/tables/spanwise_profiles/columns");
  return t && t->is_object() ? t : nullptr;
}

Figure profile_figure(const Json &result, const ProfileKind &k, const PlotOptions &opt) {
  if (!opt.quantities.empty())
    bad("/quantities", std::string("the ") + k.name + " plot draws " + k.column +
                           " by time bin; it takes no quantities");
  if (opt.cycles != 1)
    bad("/cycles", std::string("the ") + k.name + " plot shows one cycle's bins; cycles must be 1");
  const Json *cols = profile_table(result);
  if (!cols)
    bad("/tables/spanwise_profiles", "the result has no spanwise profiles (no /bending)");
  auto col = [&](const char *name) {
    if (!cols->contains(name) || !(*cols)[name].contains("values"))
      bad(std::string("/tables/spanwise_profiles/columns/") + name, "missing column");
    return numbers((*cols)[name]["values"]);
  };
  const std::vector<double> bin = col("bin"), start = col("bin_start_cycle"), x = col(k.x_column),
                            y = col(k.column);
  const std::string unit = (*cols)[k.column].value("unit", "");
  render::SweepPlot p;
  p.title = k.title;
  p.quantity = k.quantity;
  p.unit = unit;
  p.x_label =
      std::string(std::string(k.x_column) == "r_m" ? "blade centre r" : "blade edge r") + " (mm)";
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.footnote = footnote_of(result, opt);
  const std::size_t n = std::min({bin.size(), start.size(), x.size(), y.size()});
  const double bins =
      n ? *std::max_element(bin.begin(), bin.begin() + static_cast<long>(n)) + 1 : 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(bin[i] >= 0 && bin[i] < 10000))
      bad("/tables/spanwise_profiles/columns/bin/values/" + std::to_string(i),
          "a time-bin index 0..9999");
    const std::size_t b = static_cast<std::size_t>(bin[i]);
    if (b >= p.groups.size()) {
      p.groups.resize(b + 1);
    }
    render::SweepGroup &g = p.groups[b];
    if (g.label.empty())
      g.label = "t/T " + plain(start[i]) + "\xE2\x80\x93" + plain(start[i] + 1.0 / bins);
    g.x.push_back(1e3 * x[i]);
    g.y.push_back(y[i]);
  }
  return render::sweep_plot(p);
}

} // namespace

std::pair<std::string, std::string> split_unit(const std::string &key) {
  static const std::array<std::pair<const char *, const char *>, 23> kSuffixes = {{
      {"_W_per_kg_muscle", "W/kg muscle"},
      {"_W_per_kg_body", "W/kg body"},
      {"_W_per_kg", "W/kg"},
      {"_J_per_cycle", "J per cycle"},
      {"_N_per_W", "N/W"},
      {"_kg_m2", "kg m\xC2\xB2"},
      {"_kg_m3", "kg/m\xC2\xB3"},
      {"_m2_s", "m\xC2\xB2/s"},
      {"_m_s2", "m/s\xC2\xB2"},
      {"_N_m", "N m"},
      {"_m_s", "m/s"},
      {"_1_s", "1/s"},
      {"_m2", "m\xC2\xB2"},
      {"_deg", "deg"},
      {"_rad", "rad"},
      {"_hz", "Hz"},
      {"_kg", "kg"},
      {"_N", "N"},
      {"_W", "W"},
      {"_J", "J"},
      {"_m", "m"},
      {"_s", "s"},
      {"_Pa", "Pa"},
  }};
  std::string name = key, unit;
  for (const auto &[suffix, u] : kSuffixes) {
    const std::string s = suffix;
    if (key.size() > s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0) {
      name = key.substr(0, key.size() - s.size());
      unit = u;
      break;
    }
  }
  std::replace(name.begin(), name.end(), '_', ' ');
  return {name, unit};
}

void prepare_rendering() { render::prefer_single_thread_rasterizer(); }

std::string png(const render::Figure &fig) { return render::render_png(fig); }

void check_options(const PlotOptions &opt) {
  if (opt.width_px < 200 || opt.width_px > 4000)
    bad("/width", "width must be 200..4000 px, got " + std::to_string(opt.width_px));
  if (opt.height_px < 150 || opt.height_px > 4000)
    bad("/height", "height must be 150..4000 px, got " + std::to_string(opt.height_px));
  if (opt.cycles < 1 || opt.cycles > 20)
    bad("/cycles", "cycles must be 1..20, got " + std::to_string(opt.cycles));
  if (opt.quantities.size() > 8)
    bad("/quantities", "at most 8 quantities in one plot");
}

std::vector<std::pair<std::string, std::string>> time_series_columns(const Json &result) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto &[name, col] : columns_of(result))
    out.emplace_back(name, col.unit);
  return out;
}

std::vector<PlotInfo> run_plot_catalog(const Json &result) {
  std::vector<PlotInfo> out;
  const auto cols = columns_of(result);
  if (cols.empty() || !cols.count("t_s"))
    return out;
  for (const Kind &k : kCycleKinds) {
    if (k.needs && !cols.count(k.needs))
      continue;
    auto qs = present(cols, k);
    if (!qs.empty())
      out.push_back({k.name, k.title, std::move(qs)});
  }
  if (cols.count("phi_deg") && cols.count("theta_deg") && cols.count("eta_deg"))
    out.push_back({"stroke", "Stroke diagram", {"phi_deg", "theta_deg", "eta_deg"}});
  if (const Json *t = profile_table(result))
    for (const ProfileKind &k : kProfileKinds)
      if (t->contains(k.column))
        out.push_back({k.name, k.title, {k.column}});
  return out;
}

Figure run_figure(const Json &result, const std::string &name, const PlotOptions &opt) {
  check_options(opt);
  for (const Kind &k : kCycleKinds)
    if (name == k.name)
      return cycle_figure(result, k, opt);
  if (name == "stroke") {
    // the diagram is one cycle of the stored angles: other options would be silently ignored
    if (!opt.quantities.empty())
      bad("/quantities", "the stroke diagram draws stroke, deviation and feathering angles; it "
                         "takes no quantities");
    if (opt.cycles != 1)
      bad("/cycles", "the stroke diagram shows one (periodic) cycle; cycles must be 1");
    return stroke_figure(result, opt);
  }
  for (const ProfileKind &k : kProfileKinds)
    if (name == k.name)
      return profile_figure(result, k, opt);
  std::string known;
  for (const Kind &k : kCycleKinds)
    known += std::string(known.empty() ? "" : ", ") + k.name;
  known += ", stroke";
  for (const ProfileKind &k : kProfileKinds)
    known += std::string(", ") + k.name;
  bad("/name", "no plot named '" + name + "' (" + known +
                   "; GET /v1/runs/{id}/plots lists those that fit a run)");
}

Figure sweep_figure(const Json &sweep, const Json &table, const SweepPlotOptions &opt) {
  if (opt.width_px < 200 || opt.width_px > 4000)
    bad("/width", "width must be 200..4000 px, got " + std::to_string(opt.width_px));
  if (opt.height_px < 150 || opt.height_px > 4000)
    bad("/height", "height must be 150..4000 px, got " + std::to_string(opt.height_px));
  if (!sweep.is_object() || !sweep.contains("parameters") || !sweep["parameters"].is_array())
    bad("/parameters", "the sweep document has no parameters array");
  std::vector<std::string> paths;
  for (const auto &p : sweep["parameters"])
    if (p.is_object() && p.contains("path") && p["path"].is_string())
      paths.push_back(p["path"].get<std::string>());
  if (paths.empty())
    bad("/parameters", "the sweep has no parameters");
  const std::string x = opt.x.empty() ? paths[0] : opt.x;
  std::string series = opt.series;
  if (series.empty() && paths.size() > 1)
    series = paths[0] == x ? paths[1] : paths[0];
  if (std::find(paths.begin(), paths.end(), x) == paths.end())
    bad("/x", "'" + x + "' is not a swept path of this sweep");
  if (!series.empty() && std::find(paths.begin(), paths.end(), series) == paths.end())
    bad("/series", "'" + series + "' is not a swept path of this sweep");
  if (series == x)
    bad("/series", "series and x must be different parameters");
  if (!table.is_object() || !table.contains("rows") || !table["rows"].is_array())
    bad("/rows", "the sweep table has no rows array");
  const Json &rows = table.at("rows");
  std::string y = opt.y;
  if (y.empty()) {
    y = "vertical_force_mean_N";
    bool found = false;
    for (const auto &r : rows)
      found = found || (r.contains(y) && r[y].is_number());
    if (!found)
      for (const auto &r : rows)
        if (y.empty() || !found)
          for (const auto &[k, v] : r.items())
            if (v.is_number() && k != "index" && k != "run_id" && k[0] != '/') {
              y = k;
              found = true;
              break;
            }
  }
  // a y that no succeeded member has is a mistake, not an empty plot
  if (!opt.y.empty()) {
    bool any_succeeded = false, any_value = false;
    for (const auto &r : rows) {
      any_succeeded = any_succeeded || r.value("status", "") == "succeeded";
      any_value = any_value || (r.contains(y) && r[y].is_number());
    }
    if (any_succeeded && !any_value)
      bad("/y", "'" + y + "' is not a summary value of this sweep's members");
  }
  auto num = [](const Json &r, const std::string &k, double &out) {
    const auto it = r.find(k);
    if (it == r.end() || !it->is_number())
      return false;
    out = it->get<double>();
    return std::isfinite(out);
  };
  const auto [yname, yunit] = split_unit(y);
  const auto [xname, xunit] = split_unit(x.substr(x.rfind('/') + 1));
  const std::string x_label = x + (xunit.empty() ? "" : " (" + xunit + ")");
  const std::string title = yname + " over the sweep";
  std::string foot = opt.footnote;
  std::size_t used = 0, skipped = 0;

  if (opt.map) {
    if (series.empty())
      bad("/kind", "a map needs two swept parameters");
    std::set<double> xs, ss;
    std::map<std::pair<double, double>, double> val;
    for (const auto &r : rows) {
      double xv, sv, yv;
      if (!num(r, x, xv) || !num(r, series, sv))
        continue;
      xs.insert(xv);
      ss.insert(sv);
      if (num(r, y, yv)) {
        val[{xv, sv}] = yv;
        ++used;
      } else {
        ++skipped;
      }
    }
    if (xs.size() < 2 || ss.size() < 2)
      bad("/kind", "a map needs at least two values of each parameter");
    render::MapPlot m;
    m.title = title;
    m.x_label = x_label;
    const auto [sname, sunit] = split_unit(series.substr(series.rfind('/') + 1));
    m.y_label = series + (sunit.empty() ? "" : " (" + sunit + ")");
    m.width_px = opt.width_px;
    m.height_px = opt.height_px;
    render::Field &f = m.field;
    // the axes are the swept values themselves (uneven spacing shows as it is)
    const std::vector<double> xv(xs.begin(), xs.end()), sv(ss.begin(), ss.end());
    const int nx = 64, ny = 64;
    f.nx = nx;
    f.ny = ny;
    f.x0 = xv.front();
    f.x1 = xv.back();
    f.y0 = sv.front();
    f.y1 = sv.back();
    f.levels = 12;
    double vmax = 0;
    for (const auto &[k, v] : val)
      vmax = std::max(vmax, std::abs(v));
    const render::ScaledUnit su = render::si_prefixed(yunit, vmax);
    for (auto &[k, v] : val)
      v *= su.factor;
    f.colorbar_label = yname + (su.unit.empty() ? "" : " (" + su.unit + ")");
    // resample the (possibly uneven) grid bilinearly onto the plot grid; missing members NaN
    auto lookup = [&](std::size_t i, std::size_t j) {
      const auto it = val.find({xv[i], sv[j]});
      return it == val.end() ? std::nan("") : it->second;
    };
    auto locate = [](const std::vector<double> &v, double q, std::size_t &i, double &t) {
      i = std::size_t(std::upper_bound(v.begin(), v.end(), q) - v.begin());
      i = std::clamp<std::size_t>(i, 1, v.size() - 1) - 1;
      t = (q - v[i]) / (v[i + 1] - v[i]);
    };
    f.values.resize(std::size_t(nx) * std::size_t(ny));
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double qx = f.x0 + (f.x1 - f.x0) * i / (nx - 1),
                     qy = f.y0 + (f.y1 - f.y0) * j / (ny - 1);
        std::size_t a, b;
        double ta, tb;
        locate(xv, qx, a, ta);
        locate(sv, qy, b, tb);
        // a corner of zero weight does not count: a missing member blanks only where it weighs
        const double w[4] = {(1 - ta) * (1 - tb), ta * (1 - tb), (1 - ta) * tb, ta * tb};
        const double c[4] = {lookup(a, b), lookup(a + 1, b), lookup(a, b + 1),
                             lookup(a + 1, b + 1)};
        double v = 0;
        for (int k = 0; k < 4; ++k)
          if (w[k] != 0)
            v += w[k] * c[k];
        f.values[std::size_t(j) * std::size_t(nx) + std::size_t(i)] = v;
      }
    m.footnote = foot + (foot.empty() ? "" : " \xC2\xB7 ") + std::to_string(used) + " members" +
                 (skipped ? ", " + std::to_string(skipped) + " without a value" : "") +
                 " \xC2\xB7 bilinear between members";
    return render::map_plot(m);
  }

  render::SweepPlot p;
  p.title = title;
  p.x_label = x_label;
  p.quantity = yname;
  p.unit = yunit;
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  std::map<double, render::SweepGroup> groups;
  bool integer_x = true;
  for (const auto &r : rows) {
    double xv, yv, sv = 0;
    if (!num(r, x, xv) || (!series.empty() && !num(r, series, sv)))
      continue;
    if (!num(r, y, yv)) {
      ++skipped;
      continue;
    }
    integer_x = integer_x && xv == std::round(xv);
    auto &g = groups[sv];
    if (!series.empty() && g.label.empty()) {
      const auto [sname, sunit] = split_unit(series.substr(series.rfind('/') + 1));
      g.label = series + " = " + plain(sv) + (sunit.empty() ? "" : " " + sunit);
    }
    g.x.push_back(xv);
    g.y.push_back(yv);
    ++used;
  }
  for (auto &[k, g] : groups)
    p.groups.push_back(std::move(g));
  p.integer_x = integer_x;
  p.footnote = foot + (foot.empty() ? "" : " \xC2\xB7 ") + std::to_string(used) + " members" +
               (skipped ? ", " + std::to_string(skipped) + " without a value" : "");
  return render::sweep_plot(p);
}

} // namespace wb::report
