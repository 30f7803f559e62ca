#pragma once
// Fields of delimited text lines: comments, the delimiter, splitting, number cells and
// time-column header names, as daq/formats/text_source.hpp specifies them. Pure
// functions on string_views. Internal to the text importer.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdrig::daq::detail {

inline bool is_blank_char(char c) { return c == ' ' || c == '\t'; }

/// Without surrounding spaces and tabs, and without one pair of enclosing double quotes.
std::string_view trim(std::string_view s);

/// Blank lines and '#' / '%' comments carry no data.
bool is_comment_or_blank(std::string_view line);

/// ';' beats tab beats ',' beats whitespace; 0 stands for runs of spaces and tabs.
/// A tab between space-separated values ("1.5   2\t3") means whitespace too.
char detect_delimiter(std::string_view line);

/// "semicolon", "tab", "comma" or "whitespace".
std::string delimiter_name(char d);

/// The trimmed fields of `line` into `out` (cleared first); one empty field after a
/// trailing delimiter is dropped ("1;2;3;").
void split(std::string_view line, char delim, std::vector<std::string_view>& out);

enum class Cell { ok, empty, not_number, not_finite };

/// Parses a whole field as a number (decimal point, scientific notation, leading '+').
Cell parse_cell(std::string_view s, double& v);

/// A digit, or a sign or point followed by a digit or point: "0,5" and "1e" count,
/// "a1" and "nan" do not. Decides whether the first line is a header.
bool starts_like_number(std::string_view f);

/// Lower case, spaces and tabs removed (header names compared loosely).
std::string lower_without_spaces(std::string_view s);

/// Seconds per unit of a header name that denotes time ("Time [s]", "t_ms", ...), else none.
std::optional<double> time_header_scale(std::string_view name);

}  // namespace pdrig::daq::detail
