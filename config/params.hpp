#pragma once
// Params: a JSON object that remembers where it came from (file and key path),
// so that every validation error can name the file, the key, the value and what
// was expected. Getters mark keys as used; finish() rejects the keys nobody read,
// which is how misspelt options are caught instead of silently ignored.

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace pdrig::config {

/// Invalid configuration or command-line input; what() names file, key, value, expectation.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a JSON file; syntax errors name the file, line and column.
nlohmann::json load_json_file(const std::filesystem::path& file);

class Params {
 public:
  /// Parses a JSON file; syntax errors name the file, line and column.
  static Params load_file(const std::filesystem::path& file);
  /// Wraps an in-memory object; `origin` names it in errors (e.g. "--run option").
  static Params from_json(nlohmann::json object, std::string origin);

  const std::string& origin() const { return origin_; }
  /// "file: a.b.key" for messages.
  std::string where(std::string_view key) const;
  bool has(std::string_view key) const;

  double number(std::string_view key) const;
  double number_or(std::string_view key, double fallback) const;
  /// number that must satisfy lo <= v <= hi (lo_open/hi_open make the bound strict).
  double number_in(std::string_view key, double lo, double hi, bool lo_open = false,
                   bool hi_open = false) const;
  double positive(std::string_view key) const;
  long long integer(std::string_view key) const;
  long long integer_in(std::string_view key, long long lo, long long hi) const;
  std::string text(std::string_view key) const;
  std::string text_or(std::string_view key, std::string fallback) const;
  /// text restricted to a set of words.
  std::string choice(std::string_view key, const std::vector<std::string>& allowed) const;
  std::string choice_or(std::string_view key, const std::vector<std::string>& allowed,
                        std::string fallback) const;
  bool flag_or(std::string_view key, bool fallback) const;
  std::vector<double> numbers(std::string_view key) const;
  /// Array of strings; integers are accepted and converted ("channels": [2, 3, 4]).
  std::vector<std::string> texts(std::string_view key) const;

  Params child(std::string_view key) const;
  std::optional<Params> optional_child(std::string_view key) const;
  /// An array whose elements are objects, each wrapped with its index in the path.
  std::vector<Params> children(std::string_view key) const;

  /// Throws ConfigError listing every key of this object that no getter asked for.
  void finish() const;

  /// Throws a ConfigError "<where(key)> = <value>: <expected>".
  [[noreturn]] void fail(std::string_view key, std::string_view expected) const;

 private:
  Params(std::shared_ptr<const nlohmann::json> root, const nlohmann::json* node,
         std::string origin, std::string prefix);
  const nlohmann::json& get(std::string_view key) const;  // required, marks used
  const nlohmann::json* find(std::string_view key) const;  // optional, marks used

  std::shared_ptr<const nlohmann::json> root_;  // keeps node_ alive
  const nlohmann::json* node_;
  std::string origin_;
  std::string prefix_;  // "a.b." for nested objects
  mutable std::set<std::string, std::less<>> used_;
};

}  // namespace pdrig::config
