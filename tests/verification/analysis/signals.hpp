#pragma once
// Test signals for the analysis verification cases (float32, as the recorder stores).

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace pdrig::daq::test {

struct Tone {
  double amplitude;
  double frequency_hz;
  double phase_rad = 0;
};

/// One axis, `frames` samples of a sum of sines at sample rate fs.
inline std::vector<float> tones(const std::vector<Tone>& t, double fs, std::size_t frames) {
  std::vector<float> x(frames);
  for (std::size_t j = 0; j < frames; ++j) {
    double v = 0;
    for (const Tone& k : t)
      v += k.amplitude *
           std::sin(2 * std::numbers::pi * k.frequency_hz * static_cast<double>(j) / fs + k.phase_rad);
    x[j] = static_cast<float>(v);
  }
  return x;
}

}  // namespace pdrig::daq::test
