#include "report/run_plots.hpp"

#include "core/text.hpp"
#include "render/gl_context.hpp"
#include "render/plots.hpp"
#include "render/renderer.hpp"
#include "render/ticks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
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

// the unit shared by the quantities of one plot; throws with the pointer of a missing column or
// of the first quantity in another unit
std::string common_unit(const std::map<std::string, Column> &cols,
                        const std::vector<std::string> &qs) {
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
  return unit;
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
  const std::string unit = common_unit(cols, qs);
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

// ---- flight-dynamics and pitch-control results (the `analysis` member, docs/API.md) ----

// the result's analysis object when it names its kind (flight and control runs), else null
const Json *analysis_of(const Json &result) {
  const auto it = result.find("analysis");
  if (it == result.end() || !it->is_object())
    return nullptr;
  const auto k = it->find("kind");
  return k != it->end() && k->is_string() ? &*it : nullptr;
}

std::string kind_of(const Json &an) { return an.at("kind").get<std::string>(); }

bool is_complex(const Json &z) {
  return z.is_array() && z.size() == 2 && z[0].is_number() && z[1].is_number();
}
std::complex<double> complex_of(const Json &z) { return {z[0].get<double>(), z[1].get<double>()}; }

// the eigenvalues of a modes array (one entry per conjugate pair), with a label on the
// upper member of each pair
struct ModeSet {
  std::vector<std::complex<double>> values;
  std::vector<std::string> labels;
};
ModeSet mode_set(const Json *modes, const std::string &prefix) {
  ModeSet out;
  if (!modes || !modes->is_array())
    return out;
  int k = 0;
  for (const auto &m : *modes) {
    ++k;
    if (!m.is_object() || !m.contains("eigenvalue_per_s") || !is_complex(m["eigenvalue_per_s"]))
      continue;
    const std::complex<double> z = complex_of(m["eigenvalue_per_s"]);
    if (!std::isfinite(z.real()) || !std::isfinite(z.imag()))
      continue;
    const bool pair = m.value("conjugate_pair", false) && z.imag() != 0;
    const std::complex<double> upper =
        pair ? std::complex<double>(z.real(), std::abs(z.imag())) : z;
    out.values.push_back(upper);
    out.labels.push_back(prefix + std::to_string(k));
    if (pair) {
      out.values.push_back(std::conj(upper));
      out.labels.emplace_back();
    }
  }
  return out;
}

// the two eigenvalue sets of a result: longitudinal and lateral (stability), closed and open
// loop (control)
struct EigenSets {
  std::string title, first_label, second_label;
  ModeSet first, second;
};
bool flight_kind(const std::string &kind) {
  return kind == "trim" || kind == "stability" || kind == "free_flight";
}

EigenSets eigen_sets(const Json &an) {
  EigenSets s;
  if (kind_of(an) == "flexible_wing_cfd") {
    s.title = "Eigenvalues of the hover, flexible and rigid wings (seed 001 Fig. 1, 2D "
              "Navier-Stokes)";
    s.first_label = "flexible wing (f1, f2...)";
    s.second_label = "rigid wing, the flexible wing's hover pitch (r1, r2...)";
    s.first = mode_set(find_pointer(an, "/wings/flexible/modes"), "f");
    s.second = mode_set(find_pointer(an, "/wings/rigid/modes"), "r");
  } else if (flight_kind(kind_of(an))) {
    s.title = "Eigenvalues of the hover modes, longitudinal and lateral (seed 001 Fig. 3, "
              "nominal poles)";
    s.first_label = "longitudinal modes (lon 1, 2...)";
    s.second_label = "lateral modes (lat 1, 2...)";
    s.first = mode_set(find_pointer(an, "/stability/longitudinal/modes"), "lon ");
    s.second = mode_set(find_pointer(an, "/stability/lateral/modes"), "lat ");
  } else {
    s.title = "Eigenvalues of the pitch model (seed 003 eq. 20, Table 4)";
    s.first_label = "closed loop (modes 1, 2...)";
    s.second_label = "open loop, passive only (o1, o2...)";
    s.first = mode_set(find_pointer(an, "/closed_loop_modes"), "");
    s.second = mode_set(find_pointer(an, "/open_loop_modes"), "o");
  }
  return s;
}

// labels of points closer than about 4 % of the plotted ranges are joined ("3, o3") instead of
// drawn over each other
void add_annotation(Figure &fig, double x, double y, const std::string &text, double dx,
                    double dy) {
  if (text.empty())
    return;
  for (auto &a : fig.annotations)
    if (std::abs(a.x - x) <= dx && std::abs(a.y - y) <= dy) {
      a.text += ", " + text;
      return;
    }
  fig.annotations.push_back({x, y, text});
}

void no_options(const std::string &name, const PlotOptions &opt, const std::string &what) {
  if (!opt.quantities.empty())
    bad("/quantities", "the " + name + " plot draws " + what + "; it takes no quantities");
  if (opt.cycles != 1)
    bad("/cycles", "the " + name + " plot is not a periodic cycle; cycles must be 1");
}

Figure eigenvalue_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  no_options("eigenvalues", opt, "the modes of the analysis");
  const EigenSets s = eigen_sets(an);
  if (s.first.values.empty() && s.second.values.empty())
    bad(kind_of(an) == "flexible_wing_cfd" ? "/analysis/wings/flexible/modes"
        : flight_kind(kind_of(an))         ? "/analysis/stability/longitudinal/modes"
                                           : "/analysis/closed_loop_modes",
        "the result has no modes to plot");
  render::EigenPlot p;
  p.title = s.title;
  p.unit = "1/s";
  p.values = s.first.values;
  if (!s.second.values.empty())
    p.loci.push_back({s.second_label, s.second.values});
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.footnote = footnote_of(result, opt);
  Figure fig = render::eigen_plot(p);
  if (s.first.values.empty()) // no crosses: no legend entry for them
    fig.lines.erase(std::remove_if(fig.lines.begin(), fig.lines.end(),
                                   [](const render::Line &l) { return l.x.empty(); }),
                    fig.lines.end());
  // the second set as markers of its own (eigen_plot draws loci as lines)
  for (auto &ln : fig.lines) {
    if (ln.label == s.second_label) {
      ln.draw_line = false;
      ln.marker = render::Marker::kDiamond;
      ln.marker_px = 13;
    } else if (ln.label == "eigenvalues") {
      ln.label = s.first_label;
    }
  }
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0; // the plotted range includes the origin
  for (const ModeSet *set : {&s.first, &s.second})
    for (const auto &z : set->values) {
      x0 = std::min(x0, z.real());
      x1 = std::max(x1, z.real());
      y0 = std::min(y0, z.imag());
      y1 = std::max(y1, z.imag());
    }
  const double dx = 0.04 * std::max(x1 - x0, 1e-12), dy = 0.04 * std::max(y1 - y0, 1e-12);
  for (const ModeSet *set : {&s.first, &s.second})
    for (std::size_t i = 0; i < set->values.size(); ++i)
      add_annotation(fig, set->values[i].real(), set->values[i].imag(), set->labels[i], dx, dy);
  return fig;
}

