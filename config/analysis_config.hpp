#pragma once
// Analysis parameters (RMS, Welch spectra, bands, peaks, the study table), as read
// from the "analysis" object of a JSON file or set from the command line. Names
// and defaults follow scipy.signal.welch so results can be checked against it.

#include <string>
#include <utility>
#include <vector>

#include "config/params.hpp"

namespace pdrig::config {

struct WelchConfig {
  std::string window = "hann";       ///< rectangular | hann | hamming | blackman | flattop
  /// Segment length in samples; 0 = automatic: the largest power of two, at most
  /// 8192, that gives at least 8 segments at the chosen overlap (at least 64).
  std::size_t nperseg = 0;
  double overlap = 0.5;              ///< fraction of nperseg shared by neighbouring segments, [0, 1)
  std::string detrend = "constant";  ///< per segment: none | constant | linear
  std::string average = "mean";      ///< mean | median
};

struct BandConfig {
  double low_hz;
  double high_hz;
};

struct AnalysisConfig {
  /// Whole-run trend removed before RMS, peak and crest factor: none | constant | linear.
  std::string detrend = "constant";
  WelchConfig welch;
  /// Band-limited RMS bands; default 10-1000 Hz as in ISO 10816/20816 practice.
  std::vector<BandConfig> bands{{10.0, 1000.0}};
  int peak_count = 8;                ///< strongest spectral peaks listed per axis
  int mesh_harmonics = 3;            ///< gear-mesh harmonics marked when teeth are known
  int sideband_orders = 2;           ///< shaft-order sidebands marked around each harmonic
  /// Figure tabulated by filling rate x speed and minimised for the best filling rate:
  /// vector_rms | band_vector_rms (first band) | x_rms | y_rms | z_rms
  std::string table_metric = "vector_rms";

  /// Reads and validates an "analysis" object; unknown keys are errors.
  static AnalysisConfig load(const Params& p);
  /// Throws ConfigError (naming `origin`) if a combination is invalid.
  void validate(const std::string& origin) const;
};

inline const std::vector<std::string> window_names{"rectangular", "hann", "hamming", "blackman",
                                                   "flattop"};
inline const std::vector<std::string> detrend_names{"none", "constant", "linear"};
inline const std::vector<std::string> average_names{"mean", "median"};
inline const std::vector<std::string> table_metric_names{"vector_rms", "band_vector_rms", "x_rms",
                                                         "y_rms", "z_rms"};

}  // namespace pdrig::config
