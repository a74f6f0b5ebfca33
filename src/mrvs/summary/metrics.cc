#include "mrvs/summary/metrics.h"

#include <algorithm>
#include <cmath>

#include "mrvs/io/csv.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::summary {

ErrorMetrics ComputeErrorMetrics(const ErrorSamples& e, double T0, double switch_instant_sec) {
  ErrorMetrics m;
  const size_t n = e.t_sec.size();
  if (n == 0) return m;
  auto norm = [&](size_t i) { return std::hypot(e.e_x[i], e.e_y[i]); };
  const double t_end = e.t_sec.back();
  double sx = 0, sy = 0;
  size_t count = 0;
  for (size_t i = 0; i < n; ++i) {
    m.peak_error_m = std::max(m.peak_error_m, norm(i));
    if (e.t_sec[i] >= t_end - T0 - 1e-9) {
      sx += e.e_x[i] * e.e_x[i];
      sy += e.e_y[i] * e.e_y[i];
      m.steady_max_m = std::max(m.steady_max_m, norm(i));
      ++count;
    }
  }
  m.steady_rms_x_m = std::sqrt(sx / count);
  m.steady_rms_y_m = std::sqrt(sy / count);
  m.steady_rms_m = std::sqrt((sx + sy) / count);
  m.initial_error_m = norm(0);
  m.settle_band_m = std::max(2.0 * m.steady_max_m, 1e-3);
  for (size_t i = n; i-- > 0;)
    if (norm(i) > m.settle_band_m) {
      m.settle_time_sec = e.t_sec[i];
      break;
    }
  // A band that the steady state sets (above the 1 mm floor) and that holds the peak too: the error never
  // came down from its peak into a band around its end, so there is no settling to tell (not 0).
  if (m.settle_band_m > 1e-3 && m.peak_error_m <= m.settle_band_m) m.settle_time_sec = std::nan("");
  if (switch_instant_sec >= 0) {
    m.switch_instant_sec = switch_instant_sec;
    for (size_t i = 0; i < n; ++i) {
      const double t = e.t_sec[i];
      if (t >= m.switch_instant_sec - T0 - 1e-9 && t <= m.switch_instant_sec + 1e-9)
        m.error_at_switch_m = std::max(m.error_at_switch_m, norm(i));
      if (t > m.switch_instant_sec + 1e-9) m.peak_after_switch_m = std::max(m.peak_after_switch_m, norm(i));
    }
    m.settle_after_switch_sec =
        std::isnan(m.settle_time_sec) ? std::nan("") : std::max(0.0, m.settle_time_sec - m.switch_instant_sec);
  }
  return m;
}

ErrorSamples ReadErrorSamples(const std::string& errors_csv) {
  std::vector<std::vector<double>> c =
      io::ReadCsvColumns(errors_csv, {column::kTime, column::kErrorX, column::kErrorY});
  return {std::move(c[0]), std::move(c[1]), std::move(c[2])};
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  if (v.size() % 2) return v[k];
  const double hi = v[k];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<long>(k)));
}

double InterpolateAt(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (t.empty()) return std::nan("");
  if (at <= t.front()) return v.front();
  if (at >= t.back()) return v.back();
  const size_t hi = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  const double w = (at - t[hi - 1]) / (t[hi] - t[hi - 1]);
  return v[hi - 1] + w * (v[hi] - v[hi - 1]);
}

}  // namespace mrvs::summary
