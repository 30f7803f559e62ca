#pragma once
// The particle bed's own dynamics (docs/bed-response.md): the case's
// damper (cavity walls, particles, materials, stiffness scale) in the gear-fixed frame at a
// constant speed (centrifugal and Coriolis forces, gravity turning once per revolution), its
// cavity wall given a prescribed translational acceleration a(t) d along one gear-fixed
// direction d (radial: from the gear axis to the cavity axis; tangential: z x radial, the
// sense of rotation; axial: z). a(t) is a random-phase multisine flat over the band
// (multisine.hpp) held over each output sample; the response is the force of the wall on
// the bed along d, F(t), the mean over each output sample of the DEM's wall force (times
// the load scale of a periodic slice). The effective (apparent) mass is
//   M(f) = F(f) / a(f)   (H1 over whole periods, h1_estimate.hpp),
// a rigid lump of mass m gives M = m; with the FFT's e^{-i w t} convention a bed that
// takes power has Im M < 0: the mean power taken at a line of amplitude |a| is
// -|a|^2 Im M / (2 w).
//
// Sequence: the bed settles in the field without excitation for the case's warm-up
// (output.warmup_revolutions driver revolutions), then the excitation runs one period
// (discarded: transient) and P recorded periods. Before the estimate the force loses its
// slow part (mean, linear trend, the revolution harmonics below the band: gravity turning in
// the frame), which is not on the multisine's lines and would leak into them.
//
// Energy balance over the recorded stretch, in the gear-fixed frame (the DEM's integration
// frame, where the walls are still and their prescribed motion acts on each particle as the
// inertial force -m a d):
//   W_walls + W_gravity + W_euler = D + dKE + dE_elastic + dU_centrifugal,
// W_walls = -a d . sum m dx (the work of the walls' prescribed motion, a held per sample),
// W_gravity = sum m g_frame(t_mid) . dx per sample (gravity turns in the frame, so it has no
// potential there), W_euler = 0 (constant speed: no angular acceleration),
// U_centrifugal = -w^2/2 sum m rho^2 (rho: distance from the gear axis), KE relative to the
// frame (translational + rotational), D the contacts' normal, friction and rolling
// dissipation. These sums are taken outside the engine, independently of the engine's own
// body-work sum (reported beside it as engine_residual_j). Coriolis forces do no work.
//
// A frozen bed (`frozen`): after the warm-up the particles are glued where they are, a rigid
// body at rest in the cavity; the wall force is then what holds each particle at rest,
// -m (g_frame - a d + w^2 rho), no DEM step is taken, and M = bed mass is the estimator's
// control. Units: SI; speeds in rpm at the interface.
#include <array>
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sim/case/sim_case.hpp"

namespace pdrig::sim::bed {

enum class Direction { radial, tangential, axial };
const char* direction_name(Direction d);
/// "radial" | "tangential" | "axial"; nullopt otherwise.
std::optional<Direction> parse_direction(const std::string& text);

struct BedResponseOptions {
  double speed_rpm = 0;                   ///< driver speed (the case's bench unit)
  std::optional<double> filling_rate;     ///< nullopt: the case's particles as given
  Direction direction = Direction::radial;
  double band_lo_hz = 0, band_hi_hz = 0;  ///< excited band, inside (0, Nyquist)
  double level_m_per_s2 = 0;              ///< RMS of the wall acceleration
  double duration_s = 0;                  ///< recorded stretch (P whole periods)
  int periods = 4;                        ///< P >= 2: averages of the H1 estimate
  unsigned long long seed = 1;            ///< multisine phases
  bool frozen = false;
  int threads = 0;                        ///< DEM OpenMP threads (0: OpenMP default)
  /// K >= 1: the record (and its energy balance) runs at the DEM step / K from the bed
  /// settled and shaken through the transient period at the case's step, so that runs with
  /// different K start from one state and differ by the step alone.
  int record_step_divisor = 1;
};

struct BedEnergyBalance {
  double wall_work_j = 0, gravity_work_j = 0, euler_work_j = 0;
  double dissipated_j = 0, kinetic_change_j = 0, elastic_change_j = 0, centrifugal_potential_change_j = 0;
  /// dissipated_j by the engine's terms: normal dashpot, tangential (dashpot, slip), rolling.
  double dissipated_normal_j = 0, dissipated_friction_j = 0, dissipated_rolling_j = 0;
  /// wall + gravity + euler - (dissipated + kinetic + elastic + centrifugal).
  double residual_j = 0;
  /// The engine's own balance over the same stretch: dKE + dE_el - its body work + D.
  double engine_residual_j = 0;
  double residual_fraction() const { return dissipated_j != 0 ? residual_j / dissipated_j : 0.0; }
};

struct BedResponsePoint {
  BedResponseOptions options;
  std::vector<double> frequency_hz;
  std::vector<double> effective_mass_real_kg, effective_mass_imag_kg, coherence;
  double bed_mass_kg = 0;          ///< the particles' mass, times the load scale
  double dissipated_power_w = 0;   ///< D / recorded duration (load scale applied), the engine's book
  /// The walls' work / recorded duration: the power the bed takes from the shaking walls
  /// (its mean is the dissipation in a steady state, independently of the engine's book).
  double wall_power_w = 0;
  BedEnergyBalance energy;         ///< recorded stretch, load scale applied
  /// The mean power the wall puts in, from M(f): sum over the lines of -|a_k|^2 Im M_k / (2 w_k)
  /// (every line's amplitude |a_k| = level sqrt(2 / lines)); equals dissipated_power_w
  /// in a steady state when the response is all at the excited lines.
  double spectral_power_w = 0;
  double sample_rate_hz = 0, record_s = 0, warmup_s = 0, transient_s = 0;
  int period_samples = 0;
  double frequency_resolution_hz = 0;
  double centrifugal_field_m_per_s2 = 0;   ///< w^2 r at the cavity axis
  double cavity_axis_radius_m = 0;
  std::array<double, 3> direction_frame{}; ///< d in the gear-fixed axes
  long long particles = 0, n_full = 0;
  double dt_s = 0, rayleigh_time_s = 0, stiffness_scale = 1, load_scale = 1, coupling_interval_s = 0;
  long long dem_steps = 0;
  double wall_time_s = 0;
  std::vector<double> acceleration_m_per_s2, force_n;  ///< recorded stretch, per output sample
};

/// Checks the options against the case before anything runs: a damper, speed > 0, fill in
/// (0, 1] and a `fill` particle source when a fill is given, band inside (0, Nyquist of
/// output.sample_rate_hz) holding at least one line, level and duration > 0, periods >= 2.
/// Throws config::ConfigError naming the option (`--band`, `--fill`, ...) and the value.
void check_bed_response(const SimCase& c, const BedResponseOptions& o);

/// progress(simulated_s, total_s), from the calling thread.
using BedProgress = std::function<void(double, double)>;

BedResponsePoint run_bed_response(const SimCase& c, const BedResponseOptions& o, const BedProgress& progress = {});

}  // namespace pdrig::sim::bed
