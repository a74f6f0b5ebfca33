#include "mrvs/scenario/keys.h"

#include <algorithm>
#include <cctype>

#include <fmt/core.h>

#include "mrvs/common/format.h"

namespace mrvs::scenario::rules {

std::string Positive::operator()(double v) const { return v > 0 ? "" : "must be positive"; }

std::string PositiveInteger::operator()(int v) const { return v >= 1 ? "" : "must be a positive integer"; }

std::string NonNegative::operator()(double v) const { return v >= 0 ? "" : "must be non-negative"; }

std::string InRange::operator()(double v) const {
  return v >= lo && v <= hi ? "" : fmt::format("must lie in [{}, {}]", FormatDouble(lo), FormatDouble(hi));
}

std::string AtMost::operator()(double v) const {
  return v <= hi ? "" : fmt::format("must be at most {}", FormatDouble(hi));
}

std::string TooManyEntries(size_t entries, size_t n) {
  return fmt::format("must list at most {} entries (it lists {})", n, entries);
}

std::string Name(const std::string& name) {
  if (name.size() > limits::kMaxNameChars)
    return fmt::format("must be at most {} characters long (it names the output folder)", limits::kMaxNameChars);
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  return ok ? "" : "must use only letters, digits, '_', '-' and '.' (it names the output folder)";
}

}  // namespace mrvs::scenario::rules
