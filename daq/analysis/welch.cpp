#include "daq/analysis/welch.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cassert>
#include <climits>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "config/value_text.hpp"
#include <vector>

namespace pdrig::daq {
namespace {

// FFTW's planner (plan creation and destruction) is not thread-safe; execution is.
std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
template <class T>
using FftwArray = std::unique_ptr<T[], FftwFree>;

template <class T>
FftwArray<T> fftw_array(std::size_t n) {
  auto* p = static_cast<T*>(fftw_malloc(sizeof(T) * std::max<std::size_t>(n, 1)));
  if (p == nullptr) throw std::bad_alloc();
  return FftwArray<T>(p);
}

// Owns a plan; destruction goes through the planner lock.
class FftwPlan {
 public:
  FftwPlan() = default;
  FftwPlan(const FftwPlan&) = delete;
  FftwPlan& operator=(const FftwPlan&) = delete;
  ~FftwPlan() {
    if (p_ == nullptr) return;
    std::lock_guard lock(fftw_planner_mutex());
    fftw_destroy_plan(p_);
  }
  fftw_plan get() const { return p_; }
  /// Plans a real-to-complex DFT of n points from `in` to `out`, keeping it.
  void plan_r2c(int n, double* in, fftw_complex* out, unsigned flags) {
    std::lock_guard lock(fftw_planner_mutex());
    assert(p_ == nullptr);
    p_ = fftw_plan_dft_r2c_1d(n, in, out, flags);
  }

 private:
  fftw_plan p_ = nullptr;
};

// Frames added to the sample buffer beyond one segment before it is compacted: large
// enough that the memmove of the < nperseg retained samples is amortised.
constexpr std::size_t buffer_slack_frames = 16384;

// The per-sample kernels are compiled for AVX-512, AVX2 and the x86-64 baseline, and
// picked at load time (GNU ifunc). Both variants do the same operations in the same
// order (no FMA contraction in ISO C++ mode, no reassociation), so they give
// bit-identical results; only the vector width differs.
#if defined(__GNUC__) && defined(__x86_64__) && defined(__ELF__) && !defined(__clang__)
#define PDRIG_KERNEL __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define PDRIG_KERNEL
#endif

// Pass 1 of a segment: y = w (x - x0), returning sum d with d = x - x0. Four partial
// sums (element j goes to sum j mod 4) let the compiler vectorise the reduction
// without reassociating it, so every variant adds in the same order.
PDRIG_KERNEL double window_segment(const float* __restrict x, const double* __restrict w,
                                   double x0, std::size_t n, double* __restrict y) {
  double s[4] = {0, 0, 0, 0};
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4) {
    for (std::size_t u = 0; u < 4; ++u) {
      const double d = static_cast<double>(x[j + u]) - x0;
      y[j + u] = w[j + u] * d;
      s[u] += d;
    }
  }
  for (; j < n; ++j) {
    const double d = static_cast<double>(x[j]) - x0;
    y[j] = w[j] * d;
    s[0] += d;
  }
  return (s[0] + s[1]) + (s[2] + s[3]);
}

// As window_segment, also returning sum (j - c) d with c = (n - 1)/2 (exact in double).
PDRIG_KERNEL void window_segment_linear(const float* __restrict x, const double* __restrict w,
                                        double x0, std::size_t n, double* __restrict y,
                                        double* sum, double* ramp_moment) {
  const double c = 0.5 * static_cast<double>(n - 1);
  double s[4] = {0, 0, 0, 0};
  double t[4] = {0, 0, 0, 0};
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4) {
    for (std::size_t u = 0; u < 4; ++u) {
      const double d = static_cast<double>(x[j + u]) - x0;
      y[j + u] = w[j + u] * d;
      s[u] += d;
      t[u] += (static_cast<double>(j + u) - c) * d;
    }
  }
  for (; j < n; ++j) {
    const double d = static_cast<double>(x[j]) - x0;
    y[j] = w[j] * d;
    s[0] += d;
    t[0] += (static_cast<double>(j) - c) * d;
  }
  *sum = (s[0] + s[1]) + (s[2] + s[3]);
  *ramp_moment = (t[0] + t[1]) + (t[2] + t[3]);
}

