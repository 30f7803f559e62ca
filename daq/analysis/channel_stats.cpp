#include "daq/analysis/channel_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pdrig::daq {
namespace {
constexpr std::size_t block_frames = 4096;
}

double vector_rms(std::span<const double> rms_per_axis) {
  double s = 0;
  for (double r : rms_per_axis) s += r * r;
  return std::sqrt(s);
}

ChannelStats::ChannelStats(std::size_t n_axes, Detrend detrend, double sample_rate_hz)
    : n_axes_(n_axes), detrend_(detrend), sample_rate_hz_(sample_rate_hz), axes_(n_axes) {
  if (n_axes == 0) throw std::invalid_argument("channel stats: n_axes = 0: must be >= 1");
  if (!(sample_rate_hz > 0) || !std::isfinite(sample_rate_hz))
    throw std::invalid_argument("channel stats: sample_rate_hz = " +
                                std::to_string(sample_rate_hz) + ": must be > 0 and finite");
  block_.resize(block_frames);
}

void ChannelStats::push(std::span<const float> data) {
  if (second_frames_ > 0)
    throw std::logic_error("channel stats: push() after push_second_pass() began");
  if (data.size() % n_axes_ != 0)
    throw std::invalid_argument("channel stats: pushed " + std::to_string(data.size()) +
                                " values: must be a multiple of n_axes = " +
                                std::to_string(n_axes_));
  const std::size_t total = data.size() / n_axes_;
  for (std::size_t f0 = 0; f0 < total; f0 += block_frames) {
    const std::size_t nb = std::min(block_frames, total - f0);
    const double nbd = static_cast<double>(nb);
    const double na = static_cast<double>(frames_);
    const double n = na + nbd;
    // Time index of the block's samples: frames_ + i, centre frames_ + (nb - 1)/2;
    // of the samples so far: (frames_ - 1)/2.
    const double tb_mean = na + 0.5 * (nbd - 1.0);
    const double ta_mean = 0.5 * (na - 1.0);
    for (std::size_t a = 0; a < n_axes_; ++a) {
      double sum = 0;
      double lo = std::numeric_limits<double>::infinity();
      double hi = -lo;
      for (std::size_t i = 0; i < nb; ++i) {
        const double x = data[(f0 + i) * n_axes_ + a];
        block_[i] = x;
        sum += x;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      const double mb = sum / nbd;
      double m2b = 0;
      double cb = 0;
      const double ic = 0.5 * (nbd - 1.0);
      for (std::size_t i = 0; i < nb; ++i) {
        const double d = block_[i] - mb;
        m2b += d * d;
        cb += d * (static_cast<double>(i) - ic);
      }
      Axis& s = axes_[a];
      // Neumaier: running sum of the block sums with its rounding error kept apart.
      const double t = s.sum + sum;
      s.sum_c += std::abs(s.sum) >= std::abs(sum) ? (s.sum - t) + sum : (sum - t) + s.sum;
      s.sum = t;
      if (frames_ == 0) {
        s.mean = mb;
        s.m2 = m2b;
        s.cxt = cb;
        s.min = lo;
        s.max = hi;
      } else {
        // Chan et al.: merge (na, mean_a, M2_a, C_a) with (nb, mean_b, M2_b, C_b).
        const double dx = mb - s.mean;
        const double dt = tb_mean - ta_mean;
        const double w = na * nbd / n;
        s.mean = (s.sum + s.sum_c) / n;
        s.m2 += m2b + dx * dx * w;
        s.cxt += cb + dx * dt * w;
        s.min = std::min(s.min, lo);
        s.max = std::max(s.max, hi);
      }
    }
    frames_ += nb;
  }
}

double ChannelStats::tt() const {
  const double n = static_cast<double>(frames_);
  return n * (n * n - 1.0) / 12.0;
}

double ChannelStats::line_slope(const Axis& a) const {
  const double t2 = tt();
  return t2 > 0 ? a.cxt / t2 : 0.0;
}

void ChannelStats::push_second_pass(std::span<const float> data) {
  if (detrend_ != Detrend::linear) return;  // peak already known from min/max
  require_data();
  if (data.size() % n_axes_ != 0)
    throw std::invalid_argument("channel stats: second pass pushed " +
                                std::to_string(data.size()) +
                                " values: must be a multiple of n_axes = " +
                                std::to_string(n_axes_));
  const std::size_t nf = data.size() / n_axes_;
  if (second_frames_ + nf > frames_)
    throw std::invalid_argument("channel stats: second pass got " +
                                std::to_string(second_frames_ + nf) + " frames: must be " +
                                std::to_string(frames_) + ", as in the first pass");
  const double t_mid = 0.5 * (static_cast<double>(frames_) - 1.0);
  for (std::size_t a = 0; a < n_axes_; ++a) {
    Axis& s = axes_[a];
    const double b = line_slope(s);
    double pk = s.second_peak;
    for (std::size_t i = 0; i < nf; ++i) {
      const double t = static_cast<double>(second_frames_ + i) - t_mid;
      const double r = static_cast<double>(data[i * n_axes_ + a]) - (s.mean + b * t);
      pk = std::max(pk, std::abs(r));
    }
    s.second_peak = pk;
  }
  second_frames_ += nf;
}

bool ChannelStats::needs_second_pass() const {
  return detrend_ == Detrend::linear && second_frames_ < frames_;
}
std::uint64_t ChannelStats::frames() const { return frames_; }
std::size_t ChannelStats::axes() const { return n_axes_; }
Detrend ChannelStats::detrend() const { return detrend_; }

void ChannelStats::require_data() const {
  if (frames_ == 0) throw std::logic_error("channel stats: no frames pushed");
}

double ChannelStats::mean(std::size_t axis) const {
  require_data();
  return axes_.at(axis).mean;
}

double ChannelStats::rms(std::size_t axis) const {
  require_data();
  const Axis& s = axes_.at(axis);
  const double n = static_cast<double>(frames_);
  switch (detrend_) {
    case Detrend::none: return std::sqrt(s.mean * s.mean + s.m2 / n);
    case Detrend::constant: return std::sqrt(s.m2 / n);
    case Detrend::linear: {
      const double t2 = tt();
      const double explained = t2 > 0 ? s.cxt * s.cxt / t2 : 0.0;
      return std::sqrt(std::max(0.0, s.m2 - explained) / n);
    }
  }
  return 0;
}

double ChannelStats::peak(std::size_t axis) const {
  require_data();
  const Axis& s = axes_.at(axis);
  switch (detrend_) {
    case Detrend::none: return std::max(std::abs(s.min), std::abs(s.max));
    case Detrend::constant: return std::max(s.max - s.mean, s.mean - s.min);
    case Detrend::linear:
      if (needs_second_pass())
        throw std::logic_error("channel stats: the peak of a linearly detrended run needs "
                               "push_second_pass() over all " +
                               std::to_string(frames_) + " frames (" +
                               std::to_string(second_frames_) + " pushed)");
      return s.second_peak;
  }
  return 0;
}

double ChannelStats::crest_factor(std::size_t axis) const {
  const double p = peak(axis);
  const double r = rms(axis);
  return r > 0 ? p / r : std::numeric_limits<double>::quiet_NaN();  // a zero signal has no crest factor
}

double ChannelStats::slope_per_s(std::size_t axis) const {
  require_data();
  if (detrend_ != Detrend::linear) return 0.0;
  return line_slope(axes_.at(axis)) * sample_rate_hz_;
}

AxisStats ChannelStats::axis(std::size_t axis) const {
  AxisStats a;
  a.mean = mean(axis);
  a.slope_per_s = slope_per_s(axis);
  a.rms = rms(axis);
  if (!needs_second_pass()) {
    a.peak = peak(axis);
    a.crest_factor = crest_factor(axis);
  } else {
    a.peak = a.crest_factor = std::numeric_limits<double>::quiet_NaN();
  }
  return a;
}

double ChannelStats::vector_rms() const {
  std::vector<double> r(n_axes_);
  for (std::size_t a = 0; a < n_axes_; ++a) r[a] = rms(a);
  return daq::vector_rms(r);
}

}  // namespace pdrig::daq
