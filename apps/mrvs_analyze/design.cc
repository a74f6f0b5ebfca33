// mrvs_analyze design: the scenario's controller designed for one workspace axis (docs/CONTROL.md):
// DIR/design.json with the lifted matrices (eqs (4)-(7)), F_p, F_d (eq (22)), the Gopinath observer
// (eqs (15)-(16)), the controller in state-space form (eq (23), generalised for the measurement delay),
// the closed-loop poles, and for the feedforward controller its estimator and switch; DIR/design.svg
// (the poles in the z-plane).
#include <cmath>
#include <string>

#include <fmt/core.h>

#include "control_common.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/visual_axis.h"
#include "mrvs/io/json.h"
#include "mrvs/io/svg_plot.h"
#include "subcommand.h"

namespace mrvs::apps {
namespace {

// design.svg, from design.json's content: the closed-loop poles of one axis, the requested regulator,
// observer (and feedforward estimator) poles, the modelled disturbance modes e^{+-j k w0 Ty}, the unit circle.
void DrawPoles(const std::string& dir, const io::Json& d) {
  const double ty = d.at("timing").at("output_period_sec").get<double>();
  const io::Json& design = d.at("design");
  io::PlotAxes a;
  a.x_lo = a.y_lo = -1.15;
  a.x_hi = a.y_hi = 1.15;
  a.ylabel = "Im z";
  io::PlotSeries circle;
  for (int i = 0; i <= 400; ++i) {
    circle.x.push_back(std::cos(2 * M_PI * i / 400));
    circle.y.push_back(std::sin(2 * M_PI * i / 400));
  }
  circle.color = "black";
  circle.width = 0.6;
  a.series.push_back(std::move(circle));
  const auto marks = [&](const char* label, io::PlotSeries::Style style, const char* colour) {
    io::PlotSeries m;
    m.label = label;
    m.style = style;
    m.color = colour;
    return m;
  };
  io::PlotSeries cl = marks("closed loop (one axis)", io::PlotSeries::Style::kCrosses, io::palette::Cycle(0));
  for (const io::Json& p : d.at("closed_loop_poles")) {
    cl.x.push_back(p.at("re").get<double>());
    cl.y.push_back(p.at("im").get<double>());
  }
  const auto on_real_axis = [&](io::PlotSeries m, const io::Json& poles) {
    for (const io::Json& z : poles) {
      m.x.push_back(z.get<double>());
      m.y.push_back(0.0);
    }
    return m;
  };
  a.series.push_back(std::move(cl));
  a.series.push_back(
      on_real_axis(marks("requested regulator poles", io::PlotSeries::Style::kCircles, io::palette::Cycle(1)),
                   design.at("regulator_requested_poles_z")));
  a.series.push_back(
      on_real_axis(marks("requested observer poles", io::PlotSeries::Style::kSquares, io::palette::Cycle(2)),
                   design.at("observer").at("requested_poles_z")));
  const io::Json& model = design.at("disturbance_model");
  const double w0 = 2 * M_PI / model.at("base_period_sec").get<double>();
  io::PlotSeries modes =
      marks("disturbance modes (internal model)", io::PlotSeries::Style::kPluses, io::palette::Cycle(3));
  if (model.at("constant").get<bool>()) {
    modes.x.push_back(1.0);
    modes.y.push_back(0.0);
  }
  for (const io::Json& k : model.at("harmonics"))
    for (const double sign : {1.0, -1.0}) {
      modes.x.push_back(std::cos(k.get<double>() * w0 * ty));
      modes.y.push_back(sign * std::sin(k.get<double>() * w0 * ty));
    }
  a.series.push_back(std::move(modes));
  if (d.contains("feedforward") &&
      d["feedforward"].value("estimator_kind", "") == control::EstimatorKindName(control::EstimatorKind::kGopinath))
    a.series.push_back(on_real_axis(
        marks("requested estimator poles (open loop)", io::PlotSeries::Style::kDiamonds, io::palette::Cycle(4)),
        d["feedforward"].at("estimator").at("requested_poles_z")));
  a.zero_line = true;
  a.vlines = {0.0};
  a.vline_color = "#999999";
  a.legend = true;
  a.legend_corner = io::PlotAxes::Corner::kLowerLeft;  // the poles cluster near the real axis, inside the circle
  io::PlotFigure f;
  f.title = fmt::format("{}: {}; Ty = {:g} ms, N = {}, design of one axis", d.at("scenario").get<std::string>(),
                        d.at("controller").get<std::string>(), 1e3 * ty, d.at("timing").at("N").get<int>());
  f.xlabel = "Re z";
  // Square axes: the plot area's width equals its height (the figure's margins: 106 px across, 96 down).
  f.width_px = 760;
  f.height_px = 760 - 106 + 96;
  f.axes.push_back(std::move(a));
  io::WriteSvgFigure(dir + "/design.svg", f);
}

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
    ff["switch_instant_sec"] = f.switch_instant_sec;
    const bool kalman = f.estimator_kind == control::EstimatorKind::kKalman;
    ff["estimator_kind"] = control::EstimatorKindName(f.estimator_kind);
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
        d.feedforward->switch_frame, d.feedforward->switch_instant_sec, d.feedforward->estimator_residual,
        control::FeedforwardDesign::kMaxEstimatorResidual, d.feedforward->estimator_noise_gain);
  if (s.output.plots) DrawPoles(dir, root);
  fmt::print("wrote {}/design.json{}\n", dir, s.output.plots ? ", design.svg" : "");
  return 0;
}

MRVS_SUBCOMMAND(
    {"design", "the scenario's controller: lifted matrices, gains, observer, poles (design.json)", {}, Run});

}  // namespace
}  // namespace mrvs::apps