// x -= b v over interleaved (re, im) values: the linear-trend part of the fold.
PDRIG_KERNEL void subtract_scaled(double* __restrict x, const double* __restrict v, double b,
                                  std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) x[i] -= b * v[i];
}

// Mean averaging: acc[i] += x[i]^2 over the interleaved (re, im) values, so re^2 and
// im^2 are summed separately and added once in result(); no shuffles per segment.
PDRIG_KERNEL void add_squares(const double* __restrict x, std::size_t count,
                              double* __restrict acc) {
  for (std::size_t i = 0; i < count; ++i) acc[i] += x[i] * x[i];
}

// Median averaging: p[k] = re_k^2 + im_k^2.
PDRIG_KERNEL void store_power(const double* __restrict x, std::size_t nbins,
                              double* __restrict p) {
  for (std::size_t k = 0; k < nbins; ++k) p[k] = x[2 * k] * x[2 * k] + x[2 * k + 1] * x[2 * k + 1];
}

template <std::size_t Axes>
void deinterleave_fixed(const float* __restrict src, std::size_t frames, float* __restrict dst,
                        std::size_t stride) {
  for (std::size_t i = 0; i < frames; ++i)
    for (std::size_t a = 0; a < Axes; ++a) dst[a * stride + i] = src[i * Axes + a];
}

double median_bias(std::size_t n) {
  // scipy.signal._spectral_py._median_bias
  double bias = 1.0;
  for (std::size_t i = 1; i <= (n - 1) / 2; ++i) {
    const double ii2 = 2.0 * static_cast<double>(i);
    bias += 1.0 / (ii2 + 1.0) - 1.0 / ii2;
  }
  return bias;
}

}  // namespace

void validate(const WelchOptions& o) {
  if (o.nperseg == 0)
    throw std::invalid_argument("welch.nperseg = 0: must be >= 1 (samples per segment)");
  if (o.nperseg > static_cast<std::size_t>(INT_MAX))
    throw std::invalid_argument("welch.nperseg = " + std::to_string(o.nperseg) +
                                ": must be <= " + std::to_string(INT_MAX));
  if (o.noverlap >= o.nperseg)
    throw std::invalid_argument("welch.noverlap = " + std::to_string(o.noverlap) +
                                ": must be < nperseg = " + std::to_string(o.nperseg));
}

std::size_t median_bytes_per_segment(std::size_t nperseg, std::size_t n_axes) {
  return sizeof(double) * (nperseg / 2 + 1) * n_axes;
}

struct WelchAccumulator::Impl {
  WelchOptions opt;
  double fs = 0;
  std::size_t n_axes = 0;
  std::string sample_unit;

  std::size_t n = 0;      // nperseg
  std::size_t step = 0;   // nperseg - noverlap
  std::size_t nbins = 0;  // nperseg / 2 + 1
  std::size_t cap = 0;    // buffer capacity in frames, per axis

  WindowSums sums;
  FftwArray<double> window;
  FftwArray<double> in;
  FftwArray<fftw_complex> out;
  // Mean removal is folded into the spectrum: DFT(w (d - m)) = DFT(w d) - m W with
  // W = DFT(w). W of a K-term cosine window is exactly zero outside bins 0..K-1; its
  // computed values there are FFT round-off (< 1e-15 |W_0|, below the round-off of
  // DFT(w d) itself), so only bins with |W_k| > 1e-10 |W_0| are kept.
  struct WindowBin {
    std::size_t k;
    double re, im;
  };
  std::vector<WindowBin> w_bins;
  std::vector<double> v_dft;  // DFT of w_j (j - (n-1)/2), (re, im) pairs; linear only
  double ramp_squares = 0;    // sum_j (j - (n-1)/2)^2
  FftwPlan plan;  // declared after in/out: destroyed before them

