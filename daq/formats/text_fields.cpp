#include "daq/formats/text_fields.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace pdrig::daq::detail {

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank_char(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank_char(s.back())) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

bool is_comment_or_blank(std::string_view line) {
  for (char c : line) {
    if (is_blank_char(c)) continue;
    return c == '#' || c == '%';
  }
  return true;
}

char detect_delimiter(std::string_view line) {
  for (char d : {';', '\t', ','}) {
    if (line.find(d) == std::string_view::npos) continue;
    if (d != '\t') return d;
    std::size_t start = 0;
    for (;;) {
      const std::size_t p = line.find('\t', start);
      const std::string_view field = trim(line.substr(start, p == std::string_view::npos ? p : p - start));
      if (field.find(' ') != std::string_view::npos) return 0;
      if (p == std::string_view::npos) return d;
      start = p + 1;
    }
  }
  return 0;
}

std::string delimiter_name(char d) {
  switch (d) {
    case ';': return "semicolon";
    case '\t': return "tab";
    case ',': return "comma";
    default: return "whitespace";
  }
}

void split(std::string_view line, char delim, std::vector<std::string_view>& out) {
  out.clear();
  if (delim == 0) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank_char(line[i])) ++i;
      if (i == line.size()) break;
      std::size_t j = i;
      while (j < line.size() && !is_blank_char(line[j])) ++j;
      out.push_back(trim(line.substr(i, j - i)));
      i = j;
    }
    return;
  }
  std::size_t start = 0;
  for (;;) {
    const std::size_t p = line.find(delim, start);
    if (p == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      break;
    }
    out.push_back(trim(line.substr(start, p - start)));
    start = p + 1;
  }
  if (out.size() > 1 && out.back().empty()) out.pop_back();  // "1;2;3;"
}


Cell parse_cell(std::string_view s, double& v) {
  if (s.empty()) return Cell::empty;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+' && e - b > 1 && b[1] != '-' && b[1] != '+') ++b;  // from_chars rejects '+'
  auto r = std::from_chars(b, e, v);
  if (r.ec == std::errc::result_out_of_range && r.ptr == e) {
    // Overflow (1e999) or underflow (1e-999): strtod tells which.
    v = std::strtod(std::string(b, e).c_str(), nullptr);
    return std::isfinite(v) ? Cell::ok : Cell::not_finite;
  }
  if (r.ec != std::errc() || r.ptr != e) return Cell::not_number;
  return std::isfinite(v) ? Cell::ok : Cell::not_finite;
}

bool starts_like_number(std::string_view f) {
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (f.empty()) return false;
  if (digit(f[0])) return true;
  if (f[0] == '+' || f[0] == '-' || f[0] == '.')
    return f.size() > 1 && (digit(f[1]) || (f[1] == '.' && f[0] != '.'));
  return false;
}

std::string lower_without_spaces(std::string_view s) {
  std::string out;
  for (char c : s)
    if (!is_blank_char(c)) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::optional<double> time_header_scale(std::string_view name) {
  const std::string n = lower_without_spaces(name);
  std::string_view rest(n);
  if (rest.starts_with("time"))
    rest.remove_prefix(4);
  else if (rest.starts_with("t"))
    rest.remove_prefix(1);
  else
    return std::nullopt;
  if (rest.empty()) return 1.0;
  std::string_view unit;
  if ((rest.front() == '[' && rest.back() == ']') || (rest.front() == '(' && rest.back() == ')')) {
    if (rest.size() < 3) return std::nullopt;
    unit = rest.substr(1, rest.size() - 2);
  } else if (rest.front() == '_' || rest.front() == '/') {
    unit = rest.substr(1);
  } else {
    return std::nullopt;
  }
  if (unit == "s" || unit == "sec") return 1.0;
  if (unit == "ms") return 1e-3;
  if (unit == "us" || unit == "\xC2\xB5s" || unit == "\xCE\xBCs") return 1e-6;  // µs, μs
  return std::nullopt;
}

}  // namespace pdrig::daq::detail
