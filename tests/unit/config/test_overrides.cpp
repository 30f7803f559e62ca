#include <gtest/gtest.h>

#include "config/overrides.hpp"
#include "config/params.hpp"

namespace {

using nlohmann::json;
using pdrig::config::apply_override;
using pdrig::config::ConfigError;

json sample() { return json::parse(R"({"damper": {"stiffness_scale": 1, "walls": {"length_m": 0.13}}, "name": "x"})"); }

TEST(Overrides, values_are_json_or_plain_strings) {
  json j = sample();
  apply_override(j, "damper.stiffness_scale=0.01", "case.json");
  apply_override(j, "damper.walls.length_m=[0, 0.0058]", "case.json");
  apply_override(j, "name=paper rig", "case.json");
  apply_override(j, "damper.new_key=true", "case.json");
  EXPECT_EQ(j["damper"]["stiffness_scale"], 0.01);
  EXPECT_EQ(j["damper"]["walls"]["length_m"], json::parse("[0, 0.0058]"));
  EXPECT_EQ(j["name"], "paper rig");
  EXPECT_EQ(j["damper"]["new_key"], true);
}

TEST(Overrides, null_removes_an_existing_key) {
  json j = sample();
  apply_override(j, "damper.walls=null", "case.json");
  EXPECT_FALSE(j["damper"].contains("walls"));
  EXPECT_EQ(j["damper"]["stiffness_scale"], 1);
  try {
    apply_override(j, "damper.walls=null", "case.json");
    FAIL() << "removing a missing key accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "case.json: --set damper.walls=null: no key damper.walls to remove in the configuration");
  }
}

TEST(Overrides, bad_paths_name_what_is_wrong) {
  json j = sample();
  auto message = [&](const std::string& a) {
    try {
      apply_override(j, a, "case.json");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("dampr.stiffness_scale=2"), "case.json: --set dampr.stiffness_scale: no key dampr in the configuration");
  EXPECT_EQ(message("damper.stiffness_scale.x=2"), "case.json: --set damper.stiffness_scale.x: damper.stiffness_scale is not an object");
  EXPECT_EQ(message("stiffness"), "case.json: --set stiffness: expected key.path=value");
  EXPECT_EQ(message("damper..x=1"), "case.json: --set damper..x=1: empty key in the path");
}

}  // namespace

namespace {

TEST(Overrides, array_elements_by_index) {
  json j = json::parse(R"({"gear_pair": {"transmission_error": [{"order": 1, "amplitude_um": 5}, {"order": 2, "amplitude_um": 2}]}})");
  apply_override(j, "gear_pair.transmission_error.1.amplitude_um=3.5", "case.json");
  EXPECT_EQ(j["gear_pair"]["transmission_error"][1]["amplitude_um"], 3.5);
  EXPECT_EQ(j["gear_pair"]["transmission_error"][0]["amplitude_um"], 5);
  apply_override(j, "gear_pair.transmission_error.0={\"order\": 3, \"amplitude_um\": 1}", "case.json");
  EXPECT_EQ(j["gear_pair"]["transmission_error"][0]["order"], 3);
  try {
    apply_override(j, "gear_pair.transmission_error.2.amplitude_um=1", "case.json");
    FAIL() << "index past the end accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "case.json: --set gear_pair.transmission_error.2.amplitude_um: "
                                     "gear_pair.transmission_error.2: expected a 0-based index below 2 into the array "
                                     "gear_pair.transmission_error");
  }
  EXPECT_THROW(apply_override(j, "gear_pair.transmission_error.x.order=1", "case.json"), ConfigError);
}

}  // namespace
