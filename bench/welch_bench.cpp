// Welch throughput: WelchAccumulator against scipy.signal.welch on the same data, in
// one run. Three axes, 25.6 kHz, 600 s (46 M samples) of float32: gear-mesh-like tones
// with sidebands, white noise and a sensor offset; Hann, nperseg 8192, 50 % overlap,
// constant detrend, density, mean; one thread on each side. The samples go through a
// temporary file that both programs read; only the spectral computation is timed
// (ours: pushing every frame in 65536-frame blocks plus result(); scipy: the welch
// call on float64 data), best of --repeat runs. The two PSDs must agree to 1e-9
// relative (bins above 1e-9 of the mean level), else the exit status is 1.
//
//   welch_bench [--seconds 600] [--repeat 3] [--block 65536]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "daq/analysis/welch.hpp"

using namespace pdrig::daq;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double sample_rate_hz = 25600;
constexpr std::size_t axes = 3;

std::vector<float> make_signal(std::size_t frames) {
  // Per axis: offset + GMF 487.5 Hz (3 harmonics, +-1x and 2x shaft sidebands at
  // 24.375 Hz) + white noise. Phasors advanced by rotation keep it cheap.
  std::vector<float> x(frames * axes);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> nd;
  const double offset[axes] = {0.9, 0.0, -0.2};
  const double noise[axes] = {0.05, 0.2, 0.1};
  struct Osc {
    double amp, c, s, dc, ds;
  };
  std::vector<Osc> osc;
  for (int k = 1; k <= 3; ++k)
    for (int j = -2; j <= 2; ++j) {
      const double f = k * 487.5 + j * 24.375;
      const double amp = (j == 0 ? 1.0 : 0.2 / std::abs(j)) / k;
      const double w = 2 * std::numbers::pi * f / sample_rate_hz;
      osc.push_back({amp, std::cos(0.3 * k + j), std::sin(0.3 * k + j), std::cos(w), std::sin(w)});
    }
  for (std::size_t i = 0; i < frames; ++i) {
    double tone = 0;
    for (Osc& o : osc) {
      tone += o.amp * o.s;
      const double c = o.c * o.dc - o.s * o.ds;
      o.s = o.s * o.dc + o.c * o.ds;
      o.c = c;
    }
    for (std::size_t a = 0; a < axes; ++a)
      x[i * axes + a] = static_cast<float>(offset[a] + (a + 1) * 0.3 * tone + noise[a] * nd(rng));
  }
  return x;
}