// a locus as branches: the eigenvalues of consecutive factors matched to the nearest of the
// previous factor (the least total distance over all orders of up to 6 values), so that each
// branch is one pole moving as the derivative grows
std::vector<std::vector<std::complex<double>>>
locus_branches(const std::vector<std::vector<std::complex<double>>> &rows) {
  std::vector<std::vector<std::complex<double>>> branches;
  if (rows.empty())
    return branches;
  const std::size_t n = rows.front().size();
  branches.assign(n, {});
  for (std::size_t b = 0; b < n; ++b)
    branches[b].push_back(rows.front()[b]);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k].size() != n)
      break;
    std::vector<std::size_t> order(n), best;
    for (std::size_t i = 0; i < n; ++i)
      order[i] = i;
    double best_cost = std::numeric_limits<double>::infinity();
    if (n <= 6) {
      do {
        double c = 0;
        for (std::size_t b = 0; b < n; ++b)
          c += std::abs(rows[k][order[b]] - branches[b].back());
        if (c < best_cost) {
          best_cost = c;
          best = order;
        }
      } while (std::next_permutation(order.begin(), order.end()));
    } else { // greedy
      std::vector<bool> used(n, false);
      best.assign(n, 0);
      for (std::size_t b = 0; b < n; ++b) {
        double d = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i)
          if (!used[i] && std::abs(rows[k][i] - branches[b].back()) < d) {
            d = std::abs(rows[k][i] - branches[b].back());
            best[b] = i;
          }
        used[best[b]] = true;
      }
    }
    for (std::size_t b = 0; b < n; ++b)
      branches[b].push_back(rows[k][best[b]]);
  }
  return branches;
}

const Json *pole_loci_of(const Json &an) {
  const Json *l = find_pointer(an, "/stability/longitudinal/pole_loci");
  return l && l->is_array() && !l->empty() ? l : nullptr;
}

Figure pole_loci_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  no_options("pole_loci", opt, "the poles as each derivative varies");
  const Json *loci = pole_loci_of(an);
  if (!loci)
    bad("/analysis/stability/longitudinal/pole_loci", "the result has no pole loci");
  render::EigenPlot p;
  p.title = "Pole loci: each longitudinal derivative from 1 to 2.5 times its value (seed 001 "
            "Fig. 3)";
  p.unit = "1/s";
  double max_factor = 0;
  for (std::size_t d = 0; d < loci->size(); ++d) {
    const Json &L = (*loci)[d];
    const Json *ev =
        L.is_object() && L.contains("eigenvalues_per_s") ? &L["eigenvalues_per_s"] : nullptr;
    if (!ev || !ev->is_array())
      bad("/analysis/stability/longitudinal/pole_loci/" + std::to_string(d) + "/eigenvalues_per_s",
          "a pole locus needs its eigenvalues per factor");
    if (L.contains("factors") && L["factors"].is_array())
      for (const auto &f : L["factors"])
        if (f.is_number())
          max_factor = std::max(max_factor, f.get<double>());
    std::vector<std::vector<std::complex<double>>> rows;
    for (const auto &row : *ev) {
      std::vector<std::complex<double>> r;
      if (row.is_array())
        for (const auto &z : row)
          if (is_complex(z))
            r.push_back(complex_of(z));
      rows.push_back(std::move(r));
    }
    if (d == 0 && !rows.empty())
      p.values = rows.front();                // the nominal poles (factor 1)
    std::vector<std::complex<double>> joined; // branches separated by NaN (a break)
    for (const auto &b : locus_branches(rows)) {
      if (!joined.empty())
        joined.emplace_back(std::nan(""), std::nan(""));
      joined.insert(joined.end(), b.begin(), b.end());
    }
    p.loci.push_back({L.value("derivative", "derivative " + std::to_string(d + 1)), joined});
  }
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.footnote = footnote_of(result, opt);
  Figure fig = render::eigen_plot(p);
  // nine loci: seven colours (six Okabe-Ito and grey: black is the crosses', yellow is too
  // light on white) and five marker shapes, each pair of them distinct
  static constexpr render::Marker kShapes[] = {render::Marker::kCircle, render::Marker::kSquare,
                                               render::Marker::kTriangle, render::Marker::kDiamond,
                                               render::Marker::kCross};
  std::size_t k = 0;
  for (auto &ln : fig.lines) {
    if (ln.label == "eigenvalues") {
      ln.label =
          "nominal poles (factor 1; loci to " + plain(max_factor > 0 ? max_factor : 2.5) + ")";
      ln.color = render::Rgba{0, 0, 0, 255};
      ln.marker_px = 16;
      continue;
    }
    ln.color = k % 7 < 6 ? render::series_color(k % 7) : render::Rgba{120, 120, 120, 255};
    ln.marker = kShapes[k % 5];
    ln.marker_px = 6;
    ++k;
  }
  return fig;
}

// a regular grid as a Field: evenly spaced axes are used as they are, others resampled
// bilinearly onto 64 x 64 nodes (NaN where a corner of weight is missing)
bool evenly_spaced(const std::vector<double> &v) {
  if (v.size() < 2)
    return false;
  const double step = (v.back() - v.front()) / double(v.size() - 1);
  if (!(step > 0))
    return false;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::abs(v[i] - (v.front() + step * double(i))) > 1e-6 * std::abs(step) * double(v.size()))
      return false;
  return true;
}

// value(i, j): i along xs, j along ys
template <class F>
render::Field grid_field(const std::vector<double> &xs, const std::vector<double> &ys, F value) {
  render::Field f;
  f.x0 = xs.front();
  f.x1 = xs.back();
  f.y0 = ys.front();
  f.y1 = ys.back();
  if (evenly_spaced(xs) && evenly_spaced(ys)) {
    f.nx = int(xs.size());
    f.ny = int(ys.size());
    f.values.resize(xs.size() * ys.size());
    for (std::size_t j = 0; j < ys.size(); ++j)
      for (std::size_t i = 0; i < xs.size(); ++i)
        f.values[j * xs.size() + i] = value(i, j);
    return f;
  }
  f.nx = f.ny = 64;
  f.values.resize(64 * 64);
  auto locate = [](const std::vector<double> &v, double q, std::size_t &i, double &t) {
    i = std::size_t(std::upper_bound(v.begin(), v.end(), q) - v.begin());
    i = std::clamp<std::size_t>(i, 1, v.size() - 1) - 1;
    t = (q - v[i]) / (v[i + 1] - v[i]);
  };
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      std::size_t a, b;
      double ta, tb;
      locate(xs, f.x0 + (f.x1 - f.x0) * i / 63.0, a, ta);
      locate(ys, f.y0 + (f.y1 - f.y0) * j / 63.0, b, tb);
      const double w[4] = {(1 - ta) * (1 - tb), ta * (1 - tb), (1 - ta) * tb, ta * tb};
      const double c[4] = {value(a, b), value(a + 1, b), value(a, b + 1), value(a + 1, b + 1)};
      double v = 0;
      for (int k = 0; k < 4; ++k)
        if (w[k] != 0)
          v += w[k] * c[k];
      f.values[std::size_t(j) * 64 + std::size_t(i)] = v;
    }
  return f;
}

