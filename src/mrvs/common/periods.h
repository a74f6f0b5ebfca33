#pragma once
// The two roundings of a time span to a count of periods, for spans and periods given in decimal seconds
// (0.04 / 0.001 is 39.99999999999999 in binary): every count of frames, arm steps or input slots in mrvs
// comes from one of these, and the rule that makes a span a whole multiple of a period.
#include <algorithm>
#include <cmath>

namespace mrvs {

/// Whether `period_sec` divides `span_sec`: span / period within 1e-9 (relative) of a whole number >= 1
/// (0.04 / 0.01 is 4 only up to round-off). Any ratio is safe, also one far beyond the int range.
inline bool Divides(double period_sec, double span_sec) {
  const double r = span_sec / period_sec;
  return std::round(r) >= 1.0 && std::fabs(r - std::round(r)) < 1e-9 * std::max(1.0, r);
}

/// The whole periods in `span_sec`, a span that is a whole multiple of `period_sec` (as the scenario's
/// rules require of the run's duration and of every period that divides another): span / period rounded
/// to the nearest integer.
inline int WholePeriods(double span_sec, double period_sec) {
  return static_cast<int>(std::lround(span_sec / period_sec));
}

/// The least n with n periods >= `span_sec`, allowing the span to exceed n periods by 1e-9 of a period
/// (decimal seconds): the periods that cover a span, or the index of the first instant of the period grid
/// at or after a time.
inline int PeriodsCovering(double span_sec, double period_sec) {
  return static_cast<int>(std::ceil(span_sec / period_sec - 1e-9));
}

}  // namespace mrvs
