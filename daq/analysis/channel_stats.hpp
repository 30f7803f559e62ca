#pragma once
// Whole-run time-domain statistics per axis, streamed: mean, RMS after removing the
// run's trend (none | constant = the mean | linear = least-squares line against the
// sample index), peak |x - trend|, crest factor = peak / RMS, and the vector RMS
// sqrt(sum_axes rms^2). Units: those of the samples (crest factor dimensionless).
// Numerics: each pushed block (<= 4096 frames) is reduced in two passes (block mean,
// then centred sums), blocks are merged with the pairwise update of Chan, Golub and
// LeVeque (1979), and the mean comes from a compensated (Neumaier) sum of block sums,
// so a 0.9 V offset with 1e-4 V fluctuations over 1e8 samples loses no digits to
// cancellation (RMS to ~1e-12, mean to ~1e-16 relative). Memory: O(n_axes).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "daq/analysis/detrend.hpp"

namespace pdrig::daq {

struct AxisStats {
  double mean = 0;          ///< of the raw samples
  double slope_per_s = 0;   ///< of the removed line (linear detrend), per second; else 0
  double rms = 0;           ///< after detrend
  double peak = 0;          ///< max |x - trend|
  double crest_factor = 0;  ///< peak / rms (NaN when rms = 0: undefined)
};

/// sqrt(sum of rms^2) over axes: the RMS of the vector magnitude.
double vector_rms(std::span<const double> rms_per_axis);

/// Not thread-safe; one instance per stream.
class ChannelStats {
 public:
  /// Throws std::invalid_argument for n_axes == 0 or sample_rate_hz <= 0.
  ChannelStats(std::size_t n_axes, Detrend detrend, double sample_rate_hz);

  /// First pass: frames interleaved axis by axis, any block size; size must be a
  /// multiple of n_axes. Throws std::logic_error once the second pass has begun.
  void push(std::span<const float> interleaved_frames);

  /// Second pass, needed only for the peak (and so the crest factor) of a linearly
  /// detrended run: the line is known only after all the data, so the residual
  /// maximum needs the data again. Push the same frames in the same order; peak()
  /// is available once as many frames have been pushed as in the first pass. For
  /// none/constant the peak follows from the running min/max and this is not needed.
  void push_second_pass(std::span<const float> interleaved_frames);

  bool needs_second_pass() const;  ///< linear and the second pass not complete
  std::uint64_t frames() const;
  std::size_t axes() const;
  Detrend detrend() const;

  /// Throw std::logic_error when no frame was pushed; peak() and crest_factor() also
  /// while needs_second_pass().
  double mean(std::size_t axis) const;
  double rms(std::size_t axis) const;
  double peak(std::size_t axis) const;
  double crest_factor(std::size_t axis) const;
  /// Trend line removed (linear): x_j ~ mean + slope (t_j - t_mid), t in seconds.
  double slope_per_s(std::size_t axis) const;
  /// All of the above; peak and crest_factor are NaN while needs_second_pass().
  AxisStats axis(std::size_t axis) const;
  double vector_rms() const;

 private:
  struct Axis {
    // Running block-merged moments over samples with index t = 0..n-1.
    double mean = 0;    // of x, = (sum + sum_c) / n
    double sum = 0;     // sum x, Neumaier-compensated with sum_c
    double sum_c = 0;
    double m2 = 0;      // sum (x - mean)^2
    double cxt = 0;     // sum (x - mean)(t - t_mean)
    double min = 0;
    double max = 0;
    double second_peak = 0;  // linear: max |x - line| of the second pass
  };
  void require_data() const;
  double tt() const;  // sum (t - t_mean)^2 = n (n^2 - 1) / 12
  double line_slope(const Axis& a) const;  // per sample

  std::size_t n_axes_;
  Detrend detrend_;
  double sample_rate_hz_;
  std::uint64_t frames_ = 0;
  std::uint64_t second_frames_ = 0;
  std::vector<Axis> axes_;
  std::vector<double> block_;  // scratch: one axis of one block, de-interleaved
};

}  // namespace pdrig::daq
