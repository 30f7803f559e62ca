#include "daq/stream/live_analysis.hpp"

#include <algorithm>
#include <cmath>

#include "daq/analysis/channel_stats.hpp"
#include "daq/analysis/welch.hpp"

namespace pdrig::daq::stream {

LiveAnalysis::LiveAnalysis(double rate_hz, std::size_t axes, double history_s, double rms_window_s,
                           std::size_t nperseg)
    : rate_hz_(rate_hz), axes_(axes) {
  capacity_frames_ = std::max<std::size_t>(static_cast<std::size_t>(history_s * rate_hz), 16);
  rms_frames_ = std::clamp<std::size_t>(static_cast<std::size_t>(rms_window_s * rate_hz), 1, capacity_frames_);
  nperseg_ = std::min(nperseg, capacity_frames_);
  ring_.assign(capacity_frames_ * axes_, 0.0f);
}

void LiveAnalysis::push(std::span<const float> v) {
  std::lock_guard lock(mutex_);
  const std::size_t n = v.size() / axes_;
  for (std::size_t k = 0; k < n; ++k) {
    std::copy_n(v.data() + k * axes_, axes_, ring_.data() + head_ * axes_);
    head_ = (head_ + 1) % capacity_frames_;
  }
  total_ += n;
}

LiveSnapshot LiveAnalysis::snapshot(std::size_t trace_frames) const {
  std::vector<float> data;  // oldest first
  LiveSnapshot s;
  {
    std::lock_guard lock(mutex_);
    const std::size_t have = static_cast<std::size_t>(std::min<std::uint64_t>(total_, capacity_frames_));
    data.resize(have * axes_);
    const std::size_t start = (head_ + capacity_frames_ - have) % capacity_frames_;
    for (std::size_t k = 0; k < have; ++k)
      std::copy_n(ring_.data() + ((start + k) % capacity_frames_) * axes_, axes_, data.data() + k * axes_);
    s.frames_total = total_;
  }
  const std::size_t have = data.size() / axes_;
  if (have == 0) return s;
  const std::size_t tf = std::min(trace_frames, have);
  s.trace.assign(data.end() - static_cast<std::ptrdiff_t>(tf * axes_), data.end());
  const std::size_t rf = std::min(rms_frames_, have);
  ChannelStats stats(axes_, Detrend::constant, rate_hz_);
  stats.push(std::span<const float>(data.data() + (have - rf) * axes_, rf * axes_));
  for (std::size_t a = 0; a < axes_; ++a) s.rms.push_back(stats.rms(a));
  s.vector_rms = vector_rms(s.rms);
  if (have >= nperseg_ && nperseg_ >= 16) {
    WelchOptions o;
    o.nperseg = nperseg_;
    o.noverlap = nperseg_ / 2;
    WelchAccumulator w(o, rate_hz_, axes_, "m/s^2");
    w.push(data);
    Spectrum sp = w.result();
    s.psd_frequency_hz = sp.frequency_hz;
    s.psd = sp.value;
  }
  return s;
}

}  // namespace pdrig::daq::stream