  // De-interleaved samples, axis a at [a * cap, a * cap + fill); buffer index 0 is
  // stream frame buf_begin.
  std::vector<float> buf;
  std::uint64_t buf_begin = 0;
  std::size_t fill = 0;
  std::uint64_t next_segment = 0;  // stream frame where the next segment starts
  std::uint64_t frames = 0;

  // Detrending is invariant to a constant shift, so with detrend != none the samples
  // are taken relative to each axis's first sample (float - float is exact in double).
  // This keeps a 0.9 V sensor offset out of the FFT, whose round-off scales with
  // the segment's norm, and makes the frequency-domain mean removal benign.
  std::vector<double> shift;
  bool shift_set = false;

  std::vector<double> power_sum;  // mean: sum of re^2, im^2 at [axis * 2 nbins + 2k (+1)]
  std::vector<std::vector<double>> per_segment;  // median: one [axis * nbins + k] each
  std::size_t segments = 0;

  Impl(const WelchOptions& o, double sample_rate_hz, std::size_t axes, std::string unit)
      : opt(o), fs(sample_rate_hz), n_axes(axes), sample_unit(std::move(unit)) {
    validate(opt);
    if (!(fs > 0) || !std::isfinite(fs))
      throw std::invalid_argument("welch: sample_rate_hz = " + config::value_text(fs) + " Hz" +
                                  ": must be > 0 and finite");
    if (n_axes == 0) throw std::invalid_argument("welch: n_axes = 0: must be >= 1");
    n = opt.nperseg;
    step = opt.nperseg - opt.noverlap;
    nbins = n / 2 + 1;
    cap = n + std::max(n, buffer_slack_frames);

    const std::vector<double> w = make_window(opt.window, n);
    sums = window_sums(w);
    window = fftw_array<double>(n);
    std::copy(w.begin(), w.end(), window.get());
    in = fftw_array<double>(n);
    out = fftw_array<fftw_complex>(nbins);
    // FFTW_ESTIMATE: the plan follows from n alone. FFTW_MEASURE times candidate algorithms
    // and keeps the fastest, so two runs could pick different ones and the same input gave
    // spectra differing in the last digit from run to run.
    plan.plan_r2c(static_cast<int>(n), in.get(), out.get(), FFTW_ESTIMATE);
    if (plan.get() == nullptr) throw std::runtime_error("welch: FFTW could not plan a real DFT of " +
                                                  std::to_string(n) + " points");
    auto dft_of = [&](auto&& value_at) {
      for (std::size_t j = 0; j < n; ++j) in[j] = value_at(j);
      fftw_execute(plan.get());
      std::vector<double> d(2 * nbins);
      std::memcpy(d.data(), out.get(), sizeof(double) * 2 * nbins);
      return d;
    };
    const std::vector<double> w_dft = dft_of([&](std::size_t j) { return window[j]; });
    const double w0 = std::hypot(w_dft[0], w_dft[1]);
    for (std::size_t k = 0; k < nbins; ++k)
      if (std::hypot(w_dft[2 * k], w_dft[2 * k + 1]) > 1e-10 * w0)
        w_bins.push_back({k, w_dft[2 * k], w_dft[2 * k + 1]});
    if (opt.detrend == Detrend::linear) {
      const double c = 0.5 * static_cast<double>(n - 1);
      v_dft = dft_of([&](std::size_t j) { return window[j] * (static_cast<double>(j) - c); });
      // sum (j - c)^2 = n (n^2 - 1) / 12, exact in double for any practical n.
      const double nd = static_cast<double>(n);
      ramp_squares = nd * (nd * nd - 1.0) / 12.0;
    }
    buf.assign(n_axes * cap, 0.0f);
    shift.assign(n_axes, 0.0);
    if (opt.average == Average::mean) power_sum.assign(n_axes * 2 * nbins, 0.0);
  }

  void compact() {
    const std::size_t offset = static_cast<std::size_t>(next_segment - buf_begin);
    assert(offset <= fill);
    const std::size_t keep = fill - offset;
    if (offset > 0 && keep > 0)
      for (std::size_t a = 0; a < n_axes; ++a)
        std::memmove(&buf[a * cap], &buf[a * cap + offset], keep * sizeof(float));
    fill = keep;
    buf_begin = next_segment;
  }

