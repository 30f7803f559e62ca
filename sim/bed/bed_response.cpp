#include "sim/bed/bed_response.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Dense>

#include "config/params.hpp"
#include "config/value_text.hpp"
#include "sim/bed/h1_estimate.hpp"
#include "sim/bed/multisine.hpp"
#include "sim/coupling/dem_damper.hpp"

namespace pdrig::sim::bed {

using config::ConfigError;
using config::value_text;
using dem::Vec3;

const char* direction_name(Direction d) {
  switch (d) {
    case Direction::radial: return "radial";
    case Direction::tangential: return "tangential";
    case Direction::axial: return "axial";
  }
  return "?";
}

std::optional<Direction> parse_direction(const std::string& t) {
  if (t == "radial") return Direction::radial;
  if (t == "tangential") return Direction::tangential;
  if (t == "axial") return Direction::axial;
  return std::nullopt;
}

namespace {

// Samples per multisine period: the recorded stretch split into P whole periods.
int period_samples(const SimCase& c, const BedResponseOptions& o) {
  return static_cast<int>(std::llround(o.duration_s * c.output.sample_rate_hz / o.periods));
}

// Frame speed of the damper gear [rpm] about +z (the driven gear turns the other way).
double frame_rpm(const SimCase& c, double driver_rpm) {
  return c.damper_gear == 2 ? -driver_rpm * static_cast<double>(c.driver_teeth) / c.driven_teeth : driver_rpm;
}

// The excitation direction in the gear-fixed axes, from the cavity axis (the mean of the
// wall mesh's vertices in x, y; the gear axis is z through the origin).
Vec3 direction_in_frame(const dem::Engine& e, Direction d, double& axis_radius_m) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : e.walls().vertices_m) c += v;
  c /= static_cast<double>(std::max<std::size_t>(1, e.walls().vertices_m.size()));
  c.z() = 0;
  axis_radius_m = c.norm();
  if (d == Direction::axial) return Vec3::UnitZ();
  if (!(axis_radius_m > 1e-9))
    throw ConfigError(std::string("--direction ") + direction_name(d) +
                      ": the cavity axis lies on the gear axis, so radial and tangential are undefined");
  const Vec3 r = c / axis_radius_m;
  return d == Direction::radial ? r : Vec3(-r.y(), r.x(), 0.0);
}

// Gravity [m/s^2] seen in the frame turned by angle th: R(-th) g.
Vec3 gravity_in_frame(const Vec3& g, double th) {
  const double cs = std::cos(th), sn = std::sin(th);
  return Vec3(cs * g.x() + sn * g.y(), -sn * g.x() + cs * g.y(), g.z());
}

// Positions by stable id, to sum m dx over a sample across re-sorts and the periodic axis.
struct PositionTrack {
  std::vector<Vec3> by_id;
  void take(const dem::Engine& e) {
    by_id.resize(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) by_id[e.id(i)] = e.position(i);
  }
  // sum m (x_now - x_then), updating the track.
  Vec3 mass_displacement(const dem::Engine& e) {
    const auto& op = e.options();
    const double period = op.periodic_z ? op.z_hi_m - op.z_lo_m : 0.0;
    Vec3 s = Vec3::Zero();
    for (std::size_t i = 0; i < e.size(); ++i) {
      Vec3& then = by_id[e.id(i)];
      Vec3 dx = e.position(i) - then;
      if (period > 0) dx.z() -= period * std::round(dx.z() / period);
      s += e.mass_kg(i) * dx;
      then = e.position(i);
    }
    return s;
  }
};

