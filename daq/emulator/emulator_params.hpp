#pragma once
// Reading an EmulatorConfig from JSON (config::Params), for the commands that generate
// the sample session or feed the daemon. Keys are the EmulatorConfig field names:
//   {"speed_rpm": 600, "filling_rate": 0.88, "seed": 7, "sample_rate_hz": 6400,
//    "frame_count": 8192, "rig": {"name": "...", "driver_teeth": 30, "driven_teeth": 90},
//    "mesh_axis_gains": [1, 0.8, 0.2], ..., "damper": {"peak_depth": 0.62, ...}}
// speed_rpm and filling_rate are required (they name the test point); every other key
// falls back to the documented default in bench_emulator.hpp / damper_model.hpp.

#include "config/params.hpp"
#include "daq/emulator/bench_emulator.hpp"

namespace pdrig::daq {

/// Reads and validates; errors name the file, the key path, the value and what was
/// expected. Calls finish() on `params` (and its rig/damper children), so misspelt keys
/// are rejected: pass the object that holds only emulator keys.
EmulatorConfig read_emulator_config(const config::Params& params);

}  // namespace pdrig::daq
