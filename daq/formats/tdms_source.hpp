#pragma once
// Importing NI TDMS files (daq/formats/tdms.hpp) into sessions.
//
// Runs: every TDMS group holding numeric channels with data is one run (test point),
// labelled by its name; its properties "speed_rpm" and "filling_rate" (numbers), when
// present, give the operating point (the command line's --speed-rpm / --fill win).
// Channels: the group's numeric channels in file order, split into sensors of up
// to 3 axes like any multi-channel file (daq/formats/channel_groups.hpp: 4 -> 2+2),
// or chosen by name with --channels (groups separated by '/'); every group of the
// file must have the chosen channels.
// Rate: each channel's "wf_increment" property (s per sample, as LabVIEW waveforms
// write it) gives 1 / increment; channels of one sensor must agree (1e-9); --rate is
// required without it and must agree within 0.1 % with it. Values per channel must be
// equal in number within a sensor.
// Unit: the channels' "unit_string" property (else "NI_UnitDescription"), equal within
// a sensor, else "unknown"; --unit/--sensitivity recalibrate as for other files.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "daq/formats/import_options.hpp"
#include "daq/formats/tdms.hpp"
#include "daq/sample_source.hpp"

namespace pdrig::daq {

struct TdmsRun {
  std::string label;
  std::size_t sensor = 0;          ///< sensor number within the file (channel group g)
  double speed_rpm, filling_rate;  ///< NaN when the group does not say
  std::vector<std::size_t> channels;  ///< indexes into TdmsFile::channels, axis order
  SourceInfo info;
};

struct TdmsImport {
  std::shared_ptr<const TdmsFile> file;
  std::vector<TdmsRun> runs;  ///< group order, then sensor order
  std::size_t sensors = 0;    ///< sensors per group
  ImportOptions opts;
};

TdmsImport plan_tdms_import(const std::filesystem::path& file, const ImportOptions& opts);
std::unique_ptr<SampleSource> open_tdms_run(const TdmsImport& t, std::size_t i);
/// A TDMS file holding exactly one run and sensor (for open_recorded_file).
std::unique_ptr<SampleSource> open_tdms(const std::filesystem::path& file, const ImportOptions& opts);

}  // namespace pdrig::daq
