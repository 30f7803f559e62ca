#include "daq/formats/open_file.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>

namespace pdrig::daq {

namespace {

using Opener = std::unique_ptr<SampleSource> (*)(const std::filesystem::path&,
                                                 const ImportOptions&);

struct FormatRow {
  std::string_view name;  ///< an opts.format value
  std::string_view extensions;  ///< space-separated, lower case, with the dot
  Opener open;  ///< nullptr: HDF5, left to the caller
};

// One row per format.
constexpr FormatRow formats[] = {
    {"csv", ".csv .tsv .txt .dat", &open_text},
    {"text", "", &open_text},
    {"mat", ".mat", &open_mat},
    {"wav", ".wav", &open_wav},
    {"uff58", ".uff .unv .uf", &open_uff},
    {"tdms", ".tdms", &open_tdms},
    {"hdf5", ".h5 .hdf5", nullptr},
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool lists(std::string_view extensions, std::string_view ext) {
  std::size_t start = 0;
  while (start < extensions.size()) {
    std::size_t end = extensions.find(' ', start);
    if (end == std::string_view::npos) end = extensions.size();
    if (extensions.substr(start, end - start) == ext) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

std::unique_ptr<SampleSource> open_recorded_file(const std::filesystem::path& file,
                                                 const ImportOptions& opts) {
  const std::string format = lower(opts.format);
  if (format.empty() || format == "auto") {
    const std::string ext = lower(file.extension().string());
    for (const FormatRow& row : formats)
      if (!ext.empty() && lists(row.extensions, ext))
        return row.open ? row.open(file, opts) : nullptr;
    throw FormatError(file.string() + ": unknown file type \"" + ext +
                      "\": expected .csv, .tsv, .txt, .dat, .mat, .wav, .uff, .unv, .tdms, .h5 or .hdf5, or give "
                      "--format csv|mat|wav|uff58|tdms|hdf5");
  }
  for (const FormatRow& row : formats)
    if (row.name == format) return row.open ? row.open(file, opts) : nullptr;
  throw FormatError(file.string() + ": unknown --format \"" + opts.format +
                    "\": expected auto, csv, text, mat, wav, uff58, tdms or hdf5");
}

}  // namespace pdrig::daq
