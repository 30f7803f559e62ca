#pragma once
// The HDF5 result file of `pdrig dem` (layout and units: docs/dem-config.md, "Result file").

#include <string>

#include "sim/dem/scenario.hpp"

namespace pdrig::app {

/// Writes the run `r` of scenario `s` to `path` (replacing it): root attributes, time
/// series, particle histories and contact history. String attributes are fixed-length
/// (format since the first version). Written under a hidden name (.NAME.partial) in the same
/// folder and renamed when complete. Throws daq::FormatError naming the file and the object
/// when an HDF5 call fails, and then leaves no partial file and any earlier `path` as it was.
void write_dem_result(const std::string& path, const sim::dem::Scenario& s, const sim::dem::DemResult& r,
                      const std::string& config_file);

}  // namespace pdrig::app