// the zero contour of a field (marching squares on its cells), as straight segments
render::Segments zero_contour(const render::Field &f) {
  render::Segments s;
  s.color = render::Rgba{0, 0, 0, 255};
  s.width_px = 2.5f;
  s.dot_at_start = false;
  const double dx = (f.x1 - f.x0) / (f.nx - 1), dy = (f.y1 - f.y0) / (f.ny - 1);
  auto at = [&](int i, int j) {
    return f.values[std::size_t(j) * std::size_t(f.nx) + std::size_t(i)];
  };
  for (int j = 0; j + 1 < f.ny; ++j)
    for (int i = 0; i + 1 < f.nx; ++i) {
      // corners counter-clockwise from (i, j); the crossings on the four edges
      const double v[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      const double cx[4] = {0, 1, 1, 0}, cy[4] = {0, 0, 1, 1};
      bool finite = true;
      for (double x : v)
        finite = finite && std::isfinite(x);
      if (!finite)
        continue;
      std::vector<std::pair<double, double>> pts;
      for (int e = 0; e < 4; ++e) {
        const double a = v[e], b = v[(e + 1) % 4];
        if ((a < 0) == (b < 0))
          continue;
        const double t = a / (a - b);
        pts.emplace_back(f.x0 + dx * (i + cx[e] + t * (cx[(e + 1) % 4] - cx[e])),
                         f.y0 + dy * (j + cy[e] + t * (cy[(e + 1) % 4] - cy[e])));
      }
      for (std::size_t k = 0; k + 1 < pts.size(); k += 2) {
        s.x0.push_back(pts[k].first);
        s.y0.push_back(pts[k].second);
        s.x1.push_back(pts[k + 1].first);
        s.y1.push_back(pts[k + 1].second);
      }
    }
  return s;
}

// a numeric array of the analysis, pointer given for errors
std::vector<double> axis_values(const Json &an, const std::string &pointer) {
  const Json *v = find_pointer(an, pointer.c_str());
  if (!v || !v->is_array() || v->size() < 2)
    bad("/analysis" + pointer, "a grid axis of at least two values");
  std::vector<double> out = numbers(*v);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i]) || (i > 0 && !(out[i] > out[i - 1])))
      bad("/analysis" + pointer + "/" + std::to_string(i), "grid axes increase");
  return out;
}

// grid[r][c] of the analysis (null: NaN), checked against its axes
std::vector<std::vector<double>> grid_values(const Json &an, const std::string &pointer,
                                             std::size_t rows, std::size_t cols) {
  const Json *g = find_pointer(an, pointer.c_str());
  if (!g || !g->is_array() || g->size() != rows)
    bad("/analysis" + pointer, "a grid of " + std::to_string(rows) + " rows");
  std::vector<std::vector<double>> out;
  for (std::size_t r = 0; r < rows; ++r) {
    const Json &row = (*g)[r];
    if (!row.is_array() || row.size() != cols)
      bad("/analysis" + pointer + "/" + std::to_string(r),
          "a grid row of " + std::to_string(cols) + " values");
    out.push_back(numbers(row));
  }
  return out;
}

// the gains and delays by their spec names (/control/gains, /control/delays): the font draws
// no combining dot for theta-dot
const std::string kThetaPlus = "K_theta_plus", kThetaDotPlus = "K_thetadot_plus",
                  kTauTheta = "tau_theta", kTauThetaDot = "tau_thetadot";

Figure stability_map_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  no_options("stability_map", opt, "the largest real part over the gain grid");
  if (!find_pointer(an, "/stability_map"))
    bad("/analysis/stability_map", "the result has no stability map (control analysis linear)");
  const std::vector<double> kt = axis_values(an, "/stability_map/K_theta_plus"),
                            ktd = axis_values(an, "/stability_map/K_thetadot_plus");
  const auto g = grid_values(an, "/stability_map/max_real_per_s", kt.size(), ktd.size());
  render::MapPlot m;
  m.title = "Stability map: largest real part of the eigenvalues over the feedback gains "
            "(seed 003 Fig. 12)";
  m.x_label = "pitch-rate gain " + kThetaDotPlus + " (non-dimensional, total)";
  m.y_label = "pitch-angle gain " + kThetaPlus + " (non-dimensional)";
  m.width_px = opt.width_px;
  m.height_px = opt.height_px;
  // rows K_theta+ (y), columns K_thetadot+ (x)
  m.field = grid_field(ktd, kt, [&](std::size_t i, std::size_t j) { return g[j][i]; });
  m.field.map = render::Colormap::kDiverging;
  m.field.levels = 12;
  m.field.colorbar_label = "max Re \xCE\xBB (1/s): blue stable, red unstable";
  Figure fig = render::map_plot(m);
  render::Segments zero = zero_contour(m.field);
  if (!zero.x0.empty()) {
    zero.label = "max Re \xCE\xBB = 0 (boundary)";
    fig.segments.push_back(std::move(zero));
  }
  // the run's own gains
  std::string gains;
  const Json *a = find_pointer(an, "/model/K_theta/plus"),
             *b = find_pointer(an, "/model/K_thetadot/plus");
  if (a && b && a->is_number() && b->is_number()) {
    const double y = a->get<double>(), x = b->get<double>();
    render::Line pt;
    pt.label = "this run's gains";
    gains = "this run: " + kThetaDotPlus + " " + plain(std::round(x * 1000) / 1000) + ", " +
            kThetaPlus + " " + plain(std::round(y * 1000) / 1000) + " \xC2\xB7 ";
    pt.color = render::Rgba{0, 0, 0, 255};
    pt.draw_line = false;
    pt.marker = render::Marker::kCross;
    pt.marker_px = 16;
    pt.x = {x};
    pt.y = {y};
    if (x >= m.field.x0 && x <= m.field.x1 && y >= m.field.y0 && y <= m.field.y1)
      fig.lines.push_back(std::move(pt));
  }
  fig.footnote = gains + footnote_of(result, opt);
  return fig;
}

