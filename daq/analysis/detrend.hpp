#pragma once
// Trend removal choices shared by Welch segments and whole-run statistics, with the
// meaning of scipy.signal.detrend: constant = subtract the mean, linear = subtract
// the least-squares straight line (fitted against the sample index).

#include <string_view>

namespace pdrig::daq {

enum class Detrend { none, constant, linear };

/// "none" | "constant" | "linear"; throws std::invalid_argument naming the bad
/// name and listing the valid ones.
Detrend parse_detrend(std::string_view name);
std::string_view detrend_name(Detrend d);

}  // namespace pdrig::daq