std::string option(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return argv[i + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = std::stod(option(argc, argv, "--seconds", "600"));
  const int repeat = std::stoi(option(argc, argv, "--repeat", "3"));
  const std::size_t block = std::stoul(option(argc, argv, "--block", "65536"));
  const std::size_t frames = static_cast<std::size_t>(seconds * sample_rate_hz);
  const std::size_t samples = frames * axes;

  const fs::path dir = fs::temp_directory_path() / ("pdrig-welch-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path data = dir / "samples.f32", psd = dir / "scipy_psd.f64";
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup{dir};

  std::printf("signal: %zu axes x %zu frames (%.0f s at %.0f Hz) = %zu samples, float32\n", axes,
              frames, seconds, sample_rate_hz, samples);
  {
    const auto x = make_signal(frames);
    std::ofstream out(data, std::ios::binary);
    out.write(reinterpret_cast<const char*>(x.data()), static_cast<std::streamsize>(x.size() * 4));
  }
  std::vector<float> x(samples);
  {
    std::ifstream in(data, std::ios::binary);
    in.read(reinterpret_cast<char*>(x.data()), static_cast<std::streamsize>(x.size() * 4));
    if (!in) {
      std::fprintf(stderr, "cannot read back %s\n", data.c_str());
      return 2;
    }
  }

  WelchOptions o;
  o.window = WindowKind::hann;
  o.nperseg = 8192;
  o.noverlap = 4096;
  o.detrend = Detrend::constant;
  o.scaling = Scaling::density;
  o.average = Average::mean;

  const auto p0 = Clock::now();
  { WelchAccumulator warm(o, sample_rate_hz, axes, "m/s^2"); }  // FFTW planning
  const double plan_s = std::chrono::duration<double>(Clock::now() - p0).count();

  double ours_s = 1e300;
  Spectrum ours;
  for (int r = 0; r < repeat; ++r) {
    WelchAccumulator acc(o, sample_rate_hz, axes, "m/s^2");  // plan reused from wisdom
    const auto t0 = Clock::now();
    for (std::size_t f = 0; f < frames; f += block) {
      const std::size_t n = std::min(block, frames - f);
      acc.push(std::span<const float>(x).subspan(f * axes, n * axes));
    }
    ours = acc.result();
    ours_s = std::min(ours_s, std::chrono::duration<double>(Clock::now() - t0).count());
  }

  std::ostringstream cmd;
  cmd << "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 " << PDRIG_PYTHON << " "
      << PDRIG_BENCH_DIR << "/welch_scipy.py --samples '" << data.string() << "' --axes " << axes
      << " --fs " << sample_rate_hz << " --nperseg " << o.nperseg << " --noverlap " << o.noverlap
      << " --repeat " << repeat << " --out '" << psd.string() << "'";
  FILE* pipe = ::popen(cmd.str().c_str(), "r");
  if (pipe == nullptr) {
    std::fprintf(stderr, "cannot run %s\n", cmd.str().c_str());
    return 2;
  }
  std::map<std::string, std::string> kv;
  char line[512];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    std::string s(line);
    s.erase(s.find_last_not_of("\r\n") + 1);
    const auto eq = s.find('=');
    if (eq != std::string::npos) kv[s.substr(0, eq)] = s.substr(eq + 1);
  }
  if (::pclose(pipe) != 0 || !kv.count("seconds_float64")) {
    std::fprintf(stderr, "scipy run failed: %s\n", cmd.str().c_str());
    return 2;
  }
  const double scipy_s = std::stod(kv["seconds_float64"]);
  const double scipy32_s = std::stod(kv["seconds_float32"]);

  // Agreement.
  const std::size_t nbins = ours.frequency_hz.size();
  std::vector<double> ref(axes * nbins);
  {
    std::ifstream in(psd, std::ios::binary);
    in.read(reinterpret_cast<char*>(ref.data()), static_cast<std::streamsize>(ref.size() * 8));
    if (!in) {
      std::fprintf(stderr, "scipy PSD has the wrong size\n");
      return 2;
    }
  }
  double worst = 0;
  std::size_t bad = 0;
  for (std::size_t a = 0; a < axes; ++a) {
    double m = 0;
    for (std::size_t k = 0; k < nbins; ++k) m += ref[a * nbins + k];
    m /= static_cast<double>(nbins);
    for (std::size_t k = 0; k < nbins; ++k) {
      const double r = ref[a * nbins + k];
      const double d = std::abs(ours.value[a][k] - r);
      if (r >= 1e-9 * m) worst = std::max(worst, d / r);
      if (d > 1e-9 * std::max(r, 1e-9 * m)) ++bad;
    }
  }

  const double ours_rate = samples / ours_s, scipy_rate = samples / scipy_s;
  std::printf("scipy %s, numpy %s (/usr/bin/python3), Hann nperseg 8192 noverlap 4096, %zu segments\n",
              kv["scipy_version"].c_str(), kv["numpy_version"].c_str(), ours.segments);
  std::printf("WelchAccumulator : %8.3f s  %8.1f M samples/s  (FFTW plan %.2f s, once)\n", ours_s,
              ours_rate / 1e6, plan_s);
  std::printf("scipy welch f64  : %8.3f s  %8.1f M samples/s\n", scipy_s, scipy_rate / 1e6);
  std::printf("scipy welch f32  : %8.3f s  %8.1f M samples/s  (single precision, for reference)\n",
              scipy32_s, samples / scipy32_s / 1e6);
  std::printf("ratio            : %.2f x scipy float64 (%.2f x scipy float32)\n", scipy_s / ours_s,
              scipy32_s / ours_s);
  std::printf("agreement        : worst relative difference %.2e, %zu bins beyond 1e-9\n", worst, bad);
  return bad == 0 ? 0 : 1;
}