Figure delay_map_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  no_options("delay_map", opt, "the RMS pitch error over the delay grid");
  if (!find_pointer(an, "/delay_map"))
    bad("/analysis/delay_map", "the result has no delay map (control analysis delay_map)");
  const std::vector<double> tt = axis_values(an, "/delay_map/tau_theta_cycles"),
                            ttd = axis_values(an, "/delay_map/tau_thetadot_cycles");
  const auto rms = grid_values(an, "/delay_map/rms_pitch_error_deg", tt.size(), ttd.size());
  const auto unstable = grid_values(an, "/delay_map/unstable", tt.size(), ttd.size());
  // rows tau_theta (x), columns tau_thetadot (y); unstable cells are masked, and their RMS
  // (of a response stopped at the limit) does not set the colour range
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  std::size_t n_unstable = 0;
  for (std::size_t r = 0; r < tt.size(); ++r)
    for (std::size_t c = 0; c < ttd.size(); ++c) {
      if (unstable[r][c] > 0)
        ++n_unstable;
      else if (std::isfinite(rms[r][c])) {
        vmin = std::min(vmin, rms[r][c]);
        vmax = std::max(vmax, rms[r][c]);
      }
    }
  const bool any_stable = std::isfinite(vmin);
  render::MapPlot m;
  m.title = "RMS pitch error over the sensory delays (seed 003 eq. 23, Fig. 14)";
  m.x_label = "pitch-angle delay " + kTauTheta + " (wingbeats)";
  m.y_label = "pitch-rate delay " + kTauThetaDot + " (wingbeats)";
  m.width_px = opt.width_px;
  m.height_px = opt.height_px;
  m.field = grid_field(tt, ttd, [&](std::size_t i, std::size_t j) {
    return unstable[i][j] > 0 ? (any_stable ? vmax : std::nan("")) : rms[i][j];
  });
  if (n_unstable > 0) {
    const render::Field um = grid_field(
        tt, ttd, [&](std::size_t i, std::size_t j) { return unstable[i][j] > 0 ? 1.0 : 0.0; });
    m.field.mask.resize(um.values.size());
    for (std::size_t k = 0; k < um.values.size(); ++k)
      m.field.mask[k] = um.values[k] >= 0.5 ? 1 : 0;
  }
  if (any_stable) {
    m.field.vmin = vmin;
    m.field.vmax = vmax > vmin ? vmax : vmin + 1;
  }
  m.field.map = render::Colormap::kViridis;
  m.field.levels = 12;
  m.field.colorbar_label = "RMS pitch error (deg)";
  Figure fig = render::map_plot(m);
  if (n_unstable > 0) {
    // a legend patch in the grey of the mask (renderer.cpp kMask), as an empty region
    fig.regions.push_back(
        {m.field.x0, m.field.x0, m.field.y0, m.field.y0, render::Rgba{150, 150, 150, 255}});
    const double limit = number_at(result, "/spec/control/simulation/unstable_pitch_deg", 90);
    fig.region_label = "unstable: pitch past " + plain(limit) + " deg (" +
                       std::to_string(n_unstable) + " of " +
                       std::to_string(tt.size() * ttd.size()) + " cells)";
  }
  const double cycles = number_at(an, "/delay_map/cycles", 0);
  fig.footnote = (cycles > 0 ? plain(cycles) + " wingbeats per cell \xC2\xB7 " : std::string()) +
                 footnote_of(result, opt);
  return fig;
}

// time responses of free flight, the delayed pitch model and the fit
struct ResponseKind {
  const char *analysis, *name, *title, *quantity;
  std::array<std::pair<const char *, const char *>, 3> curves; // column, legend label
  bool zero_line;
  bool data_markers; // the first curve is measured data: markers, not a line
};
constexpr std::array<ResponseKind, 8> kResponseKinds = {{
    {"free_flight",
     "response",
     "Free flight after release: body velocities (seed 001 Fig. 8)",
     "velocity",
     {{{"u_m_s", "forward u (body axes)"},
       {"w_m_s", "vertical w (body axes, down +)"},
       {"v_m_s", "lateral v (body axes, right +)"}}},
     true,
     false},
    {"free_flight",
     "response_attitude",
     "Free flight after release: body attitude (seed 001 Fig. 8)",
     "angle",
     {{{"theta_deg", "pitch \xCE\xB8 (nose up +)"},
       {"roll_deg", "roll \xCF\x86"},
       {"yaw_deg", "yaw \xCF\x88"}}},
     false,
     false},
    {"free_flight",
     "response_rates",
     "Free flight after release: body angular velocity (seed 001 Fig. 8)",
     "angular velocity",
     {{{"q_deg_s", "pitch rate q (nose up +)"},
       {"p_deg_s", "roll rate p"},
       {"r_deg_s", "yaw rate r"}}},
     true,
     false},
    {"delayed_response",
     "response",
     "Pitch error after the disturbance, with sensory delays (seed 003 eqs. 21-23, Fig. 14)",
     "pitch error",
     {{{"pitch_error_deg", "\xCE\xB8 \xE2\x88\x92 \xCE\xB8h (from hover pitch)"},
       {nullptr, nullptr},
       {nullptr, nullptr}}},
     true,
     false},
    {"delayed_response",
     "response_rates",
     "Pitch rate after the disturbance, with sensory delays (seed 003 eqs. 21-22)",
     "angular velocity",
     {{{"thetadot_deg_s", "pitch rate d\xCE\xB8/dt"}, {nullptr, nullptr}, {nullptr, nullptr}}},
     true,
     false},
    {"delayed_response",
     "response_velocity",
     "Horizontal velocity after the disturbance (seed 003 eqs. 21-22)",
     "velocity",
     {{{"xdot_m_s", "horizontal velocity dx/dt"}, {nullptr, nullptr}, {nullptr, nullptr}}},
     true,
     false},
    {"fit",
     "response",
     "Measured and fitted pitch angle (seed 003 Fig. 11)",
     "pitch angle",
     {{{"theta_deg", "measured \xCE\xB8"},
       {"theta_fit_deg", "fitted model \xCE\xB8"},
       {nullptr, nullptr}}},
     false,
     true},
    {"fit",
     "response_position",
     "Measured and fitted horizontal position (seed 003 Fig. 11)",
     "position",
     {{{"x_m", "measured x"}, {"x_fit_m", "fitted model x"}, {nullptr, nullptr}}},
     true,
     true},
}};

std::vector<std::string> response_columns(const std::map<std::string, Column> &cols,
                                          const ResponseKind &k) {
  std::vector<std::string> out;
  for (const auto &[c, label] : k.curves)
    if (c && cols.count(c))
      out.push_back(c);
  return out;
}

const ResponseKind *response_kind(const Json &an, const std::string &name) {
  const std::string kind = kind_of(an);
  for (const ResponseKind &k : kResponseKinds)
    if (kind == k.analysis && name == k.name)
      return &k;
  return nullptr;
}

Figure response_figure(const Json &result, const Json &an, const ResponseKind &k,
                       const PlotOptions &opt) {
  if (opt.cycles != 1)
    bad("/cycles",
        "a response is not periodic: it is drawn once over its record; cycles must be 1");
  const auto cols = columns_of(result);
  std::vector<std::string> qs = opt.quantities.empty() ? response_columns(cols, k) : opt.quantities;
  if (qs.empty())
    bad("/time_series", "the result has no time series columns for the " + std::string(k.name) +
                            " plot (output.time_series off?)");
  const std::string unit = common_unit(cols, qs);
  // time in wingbeats: the cycle column, or t_s times the frequency; else seconds
  std::vector<double> x;
  std::string x_label = "time (wingbeats)";
  if (const auto c = cols.find("cycle"); c != cols.end()) {
    x = numbers(*c->second.values);
  } else {
    const auto t = cols.find("t_s");
    if (t == cols.end())
      bad("/time_series/columns/t_s", "the time series has no time column t_s");
    x = numbers(*t->second.values);
    double f = number_at(an, "/model/frequency_hz", 0);
    if (!(f > 0))
      f = number_at(result, "/spec/kinematics/frequency_hz", 0);
    if (f > 0)
      for (double &v : x)
        v *= f;
    else
      x_label = "time (s)";
  }
  render::CyclePlot p;
  p.periodic = false;
  p.title = opt.quantities.empty() ? k.title : "Time series";
  p.quantity = opt.quantities.empty() ? k.quantity : "value";
  if (!opt.quantities.empty() && qs.size() == 1)
    p.quantity = split_unit(qs[0]).first;
  p.unit = unit;
  p.t_over_T = x;
  p.zero_line = k.zero_line;
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.footnote = footnote_of(result, opt);
  for (const auto &q : qs) {
    render::Curve c;
    c.label = split_unit(q).first;
    for (const ResponseKind &other : kResponseKinds) // the column's name in any plot of the kind
      if (std::string(other.analysis) == k.analysis)
        for (const auto &[col, label] : other.curves)
          if (col && q == col)
            c.label = label;
    c.y = numbers(*cols.at(q).values);
    p.curves.push_back(std::move(c));
  }
  Figure fig = render::cycle_plot(p);
  fig.x.label = x_label;
  if (kind_of(an) == "delayed_response" || kind_of(an) == "fit")
    fig.footnote = "delays tau_theta " +
                   plain(number_at(result, "/spec/control/delays/tau_theta_cycles", 0)) +
                   ", tau_thetadot " +
                   plain(number_at(result, "/spec/control/delays/tau_thetadot_cycles", 0)) +
                   " wingbeats \xC2\xB7 " + fig.footnote;
  if (k.data_markers && opt.quantities.empty() && !fig.lines.empty()) {
    fig.lines[0].draw_line = false;
    fig.lines[0].marker = render::Marker::kCircle;
    fig.lines[0].marker_px = 6;
  }
  return fig;
}