  void process_segment(std::size_t offset) {
    const bool mean_average = opt.average == Average::mean;
    if (!mean_average) per_segment.emplace_back(n_axes * nbins);
    auto* x_dft = reinterpret_cast<double*>(out.get());
    for (std::size_t a = 0; a < n_axes; ++a) {
      const float* x = &buf[a * cap + offset];
      double mean = 0;
      double slope = 0;
      if (opt.detrend == Detrend::linear) {
        double sum = 0;
        double moment = 0;
        window_segment_linear(x, window.get(), shift[a], n, in.get(), &sum, &moment);
        mean = sum / static_cast<double>(n);
        slope = ramp_squares > 0 ? moment / ramp_squares : 0.0;
      } else {
        const double sum = window_segment(x, window.get(), shift[a], n, in.get());
        if (opt.detrend == Detrend::constant) mean = sum / static_cast<double>(n);
      }
      fftw_execute(plan.get());
      if (opt.detrend != Detrend::none) {
        for (const auto& wb : w_bins) {
          x_dft[2 * wb.k] -= mean * wb.re;
          x_dft[2 * wb.k + 1] -= mean * wb.im;
        }
      }
      if (opt.detrend == Detrend::linear) subtract_scaled(x_dft, v_dft.data(), slope, 2 * nbins);
      if (mean_average)
        add_squares(x_dft, 2 * nbins, &power_sum[a * 2 * nbins]);
      else
        store_power(x_dft, nbins, &per_segment.back()[a * nbins]);
    }
    ++segments;
  }

  // One pass over the interleaved frames (each input cache line is read once).
  void deinterleave(const float* src, std::size_t frames_in, float* dst) {
    switch (n_axes) {
      case 1: std::memcpy(dst, src, frames_in * sizeof(float)); return;
      case 2: deinterleave_fixed<2>(src, frames_in, dst, cap); return;
      case 3: deinterleave_fixed<3>(src, frames_in, dst, cap); return;
      default:
        for (std::size_t i = 0; i < frames_in; ++i)
          for (std::size_t a = 0; a < n_axes; ++a) dst[a * cap + i] = src[i * n_axes + a];
    }
  }

  void push(std::span<const float> data) {
    if (data.size() % n_axes != 0)
      throw std::invalid_argument("welch: pushed " + std::to_string(data.size()) +
                                  " values: must be a multiple of n_axes = " +
                                  std::to_string(n_axes) + " (whole frames)");
    std::size_t left = data.size() / n_axes;
    const float* p = data.data();
    if (left > 0 && !shift_set) {
      if (opt.detrend != Detrend::none)
        for (std::size_t a = 0; a < n_axes; ++a) shift[a] = p[a];
      shift_set = true;
    }
    while (left > 0) {
      if (fill == cap) compact();
      const std::size_t take = std::min(cap - fill, left);
      deinterleave(p, take, &buf[fill]);
      fill += take;
      frames += take;
      p += take * n_axes;
      left -= take;
      while (next_segment + n <= buf_begin + fill) {
        process_segment(static_cast<std::size_t>(next_segment - buf_begin));
        next_segment += step;
      }
    }
  }

