#pragma once
// Welch power spectral density, streaming. Definition identical to
// scipy.signal.welch(x, fs, window, nperseg, noverlap, nfft=None, detrend,
// return_onesided=True, scaling, average) for real input (scipy 1.10 docs and source):
// segments of nperseg samples start at 0, nperseg - noverlap apart, and only complete
// segments count (no padding, no boundary extension); each is detrended (constant:
// its mean; linear: its least-squares line), multiplied by the periodic window,
// transformed (real DFT, nfft = nperseg) and scaled as described in spectrum.hpp;
// the segments are then averaged by their mean, or by their median divided by
// scipy's median bias 1 + sum_{i=1}^{(n-1)/2} (1/(2i+1) - 1/(2i)) for n segments.
// Units: value in (sample unit)^2/Hz (density) or (sample unit)^2 (spectrum).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "daq/analysis/detrend.hpp"
#include "daq/analysis/spectrum.hpp"
#include "daq/analysis/window.hpp"

namespace pdrig::daq {

struct WelchOptions {
  WindowKind window = WindowKind::hann;
  std::size_t nperseg = 0;   ///< samples per segment; required (0 is rejected)
  std::size_t noverlap = 0;  ///< samples shared by neighbouring segments, < nperseg
  Detrend detrend = Detrend::constant;
  Scaling scaling = Scaling::density;
  Average average = Average::mean;
};

/// Throws std::invalid_argument "welch.<key> = <value>: <expected>" for an unusable
/// option set (nperseg = 0, noverlap >= nperseg).
void validate(const WelchOptions& options);

/// Bytes a median-averaged accumulator stores per segment: every segment's spectrum is
/// kept until result(), 8 (nperseg/2 + 1) n_axes bytes (Hann 8192, 3 axes: 98 kB; a
/// 600 s, 25.6 kHz run at 50 % overlap has 3749 segments, 368 MB). Mean averaging keeps
/// only running sums: memory is O(nperseg n_axes), independent of the run length.
std::size_t median_bytes_per_segment(std::size_t nperseg, std::size_t n_axes);

/// Accumulates the Welch PSD of an interleaved multi-axis stream pushed in blocks of any
/// size; the result does not depend on how the stream is split into blocks.
/// Not thread-safe: use one accumulator per thread. Construction plans the FFT
/// (FFTW_MEASURE, serialised by a process-wide mutex; the first accumulator of a given
/// nperseg in a process pays the planning, about 0.3 s for 8192, later ones reuse
/// FFTW's in-memory wisdom). FFTW_MEASURE may pick a different algorithm from one
/// process to the next, so results can differ between runs at round-off level (1e-16).
class WelchAccumulator {
 public:
  /// `sample_unit` names the unit of the pushed samples (e.g. "m/s^2"). Throws
  /// std::invalid_argument for bad options, sample_rate_hz <= 0 or n_axes == 0.
  WelchAccumulator(const WelchOptions& options, double sample_rate_hz, std::size_t n_axes,
                   std::string sample_unit);
  ~WelchAccumulator();
  WelchAccumulator(WelchAccumulator&&) noexcept;
  WelchAccumulator& operator=(WelchAccumulator&&) noexcept;
  WelchAccumulator(const WelchAccumulator&) = delete;
  WelchAccumulator& operator=(const WelchAccumulator&) = delete;

  /// Frames interleaved axis by axis (frame k holds n_axes values). The size must be a
  /// multiple of n_axes (std::invalid_argument otherwise). Whatever the block size,
  /// the sample buffer is 4 n_axes (nperseg + max(nperseg, 16384)) bytes (295 kB for
  /// 8192 and 3 axes), plus 16 (nperseg/2 + 1) n_axes bytes of sums for mean averaging.
  void push(std::span<const float> interleaved_frames);

  /// The spectrum of the complete segments pushed so far. Throws std::runtime_error
  /// when not one complete segment has been pushed yet.
  Spectrum result() const;

  std::size_t segments() const;
  std::uint64_t frames() const;
  const WelchOptions& options() const;
  /// Bytes of heap this accumulator holds now (buffers, sums, stored median segments).
  std::size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: the Welch spectrum of a whole in-memory interleaved recording.
Spectrum welch(std::span<const float> interleaved_frames, std::size_t n_axes,
               double sample_rate_hz, const WelchOptions& options, std::string sample_unit);

}  // namespace pdrig::daq
