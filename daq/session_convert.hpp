#pragma once
// Converts any SessionInput into a pdrig HDF5 session: the runs' samples are
// streamed block by block into one dataset per sensor, each run becoming the
// sample range it occupies. Atomic: on any error no output file appears.

#include <filesystem>
#include <functional>

#include "daq/session_input.hpp"

namespace pdrig::daq {

struct ConvertSummary {
  std::size_t runs = 0;
  std::int64_t frames = 0;
  std::uintmax_t bytes = 0;
};

/// progress(run_index, frames_so_far) is called after each block.
ConvertSummary convert_session(const SessionInput& input, const std::filesystem::path& out,
                               const std::function<void(std::size_t, std::int64_t)>& progress = {});

}  // namespace pdrig::daq