// the passive coefficient sweeps (seed 003 Fig. 10): force and moment in seed 003's '+' units
struct PassiveKind {
  const char *name, *table, *column, *title, *x_label;
};
constexpr std::array<PassiveKind, 3> kPassiveKinds = {{
    {"passive_advance", "passive_advance_ratio", "advance_ratio",
     "Passive force and pitch moment against advance ratio (seed 003 Fig. 10B)",
     "advance ratio J (body velocity / U, non-dimensional)"},
    {"passive_pitch_rate", "passive_pitch_rate", "pitch_rate_deg_per_stroke",
     "Passive force and pitch moment against body pitch rate (seed 003 Fig. 10C)",
     "body pitch rate (deg per stroke)"},
    {"passive_psi_add", "passive_psi_add", "psi_add_deg",
     "Force and pitch moment against the added wing rotation \xCF\x88"
     "add (seed 003 Fig. 10A)",
     "added rotation \xCF\x88"
     "add (deg)"},
}};

const Json *passive_table(const Json &result, const PassiveKind &k) {
  const Json *t = find_pointer(result, ("/tables/" + std::string(k.table) + "/columns").c_str());
  return t && t->is_object() && t->contains(k.column) ? t : nullptr;
}

Figure passive_figure(const Json &result, const PassiveKind &k, const PlotOptions &opt) {
  no_options(k.name, opt, "the cycle-averaged loads of the passive sweep");
  const Json *cols = passive_table(result, k);
  if (!cols)
    bad("/tables/" + std::string(k.table), "the result has no passive sweep (control passive "
                                           "source measured)");
  auto col = [&](const char *name) {
    if (!cols->contains(name) || !(*cols)[name].is_object() || !(*cols)[name].contains("values"))
      bad("/tables/" + std::string(k.table) + "/columns/" + name, "missing column");
    return numbers((*cols)[name]["values"]);
  };
  const std::vector<double> x = col(k.column), fx = col("horizontal_force_N"),
                            m = col("pitch_moment_Nm");
  const double F = number_at(result, "/analysis/model/scales/force_N", 0),
               M = number_at(result, "/analysis/model/scales/torque_N_m", 0);
  if (!(F > 0) || !(M > 0))
    bad("/analysis/model/scales", "the passive plot needs the force and torque scales");
  render::SweepPlot p;
  p.title = k.title;
  p.x_label = k.x_label;
  p.quantity = "X\xE2\x81\xBA and M\xE2\x81\xBA (non-dimensional, seed 003 p. 165)";
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  render::SweepGroup gf, gm;
  gf.label = "horizontal force X\xE2\x81\xBA = X / \xCF\x81U\xC2\xB2Rc (forward +)";
  gm.label = "pitch moment M\xE2\x81\xBA = M / \xCF\x81U\xC2\xB2Rc\xC2\xB2 (nose up +)";
  for (std::size_t i = 0; i < x.size() && i < fx.size() && i < m.size(); ++i) {
    gf.x.push_back(x[i]);
    gf.y.push_back(fx[i] / F);
    gm.x.push_back(x[i]);
    gm.y.push_back(m[i] / M);
  }
  p.groups = {std::move(gf), std::move(gm)};
  const render::ScaledUnit fu = render::si_prefixed("N", F), mu = render::si_prefixed("N m", M);
  auto three = [](double v) { // three significant digits
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return std::string(buf);
  };
  p.footnote = "cycle means; \xCF\x81U\xC2\xB2Rc = " + three(F * fu.factor) + " " + fu.unit +
               ", \xCF\x81U\xC2\xB2Rc\xC2\xB2 = " + three(M * mu.factor) + " " + mu.unit +
               " \xC2\xB7 " + footnote_of(result, opt);
  Figure fig = render::sweep_plot(p);
  fig.zero_lines = true;
  return fig;
}

// ---- CFD results (analysis kind "cfd", docs/API.md "CFD runs") ----

// the force-coefficient columns of a CFD time series: every body's drag and lift
std::vector<std::string> cfd_coefficient_columns(const std::map<std::string, Column> &cols) {
  std::vector<std::string> out;
  auto ends = [](const std::string &s, const std::string &e) {
    return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
  };
  for (const char *which : {"drag_coefficient", "lift_coefficient"})
    for (const auto &[name, col] : cols)
      if (ends(name, which) && name.find("pressure_") == std::string::npos &&
          name.rfind("control_volume_", 0) != 0)
        out.push_back(name);
  // the first body's (unprefixed) columns lead
  std::stable_sort(out.begin(), out.end(), [](const std::string &a, const std::string &b) {
    const bool pa = a == "drag_coefficient" || a == "lift_coefficient",
               pb = b == "drag_coefficient" || b == "lift_coefficient";
    return pa && !pb;
  });
  return out;
}

std::string cfd_curve_label(const std::string &column) {
  static const std::map<std::string, std::string> kNames = {
      {"drag_coefficient", "drag C_D"},
      {"lift_coefficient", "lift C_L"},
      {"pressure_drag_coefficient", "pressure drag"},
      {"pressure_lift_coefficient", "pressure lift"},
      {"moment_coefficient", "moment C_M"},
      {"control_volume_drag_coefficient", "drag C_D, control volume"},
      {"control_volume_lift_coefficient", "lift C_L, control volume"}};
  const auto it = kNames.find(column);
  return it != kNames.end() ? it->second : split_unit(column).first;
}