// The force's slow part, removed before the H1 estimate: its mean and linear trend (the bed
// still compacting) and the lines at whole multiples of the revolution frequency below the
// band (gravity turning in the frame, 1/rev, and what it stirs at 2/rev, 3/rev). Those are
// not on the multisine's lines, so with whole periods and no window they would leak into
// every line. A least-squares fit (Eigen QR) of the slow terms together with a cosine and a
// sine at every excited line (the slow terms are not orthogonal to those over the record, so
// fitting them alone would take part of the response with them); only the slow terms'
// share is subtracted.
std::vector<double> without_slow_part(const std::vector<double>& f, double fs, double f_rev_hz, double below_hz,
                                      const std::vector<double>& line_hz) {
  const Eigen::Index n = static_cast<Eigen::Index>(f.size());
  std::vector<double> slow;
  for (int k = 1; k * f_rev_hz < below_hz && k <= 8; ++k) slow.push_back(k * f_rev_hz);
  const Eigen::Index ns = 2 + 2 * static_cast<Eigen::Index>(slow.size());
  Eigen::MatrixXd basis(n, ns + 2 * static_cast<Eigen::Index>(line_hz.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    basis(i, 0) = 1.0;
    basis(i, 1) = t;
    auto put = [&](Eigen::Index col, double hz) {
      basis(i, col) = std::cos(2 * std::numbers::pi * hz * t);
      basis(i, col + 1) = std::sin(2 * std::numbers::pi * hz * t);
    };
    for (std::size_t q = 0; q < slow.size(); ++q) put(2 + 2 * q, slow[q]);
    for (std::size_t q = 0; q < line_hz.size(); ++q) put(ns + 2 * q, line_hz[q]);
  }
  const Eigen::Map<const Eigen::VectorXd> y(f.data(), n);
  const Eigen::VectorXd coef = basis.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd rest = y - basis.leftCols(ns) * coef.head(ns);
  return {rest.data(), rest.data() + n};
}

double centrifugal_potential_j(const dem::Engine& e, double w) {
  double s = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Vec3& x = e.position(i);
    s += e.mass_kg(i) * (x.x() * x.x() + x.y() * x.y());
  }
  return -0.5 * w * w * s;
}

}  // namespace

void check_bed_response(const SimCase& c, const BedResponseOptions& o) {
  if (!c.damper) throw ConfigError(c.file + ": the case has no damper: nothing to excite (bed-response needs \"damper\")");
  if (!(o.speed_rpm > 0 && o.speed_rpm < 1e5))
    throw ConfigError("--speed-rpm " + value_text(o.speed_rpm) + ": must be in (0, 1e5) rpm");
  if (o.filling_rate) {
    const auto& p = (*c.damper)["particles"];
    const std::string source = p.is_object() ? p.value("source", "") : "";
    if (source != "fill")
      throw ConfigError("--fill " + value_text(*o.filling_rate) + ": the case's damper.particles.source is \"" + source +
                        "\", not \"fill\": a filling rate needs a fill (omit --fill to use the particles as given)");
    if (!(*o.filling_rate > 0 && *o.filling_rate <= 1))
      throw ConfigError("--fill " + value_text(*o.filling_rate) + ": must be in (0, 1] (a fraction; 88% = 0.88)");
  }
  const double nyquist = 0.5 * c.output.sample_rate_hz;
  if (!(o.band_lo_hz > 0 && o.band_hi_hz > o.band_lo_hz && o.band_hi_hz < nyquist))
    throw ConfigError("--band " + value_text(o.band_lo_hz) + ":" + value_text(o.band_hi_hz) +
                      ": must be LO:HI with 0 < LO < HI < " + value_text(nyquist) +
                      " Hz (the Nyquist frequency of output.sample_rate_hz = " + value_text(c.output.sample_rate_hz) + " Hz)");
  if (!(o.level_m_per_s2 > 0 && std::isfinite(o.level_m_per_s2)))
    throw ConfigError("--level-m-s2 " + value_text(o.level_m_per_s2) + ": must be > 0 (RMS wall acceleration, m/s^2)");
  if (!(o.duration_s > 0 && std::isfinite(o.duration_s)))
    throw ConfigError("--duration-s " + value_text(o.duration_s) + ": must be > 0 s");
  if (o.periods < 2) throw ConfigError("--periods " + std::to_string(o.periods) + ": must be >= 2 (the coherence needs averages)");
  if (o.record_step_divisor < 1 || o.record_step_divisor > 64)
    throw ConfigError("--record-step-divisor " + std::to_string(o.record_step_divisor) + ": must be in [1, 64]");
  const int n = period_samples(c, o);
  if (n < 4)
    throw ConfigError("--duration-s " + value_text(o.duration_s) + ": " + std::to_string(o.periods) +
                      " periods of it hold fewer than 4 samples at " + value_text(c.output.sample_rate_hz) + " Hz");
  const double df = c.output.sample_rate_hz / n;
  if (std::floor(o.band_hi_hz / df) < std::ceil(o.band_lo_hz / df))
    throw ConfigError("--band " + value_text(o.band_lo_hz) + ":" + value_text(o.band_hi_hz) +
                      " Hz holds no frequency line: the resolution is " + value_text(df) +
                      " Hz (periods / --duration-s); widen the band or lengthen the record");
}

