#pragma once
// A sensor's known frequency response, applied to a simulated PSD before it is compared
// with what that sensor recorded (pdrig calibrate --sensor-response, docs/calibrate.md).
//
// Model: a measured acceleration is the structure's acceleration at the mounting point
// through the sensor's transfer function H_a(f) per axis (mounting resonance, filters), so
// its PSD is |H_a(f)|^2 times the structure's. The table is the amplitude gain |H_a| per
// axis, dimensionless, at listed frequencies (a calibration sheet), linear in frequency
// between rows and held at its end values outside them. Phase is not needed: the objective
// compares PSDs and RMS levels only.
//
// File: CSV, '#' starts a comment line; the first other line is the header
// `frequency_hz,AXIS,...` (axis names as the session's, e.g. x,y,z); then one row per
// frequency [Hz], strictly increasing, gains finite and >= 0.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace pdrig::compare {

struct SensorResponse {
  std::string source;                                  ///< the file, for messages
  std::vector<double> frequency_hz;                    ///< strictly increasing
  std::map<std::string, std::vector<double>> gain;     ///< |H| per axis, one per frequency
  bool empty() const { return frequency_hz.empty(); }
  bool has_axis(const std::string& axis) const { return gain.count(axis) > 0; }
  /// |H(f)|^2 of `axis` (which must be in the table).
  double power_gain(const std::string& axis, double f_hz) const;
};

/// Throws config::ConfigError naming the file and line for a missing file, a bad header,
/// a row of the wrong width, a value that is not a number, frequencies not strictly
/// increasing, a negative or non-finite gain, or fewer than one row.
SensorResponse load_sensor_response(const std::filesystem::path& file);

}  // namespace pdrig::compare
