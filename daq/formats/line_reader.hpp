#pragma once
// LineReader: a text file line by line in fixed 64 KiB blocks, so memory stays bounded
// whatever the file size. Accepts LF, CRLF and bare CR endings and strips a UTF-8 BOM;
// refuses NUL bytes and lines over 1 MiB (not a text file). Internal to the text importer
// (daq/formats/text_source.hpp).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace pdrig::daq::detail {

class LineReader {
 public:
  /// Throws FormatError if `file` is a directory or cannot be opened.
  explicit LineReader(const std::filesystem::path& file);

  /// The next line without its terminator; false at the end of the file.
  bool next(std::string& line);

  /// 1-based number of the line last returned.
  std::uint64_t line_number() const { return line_no_; }
  /// False when the line last returned ended at the end of the file without a newline.
  bool had_newline() const { return had_newline_; }
  bool had_bom() const { return had_bom_; }

 private:
  bool fill();
  bool finish(std::string& line);

  std::string name_;
  std::ifstream in_;
  std::vector<char> buf_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  std::uint64_t line_no_ = 0;
  bool pending_cr_ = false;
  bool had_newline_ = true;
  bool had_bom_ = false;
};

}  // namespace pdrig::daq::detail