BedResponsePoint run_bed_response(const SimCase& c, const BedResponseOptions& o, const BedProgress& progress) {
  check_bed_response(c, o);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const auto wall0 = std::chrono::steady_clock::now();
  const double fs = c.output.sample_rate_hz;
  const double rpm = frame_rpm(c, o.speed_rpm);
  const double w = rpm * 2.0 * std::numbers::pi / 60.0;
  auto setup = coupling::make_dem_damper(*c.damper, c.file, c.base_dir, rpm, o.filling_rate, 1.0 / fs,
                                         c.dem_steps_per_interval, c.cavity_length_m);
  coupling::DemDamper& damper = *setup.damper;
  dem::Engine& eng = damper.engine();
  const double scale = setup.load_scale;

  BedResponsePoint r;
  r.options = o;
  const Vec3 d = direction_in_frame(eng, o.direction, r.cavity_axis_radius_m);
  r.direction_frame = {d.x(), d.y(), d.z()};
  const int n = period_samples(c, o);
  const Multisine ms = make_multisine(fs, n, o.band_lo_hz, o.band_hi_hz, o.level_m_per_s2, o.seed);
  const long long warm = std::llround(c.output.warmup_revolutions * 60.0 / o.speed_rpm * fs);
  const long long start = warm + n;                 // first recorded sample
  const long long total = start + static_cast<long long>(n) * o.periods;
  const long long per_sample = std::max(1LL, std::llround(1.0 / fs / setup.coupling_interval_s));
  const Vec3 g = eng.options().gravity_m_per_s2;

  double bed_mass = 0;
  for (std::size_t i = 0; i < eng.size(); ++i) bed_mass += eng.mass_kg(i);
  // A glued bed's rest positions (frozen): the wall force holding particle i at rest is
  // -m_i (g_frame - a d + w^2 rho_i); only its mass-weighted sums enter.
  Vec3 mass_moment = Vec3::Zero();

  PositionTrack track;
  dem::Energies e0;
  double uc0 = 0, engine_res0 = 0;
  r.acceleration_m_per_s2.reserve(total - start);
  r.force_n.reserve(total - start);
  for (long long k = 0; k < total; ++k) {
    const double a = k >= warm ? ms.period[(k - warm) % n] : 0.0;
    const double t_k = static_cast<double>(k) / fs;
    if (k == start && o.record_step_divisor > 1) eng.set_time_step(setup.dt_s / o.record_step_divisor);
    if (k == start && !o.frozen) {
      eng.prepare();
      e0 = eng.energies();
      uc0 = centrifugal_potential_j(eng, w);
      engine_res0 = eng.energy_balance_residual_j();
      track.take(eng);
    }
    if (o.frozen && k == warm) {
      for (std::size_t i = 0; i < eng.size(); ++i) mass_moment += eng.mass_kg(i) * eng.position(i);
    }
    double force_along = 0;  // wall on bed, along d, one slice (unscaled)
    if (o.frozen && k >= warm) {
      const Vec3 gf = gravity_in_frame(g, w * (t_k + 0.5 / fs));
      const Vec3 held = -(bed_mass * (gf - a * d) + w * w * Vec3(mass_moment.x(), mass_moment.y(), 0.0));
      force_along = held.dot(d);
    } else {
      Vec3 on_walls = Vec3::Zero();
      for (long long j = 0; j < per_sample; ++j) {
        coupling::GearMotion s, e;
        s.t_s = eng.time_s();
        e.t_s = s.t_s + setup.coupling_interval_s;
        s.angle_rad = w * s.t_s;
        e.angle_rad = w * e.t_s;
        s.speed_rad_per_s = e.speed_rad_per_s = w;
        s.wall_elastic_acceleration_m_per_s2 = e.wall_elastic_acceleration_m_per_s2 = a * d;
        damper.advance(s, e);
        on_walls += damper.mean_force_frame_n();
      }
      force_along = -(on_walls / static_cast<double>(per_sample)).dot(d);
      if (k >= start) {
        const Vec3 mdx = track.mass_displacement(eng);
        r.energy.wall_work_j += -a * d.dot(mdx);
        r.energy.gravity_work_j += gravity_in_frame(g, w * (t_k + 0.5 / fs)).dot(mdx);
      }
    }
    if (k >= start) {
      r.acceleration_m_per_s2.push_back(a);
      r.force_n.push_back(scale * force_along);
    }
    if (progress) progress(static_cast<double>(k + 1) / fs, static_cast<double>(total) / fs);
  }

  if (!o.frozen) {
    const dem::Energies e1 = eng.energies();
    auto& en = r.energy;
    en.wall_work_j *= scale;
    en.gravity_work_j *= scale;
    en.euler_work_j = 0;  // constant speed
    en.dissipated_j = scale * (e1.dissipated_total_j() - e0.dissipated_total_j());
    en.dissipated_normal_j = scale * (e1.dissipated_normal_j - e0.dissipated_normal_j);
    en.dissipated_friction_j = scale * (e1.dissipated_friction_j - e0.dissipated_friction_j);
    en.dissipated_rolling_j = scale * (e1.dissipated_rolling_j - e0.dissipated_rolling_j);
    en.kinetic_change_j = scale * (e1.kinetic_translational_j + e1.kinetic_rotational_j - e0.kinetic_translational_j -
                                   e0.kinetic_rotational_j);
    en.elastic_change_j = scale * (e1.elastic_j - e0.elastic_j);
    en.centrifugal_potential_change_j = scale * (centrifugal_potential_j(eng, w) - uc0);
    en.residual_j = en.wall_work_j + en.gravity_work_j + en.euler_work_j -
                    (en.dissipated_j + en.kinetic_change_j + en.elastic_change_j + en.centrifugal_potential_change_j);
    en.engine_residual_j = scale * (eng.energy_balance_residual_j() - engine_res0);
  }

  const double f_rev = std::abs(rpm) / 60.0;
  const double lowest_line = ms.bins.front() * fs / n;
  std::vector<double> line_hz;
  for (int k : ms.bins) line_hz.push_back(k * fs / n);
  const FrequencyResponse h = h1_over_periods(
      r.acceleration_m_per_s2, without_slow_part(r.force_n, fs, f_rev, lowest_line - 0.5 * fs / n, line_hz), n, ms.bins,
      fs);
  r.frequency_hz = h.frequency_hz;
  for (const auto& m : h.h) {
    r.effective_mass_real_kg.push_back(m.real());
    r.effective_mass_imag_kg.push_back(m.imag());
  }
  r.coherence = h.coherence;
  const double line_amplitude_sq = 2.0 * o.level_m_per_s2 * o.level_m_per_s2 / static_cast<double>(ms.bins.size());
  for (std::size_t b = 0; b < h.h.size(); ++b)
    r.spectral_power_w -= 0.5 * line_amplitude_sq * h.h[b].imag() / (2.0 * std::numbers::pi * h.frequency_hz[b]);
  r.bed_mass_kg = scale * bed_mass;
  r.sample_rate_hz = fs;
  r.period_samples = n;
  r.frequency_resolution_hz = fs / n;
  r.record_s = static_cast<double>(total - start) / fs;
  r.warmup_s = static_cast<double>(warm) / fs;
  r.transient_s = static_cast<double>(n) / fs;
  r.dissipated_power_w = r.energy.dissipated_j / r.record_s;
  r.wall_power_w = r.energy.wall_work_j / r.record_s;
  r.centrifugal_field_m_per_s2 = w * w * r.cavity_axis_radius_m;
  r.particles = setup.particles;
  r.n_full = setup.n_full;
  r.dt_s = setup.dt_s / o.record_step_divisor;  // the record's
  r.rayleigh_time_s = setup.rayleigh_time_s;
  r.stiffness_scale = setup.stiffness_scale;
  r.load_scale = scale;
  r.coupling_interval_s = setup.coupling_interval_s;
  r.dem_steps = std::llround(static_cast<double>(start) / fs / setup.dt_s) +
                std::llround(static_cast<double>(total - start) / fs / r.dt_s);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace pdrig::sim::bed
