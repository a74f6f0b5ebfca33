#pragma once
// Number formatting shared by error messages, CSV and JSON writers.
#include <string>
#include <vector>

namespace mrvs {

/// Shortest text that reads back to the same double ("0.04", "1e-05", "900").
std::string FormatDouble(double value);
/// "[a, b, c]" with FormatDouble for each element.
std::string FormatList(const std::vector<double>& values);

}  // namespace mrvs
