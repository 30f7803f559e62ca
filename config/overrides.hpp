#pragma once
// Command-line overrides of a JSON configuration: `--set damper.stiffness_scale=0.01`.
// The value is parsed as JSON (numbers, booleans, arrays, objects, quoted strings) and
// taken as a plain string when it is not JSON. Every object on the path must exist, so
// a misspelt path is an error naming it; the last key may be new (the loader's finish()
// then rejects it if it is unknown). A path element that meets an array is a 0-based
// index into it (`gear_pair.transmission_error.0.amplitude_um`) and must exist. The value
// `null` removes the last key of the path, which must exist (`--set flexible_body=null`:
// the case without its FE body); an array element cannot be removed.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pdrig::config {

/// Applies "a.b.c=value" to `root`; `origin` names the configuration in errors.
/// Throws ConfigError.
void apply_override(nlohmann::json& root, const std::string& assignment, const std::string& origin);

void apply_overrides(nlohmann::json& root, const std::vector<std::string>& assignments, const std::string& origin);

}  // namespace pdrig::config
