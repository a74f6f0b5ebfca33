// mrvs_analyze design: the scenario's controller designed for one workspace axis (docs/CONTROL.md):
// DIR/design.json with the lifted matrices (eqs (4)-(7)), F_p, F_d (eq (22)), the Gopinath observer
// (eqs (15)-(16)), the controller in state-space form (eq (23), generalised for the measurement delay),
// the closed-loop poles, and for the feedforward controller its estimator and switch; DIR/design.png
// (the poles in the z-plane).
#include <string>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/visual_axis.h"
#include "mrvs/io/json.h"
#include "mrvs/io/plot.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

int Run(const cli::Args& args) {
  const scenario::Scenario s = LoadScenario(args);
  const control::ControllerDesign d = DesignFor(s, s.controller);
  const std::string dir = OutputDir(args, s);
  WriteScenarioFile(dir, args, s);
  const double Ty = s.timing.output_period_sec;
  const control::ObserverFeedbackDesign& fb = d.feedforward ? d.feedforward->c2 : *d.feedback;

  io::Json root = io::Json::object();
  root["scenario"] = s.name;
  root["scenario_file"] = s.file;
  root["scenario_hash"] = s.resolved_hash;
  root["provenance"] = Provenance(args, s);
  root["controller"] = control::ControllerTypeName(s.controller.type);
  const control::ContinuousSystem e = control::AxisErrorSystem(s.plant);
  io::Json plant = io::Json::object();
  plant["model"] = s.plant.model;
  plant["kp"] = s.plant.kp;
  plant["kd"] = s.plant.kd;
  plant["error_system"] = io::Json{{"A_cp", MatrixJson(e.A)},
                                   {"b_cp", VectorJson(e.b)},
                                   {"c_cp", VectorJson(e.c.transpose())},
                                   {"state", "[e, de/dt], e = X_o - X_c, input u - d (eqs (8)-(9))"}};
  root["plant"] = plant;
  root["timing"] = io::Json{{"output_period_sec", Ty},
                            {"input_period_sec", s.timing.input_period_sec},
                            {"measurement_delay_sec", s.timing.measurement_delay_sec},
                            {"N", fb.N()},
                            {"M", fb.timing.M()},
                            {"mu", io::Json(fb.timing.mu)},
                            {"nu", io::Json(fb.timing.nu)}};
  root["design"] = DesignJson(fb);
  if (d.feedforward) {
    const control::FeedforwardDesign& f = *d.feedforward;
    io::Json ff = io::Json::object();
    ff["F_d_full"] = MatrixJson(f.F_d_full);
    ff["F_dh"] = MatrixJson(f.F_dh);
    ff["A_dd"] = MatrixJson(f.A_dd);
    ff["harmonic_offset"] = f.harmonic_offset;
    ff["switch_time_sec"] = f.switch_time_sec;
    ff["switch_frame"] = f.switch_frame;
    ff["switch_instant_sec"] = f.switch_frame * Ty;
    const bool kalman = f.estimator_kind == control::EstimatorKind::kKalman;
    ff["estimator_kind"] = kalman ? "kalman" : "gopinath";
    if (kalman) {
      // The estimator in use: the minimum-variance (least-squares) filter of the full state.
      io::Json k = io::Json::object();
      k["P0_diagonal"] = VectorJson(f.kalman.P0.diagonal());
      k["measurement_variance_m2"] = f.kalman.measurement_variance;
      k["measurements_before_latch"] = f.kalman.measurements;
      k["P_switch"] = MatrixJson(f.kalman.P_switch);
      ff["estimator"] = k;
      // The Gopinath observer of the same model, designed from controller.estimator_poles_rad_per_sec for
      // comparison (not the estimator in use).
      ff["gopinath_alternative"] = ObserverJson(f.estimator, Ty);
    } else {
      ff["estimator"] = ObserverJson(f.estimator, Ty);
    }
    ff["estimator_poles_rad_per_sec"] = io::Json(f.estimator_poles_rad_per_sec);
    ff["estimator_residual"] = f.estimator_residual;
    ff["estimator_residual_limit"] = control::FeedforwardDesign::kMaxEstimatorResidual;
    ff["estimator_noise_gain"] = f.estimator_noise_gain;
    root["feedforward"] = ff;
  }
  const control::LiftedLoop loop = control::CloseLoop(s.plant, d);
  const auto poles = control::SortedEigenvalues(loop.A_cl);
  root["closed_loop_poles"] = PolesJson(poles, Ty);
  double rho = 0.0;
  for (const auto& z : poles) rho = std::max(rho, std::abs(z));
  root["closed_loop_spectral_radius"] = rho;
  io::WriteJson(dir + "/design.json", root);

  fmt::print("{}: {}, N = {} inputs per frame, M = {} rejection points, {}{} augmented states, {} controller states\n",
             s.name, control::ControllerTypeName(s.controller.type), fb.N(), fb.timing.M(), d.feedforward ? "C2: " : "",
             fb.n(), fb.controller.order());
  fmt::print("closed loop: {} poles, spectral radius {:.6f}\n", poles.size(), rho);
  if (d.feedforward)
    fmt::print(
        "feedforward: {} estimator, switch at frame {} (t = {:g} s), estimator residual {:.3g} (limit {:g}), "
        "noise gain {:.3g}\n",
        d.feedforward->estimator_kind == control::EstimatorKind::kKalman ? "least-squares (Kalman)" : "Gopinath",
        d.feedforward->switch_frame, d.feedforward->switch_frame * Ty, d.feedforward->estimator_residual,
        control::FeedforwardDesign::kMaxEstimatorResidual, d.feedforward->estimator_noise_gain);
  if (s.output.plots) io::RunPlotScript("design_poles.py", {dir});
  fmt::print("wrote {}/design.json{}\n", dir, s.output.plots ? ", design.png" : "");
  return 0;
}

MRVS_SUBCOMMAND(
    {"design", "the scenario's controller: lifted matrices, gains, observer, poles (design.json)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
