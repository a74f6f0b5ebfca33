#pragma once
// The first rule a parameter struct breaks, in the struct's own words. Each parameter struct of the
// libraries validates itself, `bool IsValid(ParamError* error) const`: true when every rule holds;
// otherwise false, with *error (when not null) naming the field, its value and the rule broken. A library
// given invalid parameters throws UserError(error.Message()), e.g.
//   switch_time_sec = -1 must be non-negative
// and the scenario loader reports the same rule at the file's key, with the value as written:
//   config/x.yaml: controller.switch_time_sec = -1 must be non-negative
#include <array>
#include <string>

namespace mrvs {

struct ParamError {
  std::string field;  // the struct's field, e.g. "switch_time_sec"
  std::string value;  // its value as text (FormatDouble, FormatList)
  std::string rule;   // e.g. "must be non-negative"
  /// "<field> = <value> <rule>".
  std::string Message() const;
};

/// Describes a broken rule in *error (when not null) and returns false, so that an IsValid can end with
/// `return Broken(error, "model", model, "must be one of: ...");`.
bool Broken(ParamError* error, std::string field, std::string value, std::string rule);

// The common rules: each returns whether `value` keeps it, and describes it in *error when not (NaN
// keeps none of them).
bool CheckPositive(ParamError* error, const char* field, double value);                        // "must be positive"
bool CheckNonNegative(ParamError* error, const char* field, double value);                     // "must be non-negative"
bool CheckRange(ParamError* error, const char* field, double value, double lo, double hi);     // "must lie in [lo, hi]"
bool CheckRange(ParamError* error, const char* field, int value, int lo, int hi);              // "must lie in [lo, hi]"
bool CheckPositive(ParamError* error, const char* field, const std::array<double, 2>& value);  // both > 0
bool CheckNonNegative(ParamError* error, const char* field, const std::array<double, 2>& value);  // both >= 0

/// "[a, b]" of a pair, as FormatList.
std::string FormatPair(const std::array<double, 2>& value);

}  // namespace mrvs
