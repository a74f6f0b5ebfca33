#include "mrvs/pipeline/linear_counterpart.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include "mrvs/arm/kinematics.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/io/csv.h"
#include "mrvs/scenario/target.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::pipeline {

LinearCounterpart SimulateLinearCounterpart(const scenario::Scenario& s, const control::ControllerDesign& design,
                                            const std::string& dir) {
  const double Ty = s.timing.output_period_sec, h = s.timing.arm_period_sec, T0 = s.controller.base_period_sec;
  const double duration = s.duration_sec;
  const scenario::TargetTrajectory traj(s.target);
  const Eigen::Vector2d q0(s.arm.initial_joint_rad[0], s.arm.initial_joint_rad[1]);
  const Eigen::Vector2d p_WC0 = arm::ForwardKinematics(s.arm, q0);

  const control::RunTiming timing =
      control::RunTiming::Of(s.timing, s.controller.type, duration, s.controller.switch_time_sec);
  const int frames = timing.frames;
  std::set<int> missing;
  for (int i = 0; i < frames; ++i)
    if (s.faults.Drops(i)) missing.insert(i);

  std::vector<std::unique_ptr<control::AxisSimulation>> sims;
  std::vector<std::unique_ptr<control::Controller>> ctrls;
  for (int a = 0; a < 2; ++a) {
    control::AxisTarget target{[&traj, a](double t) { return traj.Position(t)[a]; },
                               [&traj, a](double t) { return traj.Velocity(t)[a]; }};
    sims.push_back(std::make_unique<control::AxisSimulation>(s.plant, target, p_WC0[a]));
    sims.back()->missing_frames = missing;
    ctrls.push_back(control::MakeController(design));
    sims.back()->Run(ctrls.back().get(), duration);
  }

  // Samples at the arm period, the pipeline's errors.csv columns.
  const int steps = timing.steps;
  io::CsvWriter csv(summary::InRun(dir, summary::RunFile::kErrors), summary::LinearErrorColumns());
  summary::ErrorSamples samples;  // for the figures sampled at the arm period, computed as for a pipeline run
  samples.t_sec.reserve(static_cast<size_t>(steps) + 1);
  samples.e_x.reserve(samples.t_sec.capacity());
  samples.e_y.reserve(samples.t_sec.capacity());
  for (int k = 0; k <= steps; ++k) {
    const double t = k * h;
    const Eigen::Vector2d p_WO = traj.Position(t);
    const Eigen::Vector2d p_WC(sims[0]->PlantState(t)[0], sims[1]->PlantState(t)[0]);
    const Eigen::Vector2d e = p_WO - p_WC;
    csv.Row({t, p_WO.x(), p_WO.y(), p_WC.x(), p_WC.y(), e.x(), e.y()});
    samples.t_sec.push_back(t);
    samples.e_x.push_back(e.x());
    samples.e_y.push_back(e.y());
  }
  csv.Close();

  // Exact steady-state RMS over [t_end - T0, t_end], and the error at the design's rejection points.
  const double t1 = duration, t0 = std::max(0.0, duration - T0);
  const double ix = sims[0]->SquaredErrorIntegral(t0, t1), iy = sims[1]->SquaredErrorIntegral(t0, t1);
  const control::ObserverFeedbackDesign& fb = design.feedforward ? design.feedforward->c2 : *design.feedback;
  double at_points = 0.0;
  for (int i = timing.FirstFrameAtOrAfter(t0); i < frames; ++i)
    for (double nu : fb.timing.nu)
      at_points = std::max(at_points, std::hypot(sims[0]->Error((i + nu) * Ty), sims[1]->Error((i + nu) * Ty)));

  LinearCounterpart r;
  r.sampled = summary::ComputeErrorMetrics(samples, T0, /*switch_instant_sec=*/-1.0);
  r.steady_window_sec = {t0, t1};
  r.steady_rms_m = std::sqrt((ix + iy) / (t1 - t0));
  r.steady_rms_x_m = std::sqrt(ix / (t1 - t0));
  r.steady_rms_y_m = std::sqrt(iy / (t1 - t0));
  r.steady_max_at_rejection_points_m = at_points;
  r.samples = std::move(samples);
  if (design.feedforward) r.switch_instant_sec = timing.switch_instant_sec;
  r.initial_p_WC_m = {p_WC0.x(), p_WC0.y()};
  r.missing_frames.assign(missing.begin(), missing.end());
  return r;
}

summary::LinearSummary LinearCounterpart::Summary(const scenario::Scenario& s,
                                                  const control::ControllerDesign& design) const {
  const control::ObserverFeedbackDesign& fb = design.feedforward ? design.feedforward->c2 : *design.feedback;
  summary::LinearSummary sum;
  sum.scenario = s.name;
  sum.scenario_file = s.file;
  sum.scenario_hash = s.resolved_hash;
  sum.controller = control::ControllerTypeName(s.controller.type);
  summary::SummaryTiming& t = sum.timing;
  t.output_period_sec = s.timing.output_period_sec;
  t.input_period_sec = s.timing.input_period_sec;
  t.arm_period_sec = s.timing.arm_period_sec;
  t.measurement_delay_sec = s.timing.measurement_delay_sec;
  t.N = fb.N();
  t.M = fb.timing.M();
  t.nu = fb.timing.nu;
  t.base_period_sec = s.controller.base_period_sec;
  sum.initial_p_WC_m.assign(initial_p_WC_m.begin(), initial_p_WC_m.end());
  sum.missing_frames = missing_frames;
  summary::LinearErrors& e = sum.errors;
  e.steady_window_sec.assign(steady_window_sec.begin(), steady_window_sec.end());
  e.steady_rms_m = steady_rms_m;
  e.steady_rms_x_m = steady_rms_x_m;
  e.steady_rms_y_m = steady_rms_y_m;
  e.steady_rms_sampled_m = sampled.steady_rms_m;
  e.steady_max_m = sampled.steady_max_m;
  e.steady_max_at_rejection_points_m = steady_max_at_rejection_points_m;
  e.initial_error_m = sampled.initial_error_m;
  e.peak_error_m = sampled.peak_error_m;
  e.switch_instant_sec = switch_instant_sec;
  return sum;
}

}  // namespace mrvs::pipeline
