#include "mrvs/common/param_error.h"

#include <utility>

#include <fmt/core.h>

#include "mrvs/common/format.h"

namespace mrvs {

std::string ParamError::Message() const { return field + " = " + value + " " + rule; }

bool Broken(ParamError* error, std::string field, std::string value, std::string rule) {
  if (error) *error = {std::move(field), std::move(value), std::move(rule)};
  return false;
}

bool CheckPositive(ParamError* error, const char* field, double value) {
  return value > 0.0 || Broken(error, field, FormatDouble(value), "must be positive");
}

bool CheckNonNegative(ParamError* error, const char* field, double value) {
  return value >= 0.0 || Broken(error, field, FormatDouble(value), "must be non-negative");
}

bool CheckRange(ParamError* error, const char* field, double value, double lo, double hi) {
  return (value >= lo && value <= hi) ||
         Broken(error, field, FormatDouble(value),
                fmt::format("must lie in [{}, {}]", FormatDouble(lo), FormatDouble(hi)));
}

bool CheckRange(ParamError* error, const char* field, int value, int lo, int hi) {
  return (value >= lo && value <= hi) ||
         Broken(error, field, fmt::format("{}", value), fmt::format("must lie in [{}, {}]", lo, hi));
}

bool CheckPositive(ParamError* error, const char* field, const std::array<double, 2>& value) {
  return (value[0] > 0.0 && value[1] > 0.0) || Broken(error, field, FormatPair(value), "must hold two positive values");
}

bool CheckNonNegative(ParamError* error, const char* field, const std::array<double, 2>& value) {
  return (value[0] >= 0.0 && value[1] >= 0.0) ||
         Broken(error, field, FormatPair(value), "must hold two non-negative values");
}

std::string FormatPair(const std::array<double, 2>& value) { return FormatList({value[0], value[1]}); }

}  // namespace mrvs
