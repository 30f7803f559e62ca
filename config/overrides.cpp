#include "config/overrides.hpp"

#include "config/params.hpp"

namespace pdrig::config {

void apply_override(nlohmann::json& root, const std::string& assignment, const std::string& origin) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(origin + ": --set " + assignment + ": expected key.path=value");
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;
  nlohmann::json* node = &root;
  std::size_t start = 0;
  for (;;) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) throw ConfigError(origin + ": --set " + assignment + ": empty key in the path");
    const std::string here = path.substr(0, dot);
    if (node->is_array()) {  // an element of an array by its 0-based index, e.g. transmission_error.0
      const bool digits = key.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || key.size() > 9 || std::stoul(key) >= node->size())
        throw ConfigError(origin + ": --set " + path + ": " + here + ": expected a 0-based index below " +
                          std::to_string(node->size()) + " into the array " + path.substr(0, start ? start - 1 : 0));
      node = &(*node)[std::stoul(key)];
      if (dot == std::string::npos) {
        *node = value;
        return;
      }
      start = dot + 1;
      continue;
    }
    if (!node->is_object())
      throw ConfigError(origin + ": --set " + path + ": " + path.substr(0, start ? start - 1 : 0) + " is not an object");
    if (dot == std::string::npos) {
      if (!value.is_null()) {
        (*node)[key] = value;
      } else if (node->erase(key) == 0) {  // null removes an existing key
        throw ConfigError(origin + ": --set " + path + "=null: no key " + here + " to remove in the configuration");
      }
      return;
    }
    if (!node->contains(key))
      throw ConfigError(origin + ": --set " + path + ": no key " + here + " in the configuration");
    node = &(*node)[key];
    start = dot + 1;
  }
}

void apply_overrides(nlohmann::json& root, const std::vector<std::string>& assignments, const std::string& origin) {
  for (const auto& a : assignments) apply_override(root, a, origin);
}

}  // namespace pdrig::config
