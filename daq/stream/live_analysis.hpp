#pragma once
// Live analysis of one sensor's stream for the dashboard and the status API: the last
// `history_s` seconds are kept in a ring buffer; on request the sliding-window RMS per
// axis (ChannelStats, constant detrend: the RMS of x - mean over the last rms_window_s)
// and the Welch PSD over the whole history (WelchAccumulator, Hann, 50 % overlap, mean
// averaging) are computed with the same code as `pdrig analyze`. Units: m/s^2, and
// (m/s^2)^2/Hz for the PSD.
// Thread-safety: push() from the acquisition thread and snapshot() from the HTTP
// thread may run concurrently (a mutex guards the ring buffer; the analysis runs on a
// copy outside the lock).

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <vector>

namespace pdrig::daq::stream {

struct LiveSnapshot {
  std::uint64_t frames_total = 0;       ///< frames pushed since start
  std::vector<double> rms;              ///< per axis over the last rms_window_s; empty if no data
  double vector_rms = 0;
  std::vector<float> trace;             ///< last trace_frames frames, interleaved
  std::vector<double> psd_frequency_hz; ///< empty until one Welch segment is available
  std::vector<std::vector<double>> psd; ///< [axis][bin]
};

class LiveAnalysis {
 public:
  LiveAnalysis(double sample_rate_hz, std::size_t axes, double history_s = 4.0, double rms_window_s = 1.0,
               std::size_t nperseg = 1024);
  void push(std::span<const float> interleaved);
  /// trace_frames: how many of the newest frames to return for the time trace.
  LiveSnapshot snapshot(std::size_t trace_frames = 512) const;

 private:
  double rate_hz_;
  std::size_t axes_, capacity_frames_, rms_frames_, nperseg_;
  mutable std::mutex mutex_;
  std::vector<float> ring_;   // capacity_frames_ * axes_
  std::size_t head_ = 0;      // next frame slot
  std::uint64_t total_ = 0;
};

}  // namespace pdrig::daq::stream
