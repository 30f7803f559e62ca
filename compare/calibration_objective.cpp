#include "compare/calibration_objective.hpp"

#include <algorithm>
#include <cmath>

#include "daq/analysis/window.hpp"

namespace pdrig::compare {

std::size_t axis_index(const daq::RunResult& r, const std::string& axis) {
  for (std::size_t a = 0; a < r.axes.size(); ++a)
    if (r.axes[a].axis == axis) return a;
  return r.axes.size();
}

bool objective_uses_axis(const ObjectiveOptions& o, const std::string& axis) {
  return o.axes.empty() || std::find(o.axes.begin(), o.axes.end(), axis) != o.axes.end();
}

CompareOptions objective_compare_options(const ObjectiveOptions& o) {
  CompareOptions co;
  co.band_low_hz = o.band_low_hz;
  co.band_high_hz = o.band_high_hz;
  co.mesh_harmonics = 0;
  co.exact_only = true;
  return co;
}

BandLevels band_levels(std::vector<double> v, const ObjectiveOptions& o) {
  BandLevels out;
  if (v.empty()) {
    out.floor = std::numeric_limits<double>::min();
    return out;
  }
  const double peak = *std::max_element(v.begin(), v.end());
  // The lowest decile of the band bins; bins that do not stand noise_margin_db above it
  // carry noise, not the rig's response.
  const std::size_t q = (v.size() - 1) / 10;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(q), v.end());
  out.noise_psd = v[q];
  const double noise = v[q] * std::pow(10.0, o.noise_margin_db / 10);
  out.floor = peak > 0 ? std::max(peak * std::pow(10.0, -o.dynamic_range_db / 10), std::min(noise, peak))
                       : std::numeric_limits<double>::min();
  return out;
}

double welch_variance_factor(const daq::Spectrum& s) {
  const std::size_t k = s.segments, n = s.nperseg, step = s.nperseg - s.noverlap;
  if (k == 0 || n == 0 || step == 0) return 1;
  if (s.average != daq::Average::mean) return 1.0 / static_cast<double>(k);
  const auto w = daq::make_window(s.window, n);
  double w2 = 0;
  for (double x : w) w2 += x * x;
  double sum = 0;
  for (std::size_t j = 1; j < k && j * step < n; ++j) {
    double c = 0;
    for (std::size_t i = 0; i + j * step < n; ++i) c += w[i] * w[i + j * step];
    const double rho = c / w2;
    sum += (1 - static_cast<double>(j) / static_cast<double>(k)) * rho * rho;
  }
  return (1 + 2 * sum) / static_cast<double>(k);
}


