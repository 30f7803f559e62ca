#include "daq/analysis/spectrum.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

namespace pdrig::daq {

Scaling parse_scaling(std::string_view name) {
  if (name == "density") return Scaling::density;
  if (name == "spectrum") return Scaling::spectrum;
  throw std::invalid_argument("scaling = \"" + std::string(name) +
                              "\": expected one of density, spectrum");
}

std::string_view scaling_name(Scaling s) {
  return s == Scaling::density ? "density" : "spectrum";
}

Average parse_average(std::string_view name) {
  if (name == "mean") return Average::mean;
  if (name == "median") return Average::median;
  throw std::invalid_argument("average = \"" + std::string(name) +
                              "\": expected one of mean, median");
}

std::string_view average_name(Average a) { return a == Average::mean ? "mean" : "median"; }

std::string power_unit(std::string_view sample_unit, Scaling scaling) {
  bool plain = !sample_unit.empty();
  for (char c : sample_unit)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') plain = false;
  std::string u;
  if (plain) {
    u = sample_unit;
  } else {
    u += '(';
    u += sample_unit;
    u += ')';
  }
  u += "^2";
  if (scaling == Scaling::density) u += "/Hz";
  return u;
}

AmplitudeSpectrum amplitude_spectrum(const Spectrum& spectrum) {
  if (spectrum.frequency_hz.empty() || spectrum.nperseg == 0)
    throw std::invalid_argument("amplitude_spectrum: empty spectrum (no bins)");
  const double to_spectrum = spectrum.scaling == Scaling::density ? spectrum.enbw_hz : 1.0;
  const std::size_t nbins = spectrum.frequency_hz.size();
  const bool even_nyquist = spectrum.nperseg % 2 == 0;
  AmplitudeSpectrum a;
  a.frequency_hz = spectrum.frequency_hz;
  a.unit = spectrum.sample_unit;
  a.window = spectrum.window;
  a.bin_width_hz = spectrum.bin_width_hz();
  a.amplitude.reserve(spectrum.value.size());
  for (const auto& p : spectrum.value) {
    std::vector<double> amp(nbins);
    for (std::size_t k = 0; k < nbins; ++k) {
      const bool unpaired = k == 0 || (even_nyquist && k + 1 == nbins);
      const double pk = p[k] * to_spectrum;
      amp[k] = std::sqrt(unpaired ? pk : 2.0 * pk);
    }
    a.amplitude.push_back(std::move(amp));
  }
  return a;
}

}  // namespace pdrig::daq
