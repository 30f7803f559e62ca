#include "daq/analysis/window.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace pdrig::daq {
namespace {

constexpr std::array<double, 1> rectangular_a{1.0};
constexpr std::array<double, 2> hann_a{0.5, 1.0 - 0.5};
// scipy builds hamming as general_hamming(0.54) = [0.54, 1 - 0.54]; keep the same
// rounding (1 - 0.54 = 0.45999999999999996) so the window is bit-identical.
constexpr std::array<double, 2> hamming_a{0.54, 1.0 - 0.54};
constexpr std::array<double, 3> blackman_a{0.42, 0.50, 0.08};
constexpr std::array<double, 5> flattop_a{0.21557895, 0.41663158, 0.277263158, 0.083578947,
                                          0.006947368};

struct NamedWindow {
  std::string_view name;
  WindowKind kind;
};
constexpr std::array<NamedWindow, 5> names{{{"rectangular", WindowKind::rectangular},
                                            {"hann", WindowKind::hann},
                                            {"hamming", WindowKind::hamming},
                                            {"blackman", WindowKind::blackman},
                                            {"flattop", WindowKind::flattop}}};

double sinc(double x) {
  if (x == 0.0) return 1.0;
  const double px = std::numbers::pi * x;
  return std::sin(px) / px;
}

}  // namespace

WindowKind parse_window(std::string_view name) {
  for (const auto& n : names)
    if (n.name == name) return n.kind;
  std::string valid;
  for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + std::string(n.name);
  throw std::invalid_argument("window = \"" + std::string(name) + "\": expected one of " + valid);
}

std::string_view window_name(WindowKind kind) {
  for (const auto& n : names)
    if (n.kind == kind) return n.name;
  return "?";
}

std::span<const double> window_coefficients(WindowKind kind) {
  switch (kind) {
    case WindowKind::rectangular: return rectangular_a;
    case WindowKind::hann: return hann_a;
    case WindowKind::hamming: return hamming_a;
    case WindowKind::blackman: return blackman_a;
    case WindowKind::flattop: return flattop_a;
  }
  throw std::invalid_argument("window kind " + std::to_string(static_cast<int>(kind)) +
                              ": not a WindowKind");
}

std::vector<double> make_window(WindowKind kind, std::size_t n) {
  // scipy: M <= 1 -> ones(M).
  if (n <= 1) return std::vector<double>(n, 1.0);
  if (kind == WindowKind::rectangular) return std::vector<double>(n, 1.0);
  // scipy.signal.windows.general_cosine(M, a, sym=False): extends to M + 1 points,
  // fac = np.linspace(-pi, pi, M + 1), w = sum_k a[k] cos(k fac), drops the last point.
  // numpy's linspace computes fac[j] = j * step + start with step = (stop - start) / M;
  // the terms are added in order k = 0, 1, ... starting from 0. Same order here.
  const auto a = window_coefficients(kind);
  const double start = -std::numbers::pi;
  const double step = (std::numbers::pi - start) / static_cast<double>(n);
  std::vector<double> w(n, 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    const double fac = static_cast<double>(j) * step + start;
    double v = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) v += a[k] * std::cos(static_cast<double>(k) * fac);
    w[j] = v;
  }
  return w;
}

WindowSums window_sums(std::span<const double> w) {
  WindowSums s;
  s.n = w.size();
  for (double v : w) {
    s.sum += v;
    s.sum_squares += v * v;
  }
  return s;
}

double window_gain(WindowKind kind, double offset_bins) {
  const auto a = window_coefficients(kind);
  auto response = [&](double d) {
    double r = a[0] * sinc(d);
    for (std::size_t k = 1; k < a.size(); ++k) {
      const double kk = static_cast<double>(k);
      r += 0.5 * a[k] * (sinc(d - kk) + sinc(d + kk));
    }
    return r;
  };
  return std::abs(response(offset_bins)) / std::abs(response(0.0));
}

}  // namespace pdrig::daq