Figure cfd_force_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  if (opt.cycles != 1)
    bad("/cycles", "a CFD record is not periodic: it is drawn once over the run; cycles must be 1");
  const auto cols = columns_of(result);
  const std::vector<std::string> qs =
      opt.quantities.empty() ? cfd_coefficient_columns(cols) : opt.quantities;
  if (qs.empty())
    bad("/time_series", "the result has no force-coefficient columns (output.time_series off?)");
  const std::string unit = common_unit(cols, qs);
  const auto t = cols.find("t_s");
  if (t == cols.end())
    bad("/time_series/columns/t_s", "the time series has no time column t_s");
  const double L = number_at(an, "/reference/length_m", 0),
               U = number_at(an, "/reference/speed_m_s", 0);
  std::vector<double> x = numbers(*t->second.values);
  const bool convective = L > 0 && U > 0;
  if (convective)
    for (double &v : x)
      v *= U / L;
  render::CyclePlot p;
  p.periodic = false;
  const bool coefficients = opt.quantities.empty() || unit == "-";
  p.title = opt.quantities.empty() ? "Force coefficients" : "Time series";
  p.quantity = coefficients ? "force coefficient" : "value";
  if (!opt.quantities.empty() && qs.size() == 1)
    p.quantity = split_unit(qs[0]).first;
  p.unit = unit == "-" ? "" : unit;
  p.t_over_T = x;
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  for (const auto &q : qs) {
    render::Curve c;
    c.label = cfd_curve_label(q);
    // another body's column: "wing: lift C_L"
    for (const char *base : {"_drag_coefficient", "_lift_coefficient"})
      if (const auto at = q.rfind(base);
          at != std::string::npos && at > 0 && at + std::strlen(base) == q.size() &&
          q.rfind("control_volume", 0) != 0 && q.rfind("pressure", 0) != 0)
        c.label = q.substr(0, at) + ": " + cfd_curve_label(base + 1);
    c.dashed = q.find("lift") != std::string::npos;
    c.y = numbers(*cols.at(q).values);
    p.curves.push_back(std::move(c));
  }
  std::string foot;
  for (const char *k : {"drag_coefficient_mean", "lift_coefficient_amplitude", "strouhal_number"})
    if (const Json *v = find_pointer(result, ("/summary/" + std::string(k)).c_str());
        v && v->is_number())
      foot += (foot.empty() ? "" : ", ") +
              std::string(k == std::string("drag_coefficient_mean")        ? "mean C_D "
                          : k == std::string("lift_coefficient_amplitude") ? "C_L amplitude "
                                                                           : "St ") +
              plain(std::round(v->get<double>() * 1000) / 1000);
  p.footnote = (foot.empty() ? "" : foot + " (last whole shedding periods) \xC2\xB7 ") + "Re " +
               plain(number_at(an, "/reference/reynolds_number", 0)) + " \xC2\xB7 " +
               footnote_of(result, opt);
  Figure fig = render::cycle_plot(p);
  fig.x.label = convective ? "time t U/L (convective units)" : "time (s)";
  // the impulsive start's peak (added mass, tens of times the later values) would flatten
  // the rest: the y range follows the record after the first tenth, and zero
  if (!fig.lines.empty() && !x.empty() && x.back() > x.front()) {
    const double from = x.front() + 0.1 * (x.back() - x.front());
    double lo = 0, hi = 0;
    bool cut = false;
    for (const auto &ln : fig.lines)
      for (std::size_t i = 0; i < ln.x.size() && i < ln.y.size(); ++i) {
        if (!std::isfinite(ln.y[i]))
          continue;
        if (ln.x[i] >= from) {
          lo = std::min(lo, ln.y[i]);
          hi = std::max(hi, ln.y[i]);
        }
      }
    for (const auto &ln : fig.lines)
      for (std::size_t i = 0; i < ln.x.size() && i < ln.y.size(); ++i)
        cut = cut || (ln.x[i] < from &&
                      (ln.y[i] > hi + 0.5 * (hi - lo) || ln.y[i] < lo - 0.5 * (hi - lo)));
    if (cut && hi > lo) {
      fig.y.min = lo - 0.08 * (hi - lo);
      fig.y.max = hi + 0.08 * (hi - lo);
      fig.footnote = "the start's peak is off the scale \xC2\xB7 " + fig.footnote;
    }
  }
  return fig;
}

Figure cfd_vorticity_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  no_options("vorticity", opt, "the last saved vorticity field with the bodies");
  const Json *snap = find_pointer(an, "/vorticity_snapshot");
  if (!snap || !snap->is_object())
    bad("/analysis/vorticity_snapshot", "the result has no vorticity snapshot");
  const int nx = snap->value("nx", 0), ny = snap->value("ny", 0);
  const Json *vals = find_pointer(*snap, "/values_1_s"), *xs = find_pointer(*snap, "/x_m"),
             *ys = find_pointer(*snap, "/y_m"), *mask = find_pointer(*snap, "/mask");
  if (nx < 2 || ny < 2 || !vals || !vals->is_array() ||
      vals->size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) || !xs ||
      !xs->is_array() || xs->size() != 2 || !ys || !ys->is_array() || ys->size() != 2)
    bad("/analysis/vorticity_snapshot", "the snapshot needs nx, ny >= 2, x_m, y_m and nx x ny "
                                        "values_1_s");
  render::MapPlot m;
  render::Field &f = m.field;
  f.nx = nx;
  f.ny = ny;
  f.x0 = (*xs)[0].get<double>();
  f.x1 = (*xs)[1].get<double>();
  f.y0 = (*ys)[0].get<double>();
  f.y1 = (*ys)[1].get<double>();
  f.values = numbers(*vals);
  if (mask && mask->is_array() && mask->size() == f.values.size())
    for (const auto &v : *mask)
      f.mask.push_back(v.is_number() && v.get<double>() != 0 ? 1 : 0);
  // the colour range: the 98th percentile of |omega| in the fluid (the peaks at the surface
  // would wash out the wake), symmetric about zero
  std::vector<double> mag;
  for (std::size_t i = 0; i < f.values.size(); ++i)
    if ((f.mask.empty() || !f.mask[i]) && std::isfinite(f.values[i]))
      mag.push_back(std::abs(f.values[i]));
  double vmax = 1;
  if (!mag.empty()) {
    const auto k = static_cast<std::size_t>(0.98 * static_cast<double>(mag.size() - 1));
    std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(k), mag.end());
    vmax = mag[k] > 0 ? mag[k] : 1;
  }
  for (double &v : f.values)
    v = std::clamp(v, -vmax, vmax);
  f.vmin = -vmax;
  f.vmax = vmax;
  f.map = render::Colormap::kDiverging;
  f.levels = 15;
  f.colorbar_label = "vorticity \xCF\x89 (1/s): red anticlockwise, blue clockwise";
  m.title = "Vorticity at t = " + plain(snap->value("time_s", 0.0)) + " s";
  m.x_label = "x (m)";
  m.y_label = "y (m)";
  m.equal_aspect = true;
  m.width_px = opt.width_px;
  m.height_px = opt.height_px;
  Figure fig = render::map_plot(m);
  fig.footnote = "bodies grey; colours clipped at \xC2\xB1" + plain(vmax) + " 1/s \xC2\xB7 " +
                 footnote_of(result, opt);
  return fig;
}

std::vector<PlotInfo> cfd_catalog(const Json &result, const Json &an) {
  std::vector<PlotInfo> out;
  const auto cols = columns_of(result);
  if (cols.count("t_s")) {
    auto qs = cfd_coefficient_columns(cols);
    if (!qs.empty())
      out.push_back({"force_coefficients", "Force coefficients over time", std::move(qs)});
  }
  if (const Json *snap = find_pointer(an, "/vorticity_snapshot"); snap && snap->is_object())
    out.push_back({"vorticity", "Vorticity snapshot with the bodies", {}});
  return out;
}

