// Peak memory of analysing a long recording: writes a synthetic one-run session of
// DURATION_S seconds (default 3600) at RATE_HZ (default 25600) with three axes, then
// analyses it in a child process (the whole `pdrig analyze` path: HDF5 reader, Welch,
// statistics, bands, peaks) and reports the child's peak resident set size next to the
// size of the samples, so the bounded-memory claim is a measured figure.
//
// usage: analyze_memory_bench [DURATION_S [RATE_HZ [FOLDER]]]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "config/analysis_config.hpp"
#include "daq/emulated_session.hpp"
#include "daq/run_analysis.hpp"
#include "daq/session_input.hpp"

using namespace pdrig;

int main(int argc, char** argv) {
  const double duration_s = argc > 1 ? std::atof(argv[1]) : 3600.0;
  const double rate_hz = argc > 2 ? std::atof(argv[2]) : 25600.0;
  const std::filesystem::path dir = argc > 3 ? argv[3] : std::filesystem::temp_directory_path();
  const auto file = dir / ("pdrig-memory-bench-" + std::to_string(::getpid()) + ".h5");

  daq::EmulatedSessionSpec spec;
  spec.base.sample_rate_hz = rate_hz;
  spec.speeds_rpm = {600};
  spec.filling_rates = {0.88};
  spec.run_duration_s = duration_s;
  auto t0 = std::chrono::steady_clock::now();
  daq::write_emulated_session(file, spec);
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double samples = duration_s * rate_hz * 3;
  std::printf("recording: %.0f s x %.0f Hz x 3 axes = %.3g samples (%.1f MiB as float32), file %.1f MiB, written in %.1f s\n",
              duration_s, rate_hz, samples, samples * 4 / 1048576.0,
              std::filesystem::file_size(file) / 1048576.0, write_s);

  for (const char* window : {"hann"}) {
    for (const char* average : {"mean", "median"}) {
      for (std::size_t nperseg : {std::size_t{8192}}) {
        t0 = std::chrono::steady_clock::now();
        std::fflush(stdout);  // the child must not repeat buffered output
        pid_t pid = fork();
        if (pid == 0) {
          config::AnalysisConfig cfg;
          cfg.welch.window = window;
          cfg.welch.average = average;
          cfg.welch.nperseg = nperseg;
          daq::SessionInput in = daq::open_session_input(file, {}, {});
          daq::RunResult r = daq::analyze_run(in, 0, cfg);
          std::printf("  analysis: vector RMS %.4f m/s^2, %zu Welch segments\n", r.vector_rms, r.psd.segments);
          std::fflush(stdout);
          _exit(0);
        }
        int status = 0;
        rusage ru{};
        wait4(pid, &status, 0, &ru);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("analyze (%s, nperseg %zu, %s average): peak RSS %.1f MiB, %.1f s, %.3g samples/s, exit %d\n",
                    window, nperseg, average, ru.ru_maxrss / 1024.0, s, samples / s,
                    WIFEXITED(status) ? WEXITSTATUS(status) : -1);
      }
    }
  }
  std::filesystem::remove(file);
  return 0;
}
