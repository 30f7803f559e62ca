#include "config/params.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace pdrig::config {

using nlohmann::json;

namespace {

std::string show(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace

Params::Params(std::shared_ptr<const json> root, const json* node, std::string origin,
               std::string prefix)
    : root_(std::move(root)), node_(node), origin_(std::move(origin)), prefix_(std::move(prefix)) {}

Params Params::load_file(const std::filesystem::path& file) {
  return from_json(load_json_file(file), file.string());
}

json load_json_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot open configuration file");
  json j;
  try {
    j = json::parse(in, nullptr, true, /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    // nlohmann reports a byte offset; give the line and column too.
    std::ifstream again(file);
    std::string text((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw ConfigError(file.string() + ":" + std::to_string(line) + ":" + std::to_string(col) +
                      ": invalid JSON (" + e.what() + ")");
  }
  return j;
}

Params Params::from_json(json object, std::string origin) {
  if (!object.is_object()) throw ConfigError(origin + ": expected a JSON object at top level");
  auto root = std::make_shared<const json>(std::move(object));
  const json* node = root.get();
  return Params(std::move(root), node, std::move(origin), "");
}

std::string Params::where(std::string_view key) const {
  return origin_ + ": " + prefix_ + std::string(key);
}

bool Params::has(std::string_view key) const { return node_->contains(key); }

const json* Params::find(std::string_view key) const {
  auto it = node_->find(key);
  if (it == node_->end()) return nullptr;
  used_.insert(std::string(key));
  return &*it;
}

const json& Params::get(std::string_view key) const {
  const json* v = find(key);
  if (!v) throw ConfigError(where(key) + ": required key is missing");
  return *v;
}

void Params::fail(std::string_view key, std::string_view expected) const {
  auto it = node_->find(key);
  std::string value = it == node_->end() ? std::string("(missing)") : show(*it);
  throw ConfigError(where(key) + " = " + value + ": " + std::string(expected));
}

double Params::number(std::string_view key) const {
  const json& v = get(key);
  if (!v.is_number()) fail(key, "expected a number");
  double d = v.get<double>();
  if (!std::isfinite(d)) fail(key, "expected a finite number");
  return d;
}

double Params::number_or(std::string_view key, double fallback) const {
  return has(key) ? number(key) : (find(key), fallback);
}

double Params::number_in(std::string_view key, double lo, double hi, bool lo_open,
                         bool hi_open) const {
  double d = number(key);
  bool ok = (lo_open ? d > lo : d >= lo) && (hi_open ? d < hi : d <= hi);
  if (!ok) {
    std::ostringstream os;
    os << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    fail(key, os.str());
  }
  return d;
}

double Params::positive(std::string_view key) const {
  double d = number(key);
  if (!(d > 0)) fail(key, "must be > 0");
  return d;
}

long long Params::integer(std::string_view key) const {
  const json& v = get(key);
  if (v.is_number_integer()) return v.get<long long>();
  if (v.is_number_float()) {
    double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15) return static_cast<long long>(d);
  }
  fail(key, "expected an integer");
}

long long Params::integer_in(std::string_view key, long long lo, long long hi) const {
  long long i = integer(key);
  if (i < lo || i > hi)
    fail(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return i;
}

std::string Params::text(std::string_view key) const {
  const json& v = get(key);
  if (!v.is_string()) fail(key, "expected a string");
  return v.get<std::string>();
}

std::string Params::text_or(std::string_view key, std::string fallback) const {
  return has(key) ? text(key) : std::move(fallback);
}

std::string Params::choice(std::string_view key, const std::vector<std::string>& allowed) const {
  std::string s = text(key);
  for (const auto& a : allowed)
    if (a == s) return s;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "expected one of " + list);
}

std::string Params::choice_or(std::string_view key, const std::vector<std::string>& allowed,
                              std::string fallback) const {
  return has(key) ? choice(key, allowed) : std::move(fallback);
}

bool Params::flag_or(std::string_view key, bool fallback) const {
  const json* v = find(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "expected true or false");
  return v->get<bool>();
}

std::vector<double> Params::numbers(std::string_view key) const {
  const json& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const auto& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      fail(key, "expected an array of finite numbers");
    out.push_back(e.get<double>());
  }
  return out;
}

std::vector<std::string> Params::texts(std::string_view key) const {
  const json& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : v) {
    if (e.is_string())
      out.push_back(e.get<std::string>());
    else if (e.is_number_integer())
      out.push_back(std::to_string(e.get<long long>()));
    else
      fail(key, "expected an array of strings or integers");
  }
  return out;
}

Params Params::child(std::string_view key) const {
  const json& v = get(key);
  if (!v.is_object()) fail(key, "expected an object");
  return Params(root_, &v, origin_, prefix_ + std::string(key) + ".");
}

std::optional<Params> Params::optional_child(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<Params> Params::children(std::string_view key) const {
  const json& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of objects");
  std::vector<Params> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::string path = prefix_ + std::string(key) + "[" + std::to_string(i) + "]";
    if (!v[i].is_object())
      throw ConfigError(origin_ + ": " + path + " = " + show(v[i]) + ": expected an object");
    out.push_back(Params(root_, &v[i], origin_, path + "."));
  }
  return out;
}

void Params::finish() const {
  std::string unknown;
  for (auto it = node_->begin(); it != node_->end(); ++it)
    if (!used_.count(it.key())) unknown += (unknown.empty() ? "" : ", ") + prefix_ + it.key();
  if (!unknown.empty()) throw ConfigError(origin_ + ": unknown key(s) " + unknown);
}

}  // namespace pdrig::config
