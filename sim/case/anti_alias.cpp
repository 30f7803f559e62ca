// Anti-alias decimation; model and source in anti_alias.hpp.
#include "sim/case/anti_alias.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pdrig::sim {

namespace {
// Kaiser's formulas are estimates: designed for 96 dB, the filters measure 90 dB or more in
// the stopband (Kaiser's estimate alone fell 0.3 dB short at some factors) and, the window
// method giving equal ripple in both bands, a passband within 10^(-96/20) of 1 (1.4e-4 dB).
constexpr double stopband_db = 96;
constexpr double pass_edge = 0.4;    // of the output rate
constexpr double stop_edge = 0.5;
}  // namespace

AntiAliasFilter design_anti_alias(int factor) {
  if (factor < 2 || factor > 64)
    throw std::invalid_argument("anti-alias oversampling " + std::to_string(factor) + ": must be 2 to 64");
  const double n = factor;
  const double dw = 2 * M_PI * (stop_edge - pass_edge) / n;            // transition width [rad/sample]
  const double beta = 0.1102 * (stopband_db - 8.7);                      // Kaiser, A > 50 dB
  const int m = static_cast<int>(std::ceil((stopband_db - 8) / (2.285 * dw) / 2));  // half order
  const double fc = 0.5 * (pass_edge + stop_edge) / n;                  // cycles per input sample
  AntiAliasFilter f;
  f.factor = factor;
  f.taps.resize(2 * static_cast<std::size_t>(m) + 1);
  const double i0_beta = std::cyl_bessel_i(0.0, beta);
  double sum = 0;
  for (int k = -m; k <= m; ++k) {
    const double r = static_cast<double>(k) / m;
    const double window = std::cyl_bessel_i(0.0, beta * std::sqrt(1 - r * r)) / i0_beta;
    const double sinc = k == 0 ? 2 * fc : std::sin(2 * M_PI * fc * k) / (M_PI * k);
    f.taps[static_cast<std::size_t>(k + m)] = sinc * window;
    sum += sinc * window;
  }
  for (double& t : f.taps) t /= sum;  // unit gain at 0 Hz
  return f;
}

template <class T>
std::vector<T> decimate(const std::vector<T>& in, std::size_t components, std::size_t n_out,
                        const AntiAliasFilter& f) {
  const std::size_t n_in = components ? in.size() / components : 0;
  const std::size_t need = n_out ? (n_out - 1) * static_cast<std::size_t>(f.factor) + f.taps.size() : 0;
  if (n_in < need)
    throw std::invalid_argument("anti-alias decimation: " + std::to_string(n_in) + " input samples for " +
                                std::to_string(n_out) + " outputs; needs " + std::to_string(need));
  std::vector<T> out(n_out * components);
  for (std::size_t k = 0; k < n_out; ++k) {
    const std::size_t first = k * static_cast<std::size_t>(f.factor);
    for (std::size_t c = 0; c < components; ++c) {
      double acc = 0;  // in double whatever T: 231 float taps would lose the 90 dB
      for (std::size_t j = 0; j < f.taps.size(); ++j) acc += f.taps[j] * static_cast<double>(in[(first + j) * components + c]);
      out[k * components + c] = static_cast<T>(acc);
    }
  }
  return out;
}

template std::vector<float> decimate(const std::vector<float>&, std::size_t, std::size_t, const AntiAliasFilter&);
template std::vector<double> decimate(const std::vector<double>&, std::size_t, std::size_t, const AntiAliasFilter&);

}  // namespace pdrig::sim
