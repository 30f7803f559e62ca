#pragma once
// JournalReader: reads the records of a session journal (daq/recorder/journal_format.hpp)
// in order, and stops at the first one that is not whole and valid (truncated, bad
// magic, unknown type, payload too large, CRC mismatch): the end of what reached the
// disk. end_reason() says which, valid_bytes() where. Not thread-safe.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "daq/recorder/journal_format.hpp"

namespace pdrig::daq::recorder {

struct JournalRecord {
  journal::RecordType type{};
  std::uint32_t sensor = 0;
  std::int64_t value = 0;
  std::uint32_t count = 0;
  std::vector<std::uint8_t> payload;
  std::uint64_t offset = 0;  ///< byte offset of the record in the journal
  std::string text() const { return {payload.begin(), payload.end()}; }
};

class JournalReader {
 public:
  /// Throws FormatError if the file cannot be opened.
  explicit JournalReader(const std::filesystem::path& file);
  /// The next valid record; false at the end of the valid records.
  bool next(JournalRecord& r);
  std::uint64_t valid_bytes() const { return valid_; }
  std::uint64_t file_bytes() const { return size_; }
  /// "end of journal", or the damage the reader stopped at (with its byte offset).
  const std::string& end_reason() const { return end_; }

 private:
  bool stop(const std::string& why);
  std::ifstream in_;
  std::uint64_t size_ = 0, valid_ = 0;
  std::string end_;
};

}  // namespace pdrig::daq::recorder
