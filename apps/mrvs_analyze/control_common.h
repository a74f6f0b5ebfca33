#pragma once
// What the control subcommands of mrvs_analyze share: designing from the scenario (errors named after
// its file) and writing matrices and poles into JSON.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrvs/control/design.h"
#include "mrvs/io/json.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::apps {

/// The design of `controller` (the scenario's own, or a variant of it) for the scenario's plant and
/// timing. A design that cannot be built is a UserError "<file>: <reason>".
control::ControllerDesign DesignFor(const scenario::Scenario& s, const control::ControllerParams& controller);

/// The scenario's controller with another type (and optionally other harmonics).
control::ControllerParams WithType(const scenario::Scenario& s, control::ControllerType type);

io::Json MatrixJson(const Eigen::MatrixXd& m);  // array of rows
io::Json VectorJson(const Eigen::VectorXd& v);
/// Poles z with their continuous-time equivalents s = ln(z) / Ty: [{re, im, abs, s_re, s_im}, ...].
io::Json PolesJson(const std::vector<std::complex<double>>& z, double output_period_sec);
/// A Gopinath observer's matrices and poles.
io::Json ObserverJson(const control::GopinathObserver& o, double output_period_sec);
/// Every matrix of one observer-based design (lifting, F_p, F_d, observer, controller, poles).
io::Json DesignJson(const control::ObserverFeedbackDesign& d);

/// A frequency grid: `points` log-spaced from f_min to f_max, plus `extra` (each kept once), sorted.
std::vector<double> FrequencyGrid(double f_min_hz, double f_max_hz, int points, const std::vector<double>& extra);

}  // namespace mrvs::apps
