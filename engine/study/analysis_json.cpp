#include "study/analysis_json.hpp"

namespace wb {

Json complex_json(std::complex<Real> z) { return Json::array({z.real(), z.imag()}); }

Json matrix_json(const Eigen::MatrixXd &M) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    Json r = Json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      r.push_back(M(i, j));
    rows.push_back(r);
  }
  return rows;
}

Json modes_json(const std::vector<Mode> &modes, const std::vector<std::string> &states) {
  Json out = Json::array();
  for (const Mode &m : modes) {
    Json v = Json::object();
    for (std::size_t k = 0; k < states.size(); ++k)
      v[states[k]] = complex_json(m.eigenvector(static_cast<Eigen::Index>(k)));
    out.push_back({{"kind", to_string(m.kind)},
                   {"eigenvalue_per_s", complex_json(m.eigenvalue)},
                   {"eigenvalue_per_cycle", complex_json(m.eigenvalue_per_cycle)},
                   {"conjugate_pair", m.conjugate_pair},
                   {"time_to_half_or_double_s", m.time_to_half_or_double_s},
                   {"time_to_half_or_double_cycles", m.time_to_half_or_double_cycles},
                   {"period_s", m.period_s},
                   {"period_cycles", m.period_cycles},
                   {"damping_ratio", m.damping_ratio},
                   {"eigenvector", v}});
  }
  return out;
}

std::string unit_key(const char *unit) {
  std::string out;
  for (const char *c = unit; *c; ++c)
    out += *c == ' ' ? std::string("_") : *c == '/' ? std::string("_per_") : std::string(1, *c);
  return out;
}

} // namespace wb
