#include "mrvs/pipeline/frame_stepper.h"

#include <chrono>
#include <cmath>

#include "mrvs/pipeline/visual_controller.h"

namespace mrvs::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double MicrosSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Arm steps from the frame start at which input slot j (0-based) begins: round(mu_j Ty / h).
std::vector<int> SlotStartSteps(const std::vector<double>& mu, int steps_per_frame) {
  std::vector<int> start;
  for (size_t j = 0; j + 1 < mu.size(); ++j) start.push_back(static_cast<int>(std::lround(mu[j] * steps_per_frame)));
  return start;
}

}  // namespace

FrameStepper::FrameStepper(const scenario::Scenario& s, const control::ControllerDesign& design,
                           const control::RunTiming& timing)
    : s_(s),
      timing_(timing),
      axis_{MakeVisualAxisController(s, design, 0), MakeVisualAxisController(s, design, 1)},
      N_(axis_[0]->num_inputs()),
      slot_start_(SlotStartSteps(axis_[0]->mu(), timing.steps_per_frame)),
      pre_(axis_[0]->pre_slots()),
      arm_(s.arm, timing.arm_period_sec),
      camera_(s.camera),
      u_cur_(2, N_),
      u_next_(2, N_) {
  const Eigen::Vector2d p_WC0 = arm_.state().p_WC_m;
  for (int a = 0; a < 2; ++a) {
    u_cur_.row(a).setConstant(p_WC0[a]);
    u_next_.row(a) = axis_[a]->initial_inputs().transpose();
  }
  record_.inputs.resize(2, N_);
}

void FrameStepper::Apply(int a, const Eigen::VectorXd& decided, bool this_frame) {
  for (int j = 0; j < N_; ++j) {
    if (pre_[static_cast<size_t>(j)])
      u_next_(a, j) = decided[j];
    else if (this_frame)
      u_cur_(a, j) = decided[j];
  }
}

mrvs::lcmt_mrvs_capture_request FrameStepper::Request(int i) const {
  const arm::ArmState& st = arm_.state();
  mrvs::lcmt_mrvs_capture_request req;
  req.seq = i;
  req.attempt = 0;
  req.t_sec = i * timing_.output_period_sec;
  req.p_WC_m[0] = st.p_WC_m.x();
  req.p_WC_m[1] = st.p_WC_m.y();
  req.theta_rad = st.theta_rad;
  req.depth_m = s_.camera.depth_m;
  return req;
}

const FrameRecord& FrameStepper::Step(int i, FrameSource& frames, ArmStepObserver* observer) {
  const double Ty = timing_.output_period_sec, h = timing_.arm_period_sec;
  const double t_i = i * Ty;
  FrameRecord& r = record_;
  r.index = i;
  r.t_capture_sec = t_i;
  r.at_capture = arm_.state();
  const arm::ArmState& st = r.at_capture;

  // 1. Capture.
  r.feature = frames.Capture(Request(i));
  const mrvs::lcmt_mrvs_feature& f = r.feature;
  r.valid = f.status == mrvs::lcmt_mrvs_feature::STATUS_VALID;
  r.e_meas.setConstant(std::nan(""));
  if (r.valid) r.e_meas = camera_.WorkspaceError(Eigen::Vector2d(f.u_px, f.v_px), st.theta_rad);
  const bool valid = r.valid;
  const Eigen::Vector2d e_meas = r.e_meas;

  // 2. The frame at the arm period; the measurement reaches the controllers at i Ty + Td.
  for (int j = 0; j < N_; ++j)
    if (pre_[static_cast<size_t>(j)]) u_cur_.col(j) = u_next_.col(j);
  r.control_us = 0;
  r.arm_us = 0;
  bool measured = false;
  ArmStep step;
  step.frame = i;
  for (int k = 0; k < timing_.steps_per_frame; ++k) {
    if (!measured && k >= timing_.delay_steps) {
      measured = true;
      const auto tc = Clock::now();
      for (int a = 0; a < 2; ++a) Apply(a, axis_[a]->Step(valid ? e_meas[a] : 0.0, valid), true);
      r.control_us += MicrosSince(tc);
    }
    int slot = 0;
    while (slot + 1 < N_ && k >= slot_start_[static_cast<size_t>(slot + 1)]) ++slot;
    step.step_in_frame = k;
    step.t_sec = t_i + k * h;
    step.slot = slot;
    step.slot_starts = k == slot_start_[static_cast<size_t>(slot)];
    step.x_ref = u_cur_.col(slot);
    for (int a = 0; a < 2; ++a) step.disturbance_estimate[a] = axis_[a]->disturbance_estimate();
    if (observer) observer->BeforeArmStep(step, arm_.state());
    const auto ta = Clock::now();
    arm_.Step(step.x_ref);
    r.arm_us += MicrosSince(ta);
  }
  if (!measured) {  // Td == Ty: the measurement arrives exactly at the next frame's start
    const auto tc = Clock::now();
    for (int a = 0; a < 2; ++a) Apply(a, axis_[a]->Step(valid ? e_meas[a] : 0.0, valid), false);
    r.control_us += MicrosSince(tc);
  }
  r.inputs = u_cur_;
  for (int a = 0; a < 2; ++a) r.disturbance_estimate[a] = axis_[a]->disturbance_estimate();
  r.switched = axis_[0]->switched();
  return r;
}

}  // namespace mrvs::pipeline
