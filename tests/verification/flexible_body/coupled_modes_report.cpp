// Prints the natural frequencies of a case's gear model linearised about rest, with the rigid
// driver (what one way integrates) and with the FE body's modes inside (two way), and where
// each lands after point sampling at the case's output rate (aliases fold about multiples
// of the rate). Not a test: the figures behind docs/flexible-body.md ("Why two way differs").
// With --set 'flexible_body.static_correction="mesh_contact"' the two-way model carries the
// static correction, and its residual compliance at the contact is printed too.
// Linearisation: mesh in contact at the mean mesh stiffness (backlash, transmission error,
// load torque, friction and misalignment removed; the mesh force is then linear in the
// state), with every damping of the case (bearings, mesh, housings, modal): the Jacobian of
// the first-order right-hand side by central differences (linear, so exact to round-off).
// Usage: coupled_modes_report CASE.json [SPEED_RPM] [--set K.P=V ...]
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "sim/case/sim_case.hpp"
#include "sim/coupling/flexible_gear.hpp"
#include "sim/gear/gear_case.hpp"

using namespace pdrig::sim;

namespace {

const char* dof_name(int i) {
  static const char* names[] = {"x1", "y1", "th1", "x2", "y2", "th2", "h1.ux", "h1.uy", "h1.uz", "h1.phx", "h1.phy",
                                "h2.ux", "h2.uy", "h2.uz", "h2.phx", "h2.phy"};
  return i < gear::dof_count ? names[i] : "eta";
}

// Modes of the first-order system over z without the energy integrals: natural frequency
// |lambda| / 2 pi [Hz] and damping ratio -Re(lambda) / |lambda|, ascending, each with the
// rigid displacement DOF of largest |amplitude| (rotations times the base radius, metres).
void print_modes(const gear::GearPairModel& pair, double sample_rate_hz, double fmax_hz) {
  const int n_modal = pair.flexible_driver() ? pair.flexible_driver()->count() : 0;
  const int ns = 2 * gear::dof_count + 2 * n_modal;  // energy integrals (last 3) left out
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(pair.state_size());
  Eigen::MatrixXd a(ns, ns);
  Eigen::VectorXd dp, dm;
  for (int j = 0; j < ns; ++j) {
    Eigen::VectorXd zp = z0, zm = z0;
    zp[j] += 1e-7;
    zm[j] -= 1e-7;
    pair.rhs(0, zp, dp);
    pair.rhs(0, zm, dm);
    a.col(j) = (dp.head(ns) - dm.head(ns)) / 2e-7;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(a);
  struct Mode { double f_hz, zeta; int dof; };
  std::vector<Mode> modes;
  for (int i = 0; i < ns; ++i) {
    const std::complex<double> l = es.eigenvalues()[i];
    if (!(l.imag() > 1)) continue;  // one of each conjugate pair; held DOFs give lambda = 0
    Eigen::VectorXd v = es.eigenvectors().col(i).head(gear::dof_count).cwiseAbs();
    v[gear::th1] *= pair.params().geometry.base_radius_m(1);
    v[gear::th2] *= pair.params().geometry.base_radius_m(2);
    Eigen::Index k = 0;
    v.maxCoeff(&k);
    modes.push_back({std::abs(l) / (2 * M_PI), -l.real() / std::abs(l), static_cast<int>(k)});
  }
  std::sort(modes.begin(), modes.end(), [](const Mode& x, const Mode& y) { return x.f_hz < y.f_hz; });
  for (const Mode& m : modes) {
    if (m.f_hz > fmax_hz) break;
    const double folded = std::abs(m.f_hz - sample_rate_hz * std::round(m.f_hz / sample_rate_hz));
    std::printf("  %9.1f Hz  zeta %6.4f  (largest rigid DOF %-6s)  sampled at %.0f Hz: seen at %7.1f Hz\n", m.f_hz,
                m.zeta, dof_name(m.dof), sample_rate_hz, folded);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help")) {
    std::puts("usage: coupled_modes_report CASE.json [SPEED_RPM] [--set K.P=V ...]");
    return argc < 2 ? 2 : 0;
  }
  try {
    double rpm = 600;
    std::vector<std::string> overrides;
    for (int i = 2; i < argc; ++i) {
      if (!std::strcmp(argv[i], "--set") && i + 1 < argc) overrides.push_back(argv[++i]);
      else rpm = std::atof(argv[i]);
    }
    const SimCase c = load_sim_case(argv[1], overrides);
    auto gp = gear::load_gear_pair(pdrig::config::Params::from_json(c.gear_pair, c.file), rpm);
    (void)gear::load_housing(pdrig::config::Params::from_json(c.housing, c.file), gp);
    gp.stiffness = gear::MeshStiffness::constant(gp.stiffness.mean_n_per_m());
    gp.backlash_half_m = 0;
    gp.transmission_error.clear();
    gp.load_torque_n_m = 0;
    gp.friction_coefficient = 0;
    gp.misalignment_rad = 0;
    const double fs = c.output.sample_rate_hz, fmax = 4 * fs;
    std::printf("%s at %.0f rpm: mesh frequency %.1f Hz, mean mesh stiffness %.4g N/m, output %.0f Hz\n", argv[1], rpm,
                gp.geometry.mesh_frequency_hz(rpm), gp.stiffness.mean_n_per_m(), fs);
    std::printf("rigid driver (one way: the recorded response is this model's):\n");
    print_modes(gear::GearPairModel(gp), fs, fmax);
    if (c.flexible_body) {
      const auto spec = coupling::flexible_body_spec_from_params(
          pdrig::config::Params::from_json(*c.flexible_body, c.file), c.base_dir);
      const auto body = coupling::build_flexible_body_model(spec);
      gear::GearPairModel pair(gp);
      auto modes = std::make_shared<gear::FlexibleDriverModes>(
          *coupling::flexible_driver_modes(body, gp.geometry.working_pressure_angle_rad()));
      pair.set_flexible_driver(modes);
      std::printf("FE body two way (%ld clamped modes, lowest %.1f Hz):\n", static_cast<long>(modes->count()),
                  modes->omega_rad_per_s[0] / (2 * M_PI));
      print_modes(pair, fs, fmax);
      Eigen::VectorXd g(modes->count());
      modes->mesh_modal_force_per_n(0, g);
      const double c_modal = (g.array() / modes->omega_rad_per_s.array()).square().sum();
      std::printf("the kept modes' compliance at the contact along the line of action (in series with the mesh): "
                  "%.4g m/N = %.1f %% of 1/k_mean\n", c_modal, 100 * c_modal * gp.stiffness.mean_n_per_m());
      if (modes->mesh_residual_compliance_m_per_n) {  // flexible_body.static_correction = "mesh_contact"
        // The residual compliance along the line of action over one revolution (one sample
        // per stored angle), against the mesh's own compliance 1 / k_mean.
        const int na = static_cast<int>(body->rim_residual_compliance_m_per_n.size());
        double lo = 1e300, hi = 0, sum = 0;
        for (int j = 0; j < na; ++j) {
          const double compliance = modes->mesh_residual_compliance_m_per_n(2 * M_PI * j / na);
          lo = std::min(lo, compliance);
          hi = std::max(hi, compliance);
          sum += compliance;
        }
        const double km = gp.stiffness.mean_n_per_m();
        std::printf("static correction (%d rim angles, %.1f s): residual compliance along the line of action "
                    "%.4g m/N at theta = 0; over a revolution min %.4g, mean %.4g, max %.4g m/N = %.1f / %.1f / "
                    "%.1f %% of 1/k_mean\n",
                    na, body->static_correction_seconds, modes->mesh_residual_compliance_m_per_n(0), lo, sum / na, hi,
                    100 * lo * km, 100 * sum / na * km, 100 * hi * km);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
