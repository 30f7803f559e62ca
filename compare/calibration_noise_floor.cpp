#include "compare/calibration_noise_floor.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/random/gamma_distribution.hpp>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/normal_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "daq/session_input.hpp"

namespace pdrig::compare {

namespace {

/// Frames [first, first + count) of a run held in memory.
class SliceSource final : public daq::SampleSource {
 public:
  SliceSource(std::shared_ptr<const std::vector<float>> data, daq::SourceInfo info, std::size_t first,
              std::size_t count)
      : data_(std::move(data)), info_(std::move(info)), next_(first), end_(first + count) {
    info_.frame_count = count;
  }
  const daq::SourceInfo& info() const override { return info_; }
  std::size_t read(std::span<float> out) override {
    const std::size_t a = info_.axes.size();
    const std::size_t n = std::min(out.size() / a, end_ - next_);
    std::copy_n(data_->begin() + static_cast<std::ptrdiff_t>(next_ * a), n * a, out.begin());
    next_ += n;
    return n;
  }

 private:
  std::shared_ptr<const std::vector<float>> data_;
  daq::SourceInfo info_;
  std::size_t next_, end_;
};

}  // namespace

double objective_dof(const ObjectiveValue& v, std::size_t first, std::size_t last) {
  if (last == 0 || last > v.groups.size()) last = v.groups.size();
  double m = 0, num = 0, den = 0, fourth = 0;
  for (std::size_t g = first; g < last; ++g) {
    const std::size_t a = v.groups[g].first_residual;
    const std::size_t b = g + 1 < v.groups.size() ? v.groups[g + 1].first_residual : v.residuals.size();
    for (std::size_t i = a; i < b; ++i) {
      const double r2 = v.residuals[i] * v.residuals[i];
      if (v.residuals[i] != 0) m += 1;
      den += r2;
      fourth += r2 * r2;
      if (i + 1 < b) num += v.residuals[i] * v.residuals[i + 1];
    }
  }
  const double rho = den > 0 ? std::clamp(num / den, 0.0, 0.95) : 0.0;
  // Satterthwaite: a sum of squares of residuals of unequal variance (the RMS term of a
  // group can outweigh its bins) has 3 (sum r^2)^2 / sum r^4 degrees of freedom (the 3: r^4
  // estimates 3 sigma^4 for a Gaussian residual), at most the informative count.
  const double satterthwaite = fourth > 0 ? std::min(m, 3 * den * den / fourth) : m;
  return std::max(1.0, satterthwaite * (1 - rho) / (1 + rho));
}

double f_quantile_99(double d1, double d2) {
  const boost::math::fisher_f_distribution<double> f(std::max(1.0, d1), std::max(1.0, d2));
  return boost::math::quantile(f, 0.99);
}

NoiseFloorVerdict noise_floor_verdict(const ObjectiveValue& fit, const NoiseFloor& floor, const ObjectiveOptions& o) {
  NoiseFloorVerdict v;
  v.dof_fit = objective_dof(fit);
  v.ratio = floor.value > 0 ? fit.value / floor.value : std::numeric_limits<double>::infinity();
  v.threshold = f_quantile_99(v.dof_fit, floor.dof);
  v.reaches = v.ratio <= v.threshold;
  for (std::size_t g = 0; g < fit.groups.size(); ++g) {
    const ObjectiveGroup& a = fit.groups[g];
    const double f = o.spectrum_weight * a.log_spectral_distance_db * a.log_spectral_distance_db +
                     o.rms_weight * a.rms_level_difference_db * a.rms_level_difference_db;
    const NoiseFloorGroup* found = floor.group(a.measured_run, a.axis);
    if (!found) continue;
    const NoiseFloorGroup& b = *found;
    if (f > b.floor * f_quantile_99(objective_dof(fit, g, g + 1), b.dof))
      v.excess.push_back({a.measured_run, a.axis, a.speed_rpm, f, b.floor});
  }
  std::stable_sort(v.excess.begin(), v.excess.end(),
                   [](const auto& x, const auto& y) { return x.objective - x.floor > y.objective - y.floor; });
  return v;
}

namespace {

/// Trimming of the noise estimate below: squared differences beyond c = 16 times their
/// expected value (4 standard deviations of a Gaussian difference) are left out, and the
/// mean of the rest corrected by the truncated mean of chi2_1, E[X | X < c] =
/// P(chi2_3 < c) / P(chi2_1 < c) (x f_1(x) = f_3(x) for the chi-square densities).
struct Trim {
  double c = 16, mean = 0;
  Trim() {
    const boost::math::chi_squared_distribution<double> one(1), three(3);
    mean = boost::math::cdf(three, c) / boost::math::cdf(one, c);
  }
};

/// White noise PSD from two independent segments A and B of the record: with P_A, P_B their
/// Welch estimates,
/// P_A - P_B is a difference of noise realisations (the deterministic response cancels
/// where the record is stationary); per bin its variance is (v_A + v_B)(2 P_r N + N^2), P_r
/// the response's PSD (response_psd), so
///   q_k = (P_A,k - P_B,k)^2 / ((v_A + v_B)(2 P_r,k + N))
/// has mean N. N solves mean_{q_k < c N} q_k = N E[X | X < c] (Trim) by fixed-point
/// iteration from the lowest decile: the trimmed mean, so that bins where the record is
/// not stationary (a start-up transient in one half) do not count.
/// The response's PSD in a bin of whole-record PSD p, given the noise PSD n: p - n where p
/// stands 2 standard deviations of a Welch estimate of noise alone (n sqrt(v), v the whole
/// record's variance factor) above n, else 0 (a bin of noise alone: P - N would be
/// positive half the time, a spurious response that lifts the replicas' lowest decile).
double response_psd(double p, double n, double v_whole) {
  return p > n * (1 + 2 * std::sqrt(v_whole)) ? p - n : 0.0;
}

/// The bins N is estimated from: where the response is weakest, the bins whose PSD in the
/// record's first half lies below 3 times the mean of its 16 lowest bins (at least those
/// 16). The first half holds noise independent of the quarters' (disjoint samples), so
/// choosing bins by it does not select small differences P_A - P_B. Where the response
/// is strong and the record not stationary (a mode still decaying, beating lines, contact
/// loss), P_A - P_B holds the response's own change, which the trimming leaves in where
/// it is a few times N: over all the band's bins it raised N 6.7 times above the true noise
/// PSD (twin bench, 3 parameters, 1200 N m, set 13, 600 rpm x: the truth itself then scored
/// 3.4 times the floor). The level is anchored on the weakest bins' PSD, not on N: N is
/// estimated from differences, which a non-stationary response inflates, and a choice in
/// units of N fed back on itself (12 to 117 times at 600 N m, set 10). On a band of noise
/// alone the 16 lowest of K-segment means lie below N and 3 times their mean keeps most bins
/// (each bin left out costs the estimate a degree of freedom, which the floor pays: a fixed
/// quarter of the bins lifted the mean floor to 1.6 times a perfect model's mean score).
std::vector<char> weak_bins(const std::vector<double>& first_half) {
  constexpr std::size_t least = 16;
  constexpr double above = 3;
  std::vector<std::size_t> order(first_half.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return first_half[a] < first_half[b]; });
  const std::size_t base = std::min(least, order.size());
  double level = 0;
  for (std::size_t k = 0; k < base; ++k) level += first_half[order[k]] / static_cast<double>(base);
  std::vector<char> use(first_half.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) use[order[k]] = k < base || first_half[order[k]] < above * level;
  return use;
}

struct NoiseEstimate {
  double psd = 0;
  std::vector<char> used;  ///< the bins it rests on
};

/// The trimmed-mean estimate of N (above) over the bins `use`, by fixed-point iteration from n.
double trimmed_noise(const std::vector<double>& p, const std::vector<double>& pa, const std::vector<double>& pb,
                     const std::vector<char>& use, double v_ab, double v_whole, double n, const Trim& trim) {
  for (int it = 0; it < 200; ++it) {
    double sum = 0, kept = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) {
      if (!use[k]) continue;
      const double d = pa[k] - pb[k];
      const double q = d * d / (v_ab * (2 * response_psd(p[k], n, v_whole) + n));
      if (q < trim.c * n) {
        sum += q;
        kept += 1;
      }
    }
    if (kept == 0) return n;
    const double next = sum / kept / trim.mean;
    if (!(next > 0)) return n;
    const bool done = std::abs(next - n) <= 1e-10 * n;
    n = next;
    if (done) break;
  }
  return n;
}

