#include "app/server/log.hpp"

#include <cstdio>

#include "config/params.hpp"
#include "daq/recording_writer.hpp"

namespace pdrig::app::server {

namespace {
const char* name(Level l) {
  switch (l) {
    case Level::debug: return "debug";
    case Level::info: return "info";
    case Level::warn: return "warn";
    case Level::error: return "error";
  }
  return "?";
}
std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      q += ' ';
      continue;
    }
    q += c;
  }
  return q + "\"";
}
}  // namespace

void Logger::log(Level level, const std::string& component, const std::string& message) {
  if (level < min_) return;
  const std::string line = daq::format_utc(daq::utc_now_ns()) + " level=" + name(level) + " comp=" + component +
                           " msg=" + quote(message) + "\n";
  std::lock_guard lock(mutex_);
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
}

void Logger::limited(Level level, const std::string& key, const std::string& component, const std::string& message) {
  std::uint64_t n;
  {
    std::lock_guard lock(mutex_);
    n = ++seen_[key];
    if (seen_.size() > 10000) seen_.clear();  // bounded memory under a flood of distinct keys
  }
  if (n <= 10 || n % 1000 == 0)
    log(level, component, message + (n > 10 ? " (" + std::to_string(n) + " times)" : ""));
}

Level parse_level(const std::string& t) {
  if (t == "debug") return Level::debug;
  if (t == "info") return Level::info;
  if (t == "warn") return Level::warn;
  if (t == "error") return Level::error;
  throw config::ConfigError("--log-level = " + t + ": expected debug, info, warn or error");
}

}  // namespace pdrig::app::server
