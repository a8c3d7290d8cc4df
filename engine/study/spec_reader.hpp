#pragma once
// Reading a resolved run spec into engine objects (study/spec.cpp and study/flight_spec.cpp):
// the Reader collects every problem with its JSON pointer instead of stopping at the first.
#include "study/spec.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace wb {

// Collects problems while reading a resolved spec.
class Reader {
public:
  explicit Reader(const Json &doc) : doc_(doc) {}
  std::vector<Problem> problems;

  bool has(const std::string &ptr) const { return doc_.contains(Json::json_pointer(ptr)); }
  const Json *get(const std::string &ptr) const {
    const Json::json_pointer p(ptr);
    return doc_.contains(p) ? &doc_.at(p) : nullptr;
  }
  void fail(const std::string &ptr, const std::string &msg) { problems.push_back({ptr, msg}); }

  Real num(const std::string &ptr) {
    const Json *v = get(ptr);
    if (!v) {
      fail(ptr, "required value is missing (give it or name a preset that has it)");
      return 0;
    }
    if (!v->is_number()) {
      fail(ptr, "must be a number");
      return 0;
    }
    const Real x = v->get<Real>();
    if (!std::isfinite(x))
      fail(ptr, "must be finite");
    return x;
  }
  Real num_or(const std::string &ptr, Real def) { return has(ptr) ? num(ptr) : def; }
  std::string str_or(const std::string &ptr, const std::string &def) {
    const Json *v = get(ptr);
    return (v && v->is_string()) ? v->get<std::string>() : def;
  }
  bool bool_or(const std::string &ptr, bool def) {
    const Json *v = get(ptr);
    return (v && v->is_boolean()) ? v->get<bool>() : def;
  }
  std::vector<Real> nums(const std::string &ptr, bool required = true) {
    const Json *v = get(ptr);
    std::vector<Real> out;
    if (!v) {
      if (required)
        fail(ptr, "required array is missing");
      return out;
    }
    if (!v->is_array()) {
      fail(ptr, "must be an array of numbers");
      return out;
    }
    for (std::size_t i = 0; i < v->size(); ++i) {
      if (!(*v)[i].is_number()) {
        fail(ptr + "/" + std::to_string(i), "must be a number");
        out.push_back(0);
      } else {
        out.push_back((*v)[i].get<Real>());
      }
    }
    return out;
  }
  Vec3 vec3_or(const std::string &ptr, const Vec3 &def) {
    if (!has(ptr))
      return def;
    const auto v = nums(ptr);
    if (v.size() != 3) {
      fail(ptr, "must have 3 components");
      return def;
    }
    return {v[0], v[1], v[2]};
  }

private:
  const Json &doc_;
};

// /flight and /control (study/flight_spec.cpp)
void read_flight(Reader &rd, RunConfig &cfg);
void read_control(Reader &rd, RunConfig &cfg, const std::filesystem::path &base_dir);
// /cfd (study/cfd_spec.cpp): a run of its own kind, without insect and kinematics
void read_cfd(Reader &rd, RunConfig &cfg);
// /flexible_wing (study/flexible_wing_spec.cpp): a run of its own kind, without insect,
// kinematics or /cfd
void read_flexible_wing(Reader &rd, RunConfig &cfg);

} // namespace wb