/// N over the bins where the response is weakest (weak_bins), from the lowest decile.
NoiseEstimate noise_from_segments(const std::vector<double>& p, const std::vector<double>& pa,
                                  const std::vector<double>& pb, const std::vector<double>& first_half, double v_ab,
                                  double v_whole, double decile, const Trim& trim) {
  const double start = decile > 0 ? decile : std::numeric_limits<double>::min();
  std::vector<char> use = weak_bins(first_half);
  return {trimmed_noise(p, pa, pb, use, v_ab, v_whole, start, trim), use};
}

}  // namespace

NoiseFloor measurement_noise_floor(const SessionAnalysis& measured, const config::AnalysisConfig& cfg,
                                   const ObjectiveOptions& o) {
  const daq::SessionInput input = daq::open_session_input(measured.path, daq::ImportOptions{}, daq::RunDefaults{});
  SessionAnalysis part[3] = {measured, measured, measured};  // quarters A, B and the first half
  for (auto& x : part) x.runs.clear();
  for (const daq::RunResult& r : measured.runs) {
    std::size_t i = 0;
    while (i < input.info.runs.size() &&
           !(input.info.runs[i].label == r.run.label && input.info.runs[i].sensor_id == r.run.sensor_id))
      ++i;
    const std::string what = measured.path.string() + ": run " + r.run.label;
    if (i == input.info.runs.size()) throw config::ConfigError(what + ": not found again for its noise floor");
    auto src = input.open_run(i);
    const daq::SourceInfo info = src->info();
    auto data = std::make_shared<std::vector<float>>();
    std::vector<float> buf(4096 * info.axes.size());
    for (std::size_t got; (got = src->read(buf)) > 0;)
      data->insert(data->end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(got * info.axes.size()));
    // The record's second half, in two quarters: a start-up transient at the record's start
    // (a measurement begun before the rig settled, a simulation's warm-up) enters neither, so
    // their difference is the noise's.
    const std::size_t frames = data->size() / info.axes.size(), half_start = frames / 2,
                      third_quarter = (frames - half_start) / 2;
    config::AnalysisConfig c = cfg;
    c.welch.nperseg = r.psd.nperseg;  // the whole run's grid
    const std::size_t first[3] = {half_start, half_start + third_quarter, 0},
                      count[3] = {third_quarter, frames - half_start - third_quarter, half_start};
    for (int h = 0; h < 3; ++h) {
      daq::SessionInput one;
      one.origin = input.origin;
      one.info = input.info;
      one.info.runs.clear();
      daq::RunInfo ri = input.info.runs[i];
      ri.first_sample += static_cast<std::int64_t>(first[h]);
      ri.sample_count = static_cast<std::int64_t>(count[h]);
      one.add_run(ri, [data, info, f = first[h], n = count[h]] { return std::make_unique<SliceSource>(data, info, f, n); });
      try {
        part[h].runs.push_back(daq::analyze_run(one, 0, c));
      } catch (const daq::ShortRunError& e) {
        throw config::ConfigError(what + ": too short to split its second half into two quarters for the objective's noise floor (" +
                                  e.what() + ")");
      }
    }
  }
  // The same pairs, axes and band as the objective (the measurement against itself).
  const Comparison cmp = compare_sessions(measured, measured, objective_compare_options(o));
  const Trim trim;
  NoiseFloor nf;
  for (const RunPair& p : cmp.pairs) {
    const daq::RunResult& m = measured.runs[p.measured];
    const daq::RunResult& ha = part[0].runs.at(p.measured);
    const daq::RunResult& hb = part[1].runs.at(p.measured);
    const CommonGrid grid = common_grid(m.psd, m.psd);
    const double v_whole = welch_variance_factor(m.psd);
    const double v_ab = welch_variance_factor(ha.psd) + welch_variance_factor(hb.psd);
    const double k_eff = 1 / v_whole;  // effective independent segments of the whole record
    for (const AxisComparison& a : p.axes) {
      if (!objective_uses_axis(o, a.axis)) continue;
      const std::size_t am = axis_index(m, a.axis);
      const auto pm = resample_density(m.psd, am, grid);
      const auto pa = resample_density(ha.psd, axis_index(ha, a.axis), grid);
      const auto pb = resample_density(hb.psd, axis_index(hb, a.axis), grid);
      const daq::RunResult& h1 = part[2].runs.at(p.measured);
      const auto pf = resample_density(h1.psd, axis_index(h1, a.axis), grid);
      std::vector<double> p_band, pa_band, pb_band, pf_band;
      for (std::size_t k = 0; k < grid.frequency_hz.size(); ++k) {
        const double f = grid.frequency_hz[k];
        if (f < p.band_low_hz || f > p.band_high_hz) continue;
        p_band.push_back(pm[k]);
        pa_band.push_back(pa[k]);
        pb_band.push_back(pb[k]);
        pf_band.push_back(pf[k]);
      }
      NoiseFloorGroup out;
      out.measured_run = m.run.label;
      out.axis = a.axis;
      out.speed_rpm = m.run.speed_rpm;
      const BandLevels lv = band_levels(p_band, o);
      out.decile_psd = lv.noise_psd;
      const NoiseEstimate est = noise_from_segments(p_band, pa_band, pb_band, pf_band, v_ab, v_whole, lv.noise_psd, trim);
      const double n = est.psd;
      out.noise_psd = n;
      std::vector<double> resp_n(p_band.size());
      for (std::size_t k = 0; k < p_band.size(); ++k) resp_n[k] = response_psd(p_band[k], n, v_whole);
      // The degrees of freedom of N's estimate and of the floor: N's estimate is a mean of
      // the band's q_k / N ~ chi2_1 (relative variance 2 / n_eff), so the floor's relative
      // variance is e^2 2 / n_eff and dof = 2 / that = n_eff / e^2 (at most n_eff: the
      // replicas' model is not exact either),
      // n_eff = n (1 - rho) / (1 + rho) the bins made effectively independent (rho the lag-1
      // autocorrelation of q_k: neighbouring bins share window leakage).
      std::vector<double> q;  // over the bins the estimate rests on
      for (std::size_t k = 0; k < p_band.size(); ++k) {
        if (!est.used[k]) continue;
        const double d = pa_band[k] - pb_band[k];
        q.push_back(d * d / (v_ab * (2 * resp_n[k] + n)));
      }
      double mean = 0;
      for (double x : q) mean += x;
      mean /= std::max<double>(1.0, static_cast<double>(q.size()));
      double num = 0, den = 0;
      for (std::size_t k = 0; k < q.size(); ++k) {
        den += (q[k] - mean) * (q[k] - mean);
        if (k + 1 < q.size()) num += (q[k] - mean) * (q[k + 1] - mean);
      }
      const double rho = den > 0 ? std::clamp(num / den, 0.0, 0.95) : 0.0;
      out.noise_dof = std::max(1.0, static_cast<double>(q.size()) * (1 - rho) / (1 + rho));
      // A perfect model's objective, by simulation of what the noise does to the Welch
      // estimate: the response's PSD P_r (response_psd), replicas P* = (N / (2 K)) X with
      // X non-central chi-square (2 K degrees of freedom, non-centrality 2 K P_r / N), K =
      // 1 / v(K_whole) the whole record's effective segments (a line of power P_r plus
      // complex Gaussian noise of power N per segment, averaged over K segments); each
      // replica scored as the objective scores a simulation P_r against a measurement
      // P* (its own decile N* and floor; the added noise the objective's: a draw of the
      // estimate of N, or N* with the decile noise model), and the RMS term with the mean
      // square ms* = ms_r + s2 + sqrt((4 ms_r s2 + 2 s2^2) / frames) z (s2 = N fs / 2 the
      // noise's power, ms_r = max(rms_m^2 - s2, 0)). The mean over the replicas is the floor.
      const std::uint64_t seed = 0x9e3779b97f4a7c15ULL ^ (nf.groups.size() + 1);
      const double estimate_sd = std::sqrt(2 / out.noise_dof);
      auto replicas_mean = [&](double noise) {
        boost::random::mt19937_64 rng(seed);  // the same draws at every N (common random numbers)
        boost::random::normal_distribution<double> z;
        boost::random::gamma_distribution<double> central(std::max(k_eff - 0.5, 1e-6), 2.0);  // chi2(2K - 1)
        const double s2 = noise * m.psd.sample_rate_hz / 2;
        const double ms_r = std::max(a.rms_measured * a.rms_measured - s2, 0.0);
        const double ms_sd =
            std::sqrt((4 * ms_r * s2 + 2 * s2 * s2) / static_cast<double>(std::max<std::int64_t>(m.frames, 1)));
        constexpr int replicas = 64;
        std::vector<double> star(p_band.size()), resp(p_band.size());
        for (std::size_t k = 0; k < p_band.size(); ++k) resp[k] = response_psd(p_band[k], noise, v_whole);
        double sum = 0;
        for (int rep = 0; rep < replicas; ++rep) {
          for (std::size_t k = 0; k < p_band.size(); ++k) {
            const double shift = z(rng) + std::sqrt(2 * k_eff * resp[k] / noise);
            star[k] = noise / (2 * k_eff) * (central(rng) + shift * shift);
          }
          const BandLevels ls = band_levels(star, o);
          // The objective's noise model: with the estimated one, `pdrig calibrate` adds an
          // estimate of N, n, whatever the replica's own noise; the estimate has a relative
          // standard deviation sqrt(2 / n_eff), and its error costs the RMS term (a perfect
          // model pays it too), so each replica adds a draw of it. Else the replica's decile.
          const double drawn = n * std::max(0.0, 1 + estimate_sd * z(rng));
          const double added = !o.add_noise_floor ? 0.0 : o.estimated_noise ? drawn : ls.noise_psd;
          double spec = 0;
          for (std::size_t k = 0; k < p_band.size(); ++k) {
            const double d = 10 * std::log10(std::max(resp[k] + added, ls.floor) / std::max(star[k], ls.floor));
            spec += d * d;
          }
          if (!p_band.empty()) spec /= static_cast<double>(p_band.size());
          const double rms_star = std::sqrt(std::max(ms_r + s2 + ms_sd * z(rng), std::numeric_limits<double>::min()));
          const double rms_sim = std::sqrt(ms_r + added * m.psd.sample_rate_hz / 2);
          const double level =
              20 * std::log10(std::max(rms_sim, rms_star * std::pow(10.0, -o.dynamic_range_db / 20)) / rms_star);
          sum += o.spectrum_weight * spec + o.rms_weight * level * level;
        }
        return sum / replicas;
      };
      out.floor = replicas_mean(n);
      // How the floor scales with N: its elasticity e = d ln floor / d ln N (the scatter
      // goes as N, the noise model's bias as (N_added - N)^2), by the replicas at 1.1 N
      // (with the estimated noise model, the objective still adds the estimate: an error
      // of the estimate shows as that bias).
      const double elasticity = out.floor > 0 ? std::log(replicas_mean(1.1 * n) / out.floor) / std::log(1.1) : 1.0;
      out.dof = out.noise_dof / std::max(1.0, elasticity * elasticity);
      nf.value += out.floor;
      nf.dof += out.dof;
      nf.groups.push_back(out);
    }
  }
  if (!nf.groups.empty()) nf.value /= static_cast<double>(nf.groups.size());
  return nf;
}

ObjectiveOptions with_estimated_noise(ObjectiveOptions o, const NoiseFloor& floor) {
  if (!o.estimated_noise || !o.add_noise_floor) return o;
  for (const NoiseFloorGroup& g : floor.groups) o.noise_psd[{g.measured_run, g.axis}] = g.noise_psd;
  return o;
}

}  // namespace pdrig::compare