ObjectiveValue calibration_objective(const SessionAnalysis& measured, const SessionAnalysis& simulated,
                                     const ObjectiveOptions& o) {
  if (!(o.spectrum_weight >= 0) || !(o.rms_weight >= 0) || o.spectrum_weight + o.rms_weight <= 0)
    throw config::ConfigError("calibration weights (spectrum " + std::to_string(o.spectrum_weight) + ", rms " +
                              std::to_string(o.rms_weight) + "): expected >= 0, not both 0");
  if (std::isnan(o.noise_margin_db) || o.noise_margin_db == std::numeric_limits<double>::infinity())
    throw config::ConfigError("calibration noise_margin_db = " + std::to_string(o.noise_margin_db) +
                              ": expected a number of dB (-inf: no noise floor)");
  if (!(o.dynamic_range_db > 0))
    throw config::ConfigError("calibration dynamic_range_db = " + std::to_string(o.dynamic_range_db) + ": must be > 0");
  const Comparison cmp = compare_sessions(measured, simulated, objective_compare_options(o));
  if (cmp.pairs.empty())
    throw config::ConfigError("calibration: no simulated run of " + simulated.path.string() +
                              " has a measured run at the same speed and filling rate in " + measured.path.string());

  ObjectiveValue out;
  for (const RunPair& p : cmp.pairs) {
    const daq::RunResult& m = measured.runs[p.measured];
    const daq::RunResult& s = simulated.runs[p.simulated];
    const CommonGrid grid = common_grid(m.psd, s.psd);
    for (const AxisComparison& a : p.axes) {
      if (!objective_uses_axis(o, a.axis)) continue;
      const std::size_t am = axis_index(m, a.axis), as = axis_index(s, a.axis);
      const auto pm = resample_density(m.psd, am, grid);
      auto ps = resample_density(s.psd, as, grid);
      double rms_simulated = a.rms_simulated;
      if (!o.sensor_response.empty()) {
        // What the sensor would have recorded of the simulated response: its PSD through
        // |H|^2, and its mean square scaled as its whole spectrum is (Parseval).
        if (!o.sensor_response.has_axis(a.axis))
          throw config::ConfigError(o.sensor_response.source + ": no column for axis " + a.axis +
                                    " (the objective compares it)");
        for (std::size_t k = 0; k < ps.size(); ++k) ps[k] *= o.sensor_response.power_gain(a.axis, grid.frequency_hz[k]);
        double seen = 0, all = 0;
        for (std::size_t k = 0; k < s.psd.frequency_hz.size(); ++k) {
          all += s.psd.value[as][k];
          seen += s.psd.value[as][k] * o.sensor_response.power_gain(a.axis, s.psd.frequency_hz[k]);
        }
        if (all > 0) rms_simulated *= std::sqrt(seen / all);
      }
      std::vector<std::size_t> bins;
      for (std::size_t k = 0; k < grid.frequency_hz.size(); ++k) {
        const double f = grid.frequency_hz[k];
        if (f < p.band_low_hz || f > p.band_high_hz) continue;
        bins.push_back(k);
      }
      ObjectiveGroup g;
      g.measured_run = m.run.label;
      g.simulated_run = s.run.label;
      g.axis = a.axis;
      g.speed_rpm = m.run.speed_rpm;
      g.bins = bins.size();
      g.rms_measured = a.rms_measured;
      g.rms_simulated = rms_simulated;
      g.first_residual = out.residuals.size();
      std::vector<double> band;
      for (std::size_t k : bins) band.push_back(pm[k]);
      const BandLevels lv = band_levels(std::move(band), o);
      // The measurement is the response plus its noise (independent: the PSDs add), so the
      // simulated response is compared with it as P_s + N: the estimated noise PSD where
      // there is one, else the decile.
      const auto known = o.noise_psd.find({m.run.label, a.axis});
      const double added = !o.add_noise_floor ? 0.0 : known != o.noise_psd.end() ? known->second : lv.noise_psd;
      const double floor = lv.floor;
      const double scale = bins.empty() ? 0 : std::sqrt(o.spectrum_weight / static_cast<double>(bins.size()));
      double sum = 0;
      for (std::size_t k : bins) {
        const double d = 10 * std::log10(std::max(ps[k] + added, floor) / std::max(pm[k], floor));
        sum += d * d;
        out.residuals.push_back(scale * d);
      }
      g.log_spectral_distance_db = bins.empty() ? 0 : std::sqrt(sum / static_cast<double>(bins.size()));
      const double rms_floor = a.rms_measured * std::pow(10.0, -o.dynamic_range_db / 20);
      // The measured RMS holds the noise's power too (N over the one-sided spectrum, 0 to
      // Nyquist, for white noise), so the simulated RMS is compared as sqrt(rms_s^2 + N fs / 2).
      const double rms_sim = std::sqrt(rms_simulated * rms_simulated + added * m.psd.sample_rate_hz / 2);
      g.rms_level_difference_db =
          a.rms_measured > 0 ? 20 * std::log10(std::max(rms_sim, rms_floor) / a.rms_measured) : 0;
      out.residuals.push_back(std::sqrt(o.rms_weight) * g.rms_level_difference_db);
      out.groups.push_back(g);
    }
  }
  if (out.groups.empty())
    throw config::ConfigError("calibration: none of the requested axes is in both sessions' paired runs");
  double ss = 0;
  for (double r : out.residuals) ss += r * r;
  out.value = ss / static_cast<double>(out.groups.size());
  return out;
}

}  // namespace pdrig::compare