// ---- flexible-wing CFD results (analysis kind "flexible_wing_cfd", docs/API.md "Flexible
// wing CFD runs") ----

// a table's column (the time series' or one of `tables`) by name, empty when missing
std::vector<double> table_column(const Json *table, const std::string &name) {
  if (!table || !table->is_object() || !table->contains("columns"))
    return {};
  const Json &cols = (*table)["columns"];
  if (!cols.is_object() || !cols.contains(name) || !cols[name].is_object() ||
      !cols[name].contains("values"))
    return {};
  return numbers(cols[name]["values"]);
}

// the wing whose chords the figure draws: the flexible one, else the rigid one
const Json *chord_wing(const Json &an) {
  for (const char *w : {"/wings/flexible", "/wings/rigid"})
    if (const Json *c = find_pointer(an, (std::string(w) + "/chords/hover").c_str());
        c && c->is_array() && !c->empty())
      return find_pointer(an, w);
  return nullptr;
}

// seed 001 Fig. 6: the chords over the hover cycle and under the +du perturbation, in the
// longitudinal plane (X forward, Y up) relative to the centre of mass, equal scales. The two
// half strokes pass the same stations: the backward half stroke (the stroke angle falling,
// tau 0 to 0.5) is drawn 1.6 chords lower, as in the stroke diagram.
Figure deformed_chord_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  no_options("deformed_chord", opt, "the chord snapshots of the analysis");
  const Json *wing = chord_wing(an);
  if (!wing)
    bad("/analysis/wings/flexible/chords/hover", "the result has no chord snapshots");
  const bool flexible = wing->value("flexible", true);
  const std::string w = std::string("/analysis/wings/") + (flexible ? "flexible" : "rigid");
  const Json &chords = (*wing)["chords"];
  const std::vector<double> tau = numbers(chords.value("tau", Json::array()));
  const double chord_mm = 1e3 * number_at(an, "/reference/chord_m", 0);
  if (!(chord_mm > 0))
    bad("/analysis/reference/chord_m", "the result has no chord length");
  const double lower_mm = -1.6 * chord_mm; // the backward half stroke's row
  Figure fig;
  fig.width_px = opt.width_px;
  fig.height_px = opt.height_px;
  fig.title = std::string("Deformed ") + (flexible ? "flexible" : "rigid") +
              " wing in hover and under a horizontal perturbation (seed 001 Fig. 6)";
  fig.x.label = "X, forward (mm)";
  fig.y.label = "Y, up (mm)";
  fig.equal_aspect = true;
  const double du = number_at(an, "/perturbations/velocity_m_s", 0);
  struct Set {
    const char *member;
    std::string label;
    std::size_t colour;
  };
  const Set sets[2] = {
      {"hover", "hover (dot: leading edge)", 0},
      {"perturbed", "forward velocity +" + plain(std::round(du * 1e4) / 1e4) + " m/s", 1}};
  std::size_t drawn = 0;
  double x_min = 0, top = 0;
  for (const Set &set : sets) {
    const Json &list = chords.value(set.member, Json::array());
    render::Line ln, le;
    ln.label = set.label;
    ln.color = render::series_color(set.colour);
    ln.width_px = 2.0f;
    ln.aggregate = false;
    le.color = ln.color;
    le.draw_line = false;
    le.marker = render::Marker::kCircle;
    le.marker_px = 7.0f;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const Json &c = list[k];
      const std::vector<double> x = c.contains("x_m") ? numbers(c["x_m"]) : std::vector<double>{},
                                y = c.contains("y_m") ? numbers(c["y_m"]) : std::vector<double>{};
      if (x.size() != y.size() || x.size() < 2)
        bad(w + "/chords/" + set.member + "/" + std::to_string(k),
            "a chord needs x_m and y_m of the same length, at least 2 points");
      const double t = k < tau.size() ? tau[k] - std::floor(tau[k]) : 0;
      const double dy = t > 0 && t < 0.5 ? lower_mm : 0.0;
      if (!ln.x.empty()) { // a break between chords
        ln.x.push_back(std::nan(""));
        ln.y.push_back(std::nan(""));
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        ln.x.push_back(1e3 * x[i]);
        ln.y.push_back(1e3 * y[i] + dy);
        x_min = std::min(x_min, 1e3 * x[i]);
        top = std::max(top, 1e3 * y[i]);
      }
      le.x.push_back(1e3 * x.front());
      le.y.push_back(1e3 * y.front() + dy);
    }
    if (ln.x.empty())
      continue;
    ++drawn;
    fig.lines.push_back(std::move(ln));
    fig.lines.push_back(std::move(le));
  }
  // the rows' names, above each row at the left
  fig.annotations.push_back({x_min, top + 0.25 * chord_mm,
                             "forward half stroke (\xCF\x84 0.5\xE2\x80\x93"
                             "1)"});
  fig.annotations.push_back({x_min, top + lower_mm + 0.25 * chord_mm,
                             "backward half stroke (\xCF\x84 0\xE2\x80\x93"
                             "0.5), 1.6 chords lower"});
  fig.footnote = std::to_string(tau.size()) + " phases, relative to the centre of mass" +
                 (drawn < 2 ? ", no perturbed cycle (derivatives off)" : "") + " \xC2\xB7 " +
                 footnote_of(result, opt);
  return fig;
}

// the pitch of the chord over the hover cycle: the flexible wing's passive pitch and the
// rigid wing's schedule (its own hover cycle, tables.rigid_hover_cycle)
Figure flexible_pitch_figure(const Json &result, const Json &an, const PlotOptions &opt) {
  if (!opt.quantities.empty())
    bad("/quantities", "the passive_pitch plot draws the wings' pitch; it takes no quantities");
  const Json *ts = find_pointer(result, "/time_series");
  const std::vector<double> tau = table_column(ts, "tau"),
                            pitch = table_column(ts, "passive_pitch_deg");
  if (tau.size() < 2 || pitch.size() != tau.size())
    bad("/time_series/columns/passive_pitch_deg",
        "the result has no hover cycle with tau and passive_pitch_deg (output.time_series off?)");
  const bool flexible = find_pointer(an, "/wings/flexible") != nullptr;
  render::CyclePlot p;
  p.title = "Chord pitch over the hover cycle: flexible wing and rigid schedule (seed 001 Fig. 5a)";
  p.quantity = "pitch from the stroke-plane normal";
  p.unit = "deg";
  p.t_over_T = tau;
  p.cycles = opt.cycles;
  p.width_px = opt.width_px;
  p.height_px = opt.height_px;
  p.downstroke = downstroke_of(tau, table_column(ts, "stroke_deg"));
  render::Curve c;
  c.label = flexible ? "flexible wing, passive pitch" : "rigid wing, prescribed pitch";
  c.y = pitch;
  p.curves.push_back(std::move(c));
  p.footnote = footnote_of(result, opt);
  Figure fig = render::cycle_plot(p);
  // the rigid wing's own cycle (its time step may differ): a dashed line over its own tau
  const Json *rigid = find_pointer(result, "/tables/rigid_hover_cycle");
  const std::vector<double> rt = table_column(rigid, "tau"),
                            rp = table_column(rigid, "passive_pitch_deg");
  if (rt.size() >= 2 && rp.size() == rt.size()) {
    render::Line ln;
    ln.label = "rigid wing, the flexible wing's hover pitch as its schedule";
    ln.color = render::series_color(1);
    ln.dashed = true;
    for (int k = 0; k < std::max(1, opt.cycles); ++k)
      for (std::size_t i = 0; i < rt.size(); ++i) {
        ln.x.push_back(k + rt[i]);
        ln.y.push_back(rp[i]);
      }
    ln.x.push_back(std::max(1, opt.cycles) + rt[0]); // periodic: close the last cycle
    ln.y.push_back(rp[0]);
    fig.lines.push_back(std::move(ln));
  }
  fig.x.label = "phase of the cycle (t/T)";
  return fig;
}