  Spectrum result() const {
    if (segments == 0)
      throw std::runtime_error("welch: " + std::to_string(frames) +
                               " frames pushed, fewer than nperseg = " + std::to_string(n) +
                               ": no complete segment to average");
    Spectrum s;
    s.sample_rate_hz = fs;
    s.scaling = opt.scaling;
    s.unit = power_unit(sample_unit, opt.scaling);
    s.sample_unit = sample_unit;
    s.segments = segments;
    s.enbw_hz = sums.enbw_hz(fs);
    s.window = opt.window;
    s.nperseg = n;
    s.noverlap = opt.noverlap;
    s.detrend = opt.detrend;
    s.average = opt.average;
    // scipy.fft.rfftfreq(n, 1/fs): k * (1 / (n * (1/fs))).
    const double df = 1.0 / (static_cast<double>(n) * (1.0 / fs));
    s.frequency_hz.resize(nbins);
    for (std::size_t k = 0; k < nbins; ++k) s.frequency_hz[k] = static_cast<double>(k) * df;

    const double scale = opt.scaling == Scaling::density ? 1.0 / (fs * sums.sum_squares)
                                                         : 1.0 / (sums.sum * sums.sum);
    auto doubling = [&](std::size_t k) {
      return (k == 0 || (n % 2 == 0 && k + 1 == nbins)) ? 1.0 : 2.0;
    };
    s.value.assign(n_axes, std::vector<double>(nbins));
    if (opt.average == Average::mean) {
      const double nseg = static_cast<double>(segments);
      for (std::size_t a = 0; a < n_axes; ++a)
        for (std::size_t k = 0; k < nbins; ++k)
          s.value[a][k] = (power_sum[a * 2 * nbins + 2 * k] + power_sum[a * 2 * nbins + 2 * k + 1]) *
                          scale * doubling(k) / nseg;
      return s;
    }
    // Median over segments, bin by bin. Bins are gathered in blocks so that each
    // stored segment is read in contiguous runs.
    const double bias = median_bias(segments);
    constexpr std::size_t block = 64;
    std::vector<double> column(block * segments);
    for (std::size_t a = 0; a < n_axes; ++a) {
      for (std::size_t k0 = 0; k0 < nbins; k0 += block) {
        const std::size_t kn = std::min(block, nbins - k0);
        for (std::size_t g = 0; g < segments; ++g) {
          const double* row = &per_segment[g][a * nbins + k0];
          for (std::size_t i = 0; i < kn; ++i) column[i * segments + g] = row[i];
        }
        for (std::size_t i = 0; i < kn; ++i) {
          double* v = &column[i * segments];
          const std::size_t mid = segments / 2;
          std::nth_element(v, v + mid, v + segments);
          double med = v[mid];
          if (segments % 2 == 0) med = (*std::max_element(v, v + mid) + med) / 2.0;
          const std::size_t k = k0 + i;
          s.value[a][k] = med * scale * doubling(k) / bias;
        }
      }
    }
    return s;
  }

  std::size_t memory_bytes() const {
    std::size_t b = buf.capacity() * sizeof(float);
    b += (3 * n + 2 * nbins) * sizeof(double);  // window, in, out
    b += w_bins.capacity() * sizeof(WindowBin);
    b += (v_dft.capacity() + power_sum.capacity()) * sizeof(double);
    for (const auto& seg : per_segment) b += seg.capacity() * sizeof(double);
    return b;
  }
};

WelchAccumulator::WelchAccumulator(const WelchOptions& options, double sample_rate_hz,
                                   std::size_t n_axes, std::string sample_unit)
    : impl_(std::make_unique<Impl>(options, sample_rate_hz, n_axes, std::move(sample_unit))) {}
WelchAccumulator::~WelchAccumulator() = default;
WelchAccumulator::WelchAccumulator(WelchAccumulator&&) noexcept = default;
WelchAccumulator& WelchAccumulator::operator=(WelchAccumulator&&) noexcept = default;

void WelchAccumulator::push(std::span<const float> interleaved_frames) {
  impl_->push(interleaved_frames);
}
Spectrum WelchAccumulator::result() const { return impl_->result(); }
std::size_t WelchAccumulator::segments() const { return impl_->segments; }
std::uint64_t WelchAccumulator::frames() const { return impl_->frames; }
const WelchOptions& WelchAccumulator::options() const { return impl_->opt; }
std::size_t WelchAccumulator::memory_bytes() const { return impl_->memory_bytes(); }

Spectrum welch(std::span<const float> interleaved_frames, std::size_t n_axes,
               double sample_rate_hz, const WelchOptions& options, std::string sample_unit) {
  WelchAccumulator acc(options, sample_rate_hz, n_axes, std::move(sample_unit));
  acc.push(interleaved_frames);
  return acc.result();
}

}  // namespace pdrig::daq
