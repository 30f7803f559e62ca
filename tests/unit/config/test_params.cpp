#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/params.hpp"

using pdrig::config::ConfigError;
using pdrig::config::Params;

namespace {

Params make(const char* text) { return Params::from_json(nlohmann::json::parse(text), "case.json"); }

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Params, reads_typed_values_with_nested_paths) {
  Params p = make(R"({"a": 2.5, "n": 3, "s": "hann", "b": {"c": true}})");
  EXPECT_DOUBLE_EQ(p.number("a"), 2.5);
  EXPECT_EQ(p.integer("n"), 3);
  EXPECT_EQ(p.choice("s", {"hann", "hamming"}), "hann");
  EXPECT_TRUE(p.child("b").flag_or("c", false));
  EXPECT_NO_THROW(p.finish());
}

TEST(Params, error_names_file_key_value_and_expectation) {
  Params p = make(R"({"welch": {"overlap": 1.5}})");
  std::string msg = error_of([&] { p.child("welch").number_in("overlap", 0, 1, false, true); });
  EXPECT_EQ(msg, "case.json: welch.overlap = 1.5: must be in [0, 1)");
}

TEST(Params, rejects_unknown_keys) {
  Params p = make(R"({"window": "hann", "windw": "hamming"})");
  p.text("window");
  std::string msg = error_of([&] { p.finish(); });
  EXPECT_NE(msg.find("unknown key(s) windw"), std::string::npos) << msg;
}

TEST(Params, missing_required_key_is_named) {
  Params p = make(R"({"runs": [{"file": "a.csv"}]})");
  auto runs = p.children("runs");
  std::string msg = error_of([&] { runs[0].number("speed_rpm"); });
  EXPECT_EQ(msg, "case.json: runs[0].speed_rpm: required key is missing");
}

TEST(Params, wrong_type_is_rejected) {
  Params p = make(R"({"nperseg": "big", "n": 2.5})");
  EXPECT_NE(error_of([&] { p.integer("nperseg"); }).find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of([&] { p.integer("n"); }).find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of([&] { p.choice("nperseg", {"a"}); }).find("expected one of a"), std::string::npos);
}

TEST(Params, invalid_json_reports_line) {
  auto dir = std::filesystem::temp_directory_path() / "pdrig_test_params";
  std::filesystem::create_directories(dir);
  auto file = dir / "bad.json";
  {
    std::ofstream(file) << "{\n  \"a\": 1,\n  \"b\": ,\n}\n";
  }
  std::string msg = error_of([&] { Params::load_file(file); });
  EXPECT_NE(msg.find("bad.json:3:"), std::string::npos) << msg;
  std::filesystem::remove_all(dir);
}