std::vector<PlotInfo> flexible_wing_catalog(const Json &result, const Json &an) {
  std::vector<PlotInfo> out;
  const EigenSets e = eigen_sets(an);
  if (!(e.first.values.empty() && e.second.values.empty()))
    out.push_back({"eigenvalues", e.title, {}});
  const Json *ts = find_pointer(result, "/time_series");
  if (!table_column(ts, "passive_pitch_deg").empty() && !table_column(ts, "tau").empty())
    out.push_back(
        {"passive_pitch", "Chord pitch over the hover cycle, flexible and rigid wing", {}});
  if (chord_wing(an))
    out.push_back({"deformed_chord",
                   "Deformed wing in hover and under a horizontal perturbation (seed 001 Fig. 6)",
                   {}});
  return out;
}

std::vector<PlotInfo> analysis_catalog(const Json &result, const Json &an) {
  std::vector<PlotInfo> out;
  const std::string kind = kind_of(an);
  if (kind == "cfd")
    return cfd_catalog(result, an);
  if (kind == "flexible_wing_cfd")
    return flexible_wing_catalog(result, an);
  const EigenSets e = eigen_sets(an);
  if (kind != "trim" && kind != "free_flight" && kind != "passive" &&
      !(e.first.values.empty() && e.second.values.empty()))
    out.push_back({"eigenvalues", e.title, {}});
  if (kind == "stability" && pole_loci_of(an))
    out.push_back({"pole_loci",
                   "Pole loci: each longitudinal derivative from 1 to 2.5 times its value (seed "
                   "001 Fig. 3)",
                   {}});
  auto object_at = [&](const char *pointer) {
    const Json *m = find_pointer(an, pointer);
    return m && m->is_object();
  };
  if (object_at("/stability_map"))
    out.push_back(
        {"stability_map", "Stability map over the feedback gains (seed 003 Fig. 12)", {}});
  if (object_at("/delay_map"))
    out.push_back({"delay_map", "RMS pitch error over the sensory delays (seed 003 Fig. 14)", {}});
  const auto cols = columns_of(result);
  if (cols.count("t_s"))
    for (const ResponseKind &k : kResponseKinds)
      if (kind == k.analysis) {
        auto qs = response_columns(cols, k);
        if (!qs.empty())
          out.push_back({k.name, k.title, std::move(qs)});
      }
  for (const PassiveKind &k : kPassiveKinds)
    if (passive_table(result, k))
      out.push_back({k.name, k.title, {}});
  return out;
}

// nullopt when `name` is not a plot of flight and control results
std::optional<Figure> analysis_figure(const Json &result, const Json &an, const std::string &name,
                                      const PlotOptions &opt) {
  if (kind_of(an) == "cfd") {
    if (name == "force_coefficients")
      return cfd_force_figure(result, an, opt);
    if (name == "vorticity")
      return cfd_vorticity_figure(result, an, opt);
    return std::nullopt;
  }
  if (kind_of(an) == "flexible_wing_cfd") {
    if (name == "eigenvalues")
      return eigenvalue_figure(result, an, opt);
    if (name == "passive_pitch")
      return flexible_pitch_figure(result, an, opt);
    if (name == "deformed_chord")
      return deformed_chord_figure(result, an, opt);
    return std::nullopt;
  }
  if (name == "eigenvalues")
    return eigenvalue_figure(result, an, opt);
  if (name == "pole_loci")
    return pole_loci_figure(result, an, opt);
  if (name == "stability_map")
    return stability_map_figure(result, an, opt);
  if (name == "delay_map")
    return delay_map_figure(result, an, opt);
  if (const ResponseKind *k = response_kind(an, name))
    return response_figure(result, an, *k, opt);
  for (const PassiveKind &k : kPassiveKinds)
    if (name == k.name)
      return passive_figure(result, k, opt);
  return std::nullopt;
}

} // namespace

std::pair<std::string, std::string> split_unit(const std::string &key) {
  // first match wins: longer suffixes before the ones they end with
  static const std::array<std::pair<const char *, const char *>, 39> kSuffixes = {{
      {"_N_m_s_per_rad", "N m s/rad"},
      {"_N_m_per_rad", "N m/rad"},
      {"_N_s_per_rad", "N s/rad"},
      {"_N_s_per_m", "N s/m"},
      {"_N_per_m", "N/m"},
      {"_W_per_m", "W/m"},
      {"_J_per_m", "J/m"},
      {"_N_per_rad", "N/rad"},
      {"_N_m_s", "N m s"},
      {"_N_s", "N s"},
      {"_W_kg", "W/kg"},
      {"_deg_s", "deg/s"},
      {"_per_s", "1/s"},
      {"_Nm", "N m"},
      {"_wingbeats", "wingbeats"},
      {"_cycles", "wingbeats"}, // durations in wingbeats (tau_theta_cycles)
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
  // flight and control results: their own plots (a time series of theirs is not a cycle)
  if (const Json *an = analysis_of(result))
    return analysis_catalog(result, *an);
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
  if (const Json *an = analysis_of(result)) {
    if (auto fig = analysis_figure(result, *an, name, opt))
      return std::move(*fig);
    std::string known;
    for (const auto &p : analysis_catalog(result, *an))
      known += std::string(known.empty() ? "" : ", ") + p.name;
    bad("/name", "no plot named '" + name + "' for a " + kind_of(*an) + " result (" +
                     (known.empty() ? std::string("it has none") : "it has " + known) +
                     "; the quasi-steady plots need a quasi-steady run)");
  }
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
  known += "; flight and control results: eigenvalues, pole_loci, stability_map, delay_map, "
           "response, response_attitude, response_rates, response_velocity, response_position";
  for (const PassiveKind &k : kPassiveKinds)
    known += std::string(", ") + k.name;
  known += "; CFD results: force_coefficients, vorticity; flexible-wing CFD results: "
           "eigenvalues, passive_pitch, deformed_chord";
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
    // the headline value of the members' kind: flight and control results first (a quasi-
    // steady run has none of these keys), then the vertical force
    bool found = false;
    for (const char *key : {"rms_pitch_error_deg", "delay_map_unstable_cells",
                            "closed_loop_max_real_per_s", "flexible_max_real_part_per_s",
                            "longitudinal_max_real_per_s", "free_flight_max_pitch_change_deg",
                            "trim_stroke_amplitude_deg", "vertical_force_mean_N"}) {
      y = key;
      for (const auto &r : rows)
        found = found || (r.contains(y) && r[y].is_number());
      if (found)
        break;
    }
    if (!found)
      y = "vertical_force_mean_N";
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
