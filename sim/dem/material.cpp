#include "sim/dem/material.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "config/value_text.hpp"
#include "sim/dem/contact/kernels.hpp"

namespace pdrig::sim::dem {

namespace {
[[noreturn]] void bad(const std::string& where, const std::string& key, double v, const std::string& what) {
  throw config::ConfigError(where + "." + key + " = " + config::value_text(v) + ": " + what);
}
}  // namespace

int MaterialTable::add(Material m, const std::string& where) {
  if (!(m.youngs_modulus_pa > 0)) bad(where, "youngs_modulus_pa", m.youngs_modulus_pa, "must be > 0");
  if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5)) bad(where, "poisson_ratio", m.poisson_ratio, "must be in (-1, 0.5)");
  if (!(m.density_kg_per_m3 > 0)) bad(where, "density_kg_per_m3", m.density_kg_per_m3, "must be > 0");
  for (const auto& o : materials_)
    if (o.name == m.name) throw config::ConfigError(where + ": material '" + m.name + "' defined twice");
  const int n_old = size();
  std::vector<PairCoefficients> c((n_old + 1) * (n_old + 1));
  std::vector<char> s((n_old + 1) * (n_old + 1), 0);
  for (int a = 0; a < n_old; ++a)
    for (int b = 0; b < n_old; ++b) {
      c[a * (n_old + 1) + b] = coeffs_[a * n_old + b];
      s[a * (n_old + 1) + b] = set_[a * n_old + b];
    }
  coeffs_ = std::move(c);
  set_ = std::move(s);
  materials_.push_back(std::move(m));
  rebuild();
  return n_old;
}

void MaterialTable::set_pair(int a, int b, PairCoefficients c, const std::string& where) {
  if (!(c.restitution > 0 && c.restitution <= 1)) bad(where, "restitution", c.restitution, "must be in (0, 1]");
  if (!(c.sliding_friction >= 0)) bad(where, "sliding_friction", c.sliding_friction, "must be >= 0");
  if (!(c.rolling_friction >= 0)) bad(where, "rolling_friction", c.rolling_friction, "must be >= 0");
  const int n = size();
  coeffs_[a * n + b] = coeffs_[b * n + a] = c;
  set_[a * n + b] = set_[b * n + a] = 1;
  rebuild();
}

void MaterialTable::set_stiffness_scale(double scale) {
  if (!(scale > 0 && std::isfinite(scale)))
    throw config::ConfigError("stiffness_scale = " + config::value_text(scale) + ": must be > 0 and finite");
  stiffness_scale_ = scale;
  rebuild();
}

void MaterialTable::rebuild() {
  const int n = size();
  constants_.assign(n * n, {});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const Material& ma = materials_[a];
      const Material& mb = materials_[b];
      PairConstants& k = constants_[a * n + b];
      k.e_star_pa = effective_youngs_modulus_pa(ma.youngs_modulus_pa * stiffness_scale_, ma.poisson_ratio,
                                                mb.youngs_modulus_pa * stiffness_scale_, mb.poisson_ratio);
      k.g_star_pa = effective_shear_modulus_pa(ma.youngs_modulus_pa * stiffness_scale_, ma.poisson_ratio,
                                               mb.youngs_modulus_pa * stiffness_scale_, mb.poisson_ratio);
      k.sqrt_st_over_sn = std::sqrt(4.0 * k.g_star_pa / k.e_star_pa);
      const PairCoefficients& c = coeffs_[a * n + b];
      k.restitution = c.restitution;
      k.beta = set_[a * n + b] ? damping_beta(c.restitution) : 0.0;
      k.sliding_friction = c.sliding_friction;
      k.rolling_friction = c.rolling_friction;
    }
}

int MaterialTable::index(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (materials_[i].name == name) return i;
  throw config::ConfigError("material '" + name + "' is not defined under \"materials\"");
}

bool MaterialTable::has_pair(int a, int b) const { return set_.at(a * size() + b) != 0; }

const PairConstants& MaterialTable::pair(int a, int b) const {
  if (!has_pair(a, b))
    throw config::ConfigError("no interaction given for materials '" + materials_.at(a).name + "' and '" +
                              materials_.at(b).name + "' (add it to \"interactions\")");
  return constants_[a * size() + b];
}

double rayleigh_time_s(double radius_m, double youngs_modulus_pa, double poisson_ratio,
                       double density_kg_per_m3) {
  const double g = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio));
  return std::numbers::pi * radius_m * std::sqrt(density_kg_per_m3 / g) / (0.1631 * poisson_ratio + 0.8766);
}

}  // namespace pdrig::sim::dem
