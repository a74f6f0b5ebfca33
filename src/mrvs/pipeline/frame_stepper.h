#pragma once
// One frame of the closed loop, and nothing else: the physics and the control of the pipeline without its
// files, statistics or messages (ControllerNode adds those).
//
// Frame i, lockstep:
//   t = i Ty: ask the frame source for the image taken now, at the arm's camera pose (p_WC, theta);
//   the answer (pixel centre) becomes the workspace error by iota^-1(theta) of eq (27) and is handed to
//   the axis controllers (control/controller.h) at the first arm step at or after i Ty + Td; of the N
//   values a Step returns, those of "pre" slots (starting before Td) apply to frame i + 1, the others to
//   frame i; the arm runs Ty / arm_period steps with x_ref = u_j, the slot j changing at mu_{j-1} Ty.
// The stepper never sees the target trajectory: the true error of a frame is the caller's to compute.
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mrvs/arm/simulator.h"
#include "mrvs/control/controller.h"
#include "mrvs/control/design.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/messaging/messages.h"
#include "mrvs/pipeline/frame_source.h"
#include "mrvs/scenario/scenario.h"
#include "mrvs/vision/camera_model.h"

namespace mrvs::pipeline {

/// One arm step about to run (the state before it; x_ref the command it runs with).
struct ArmStep {
  int frame = 0;
  int step_in_frame = 0;  // 0 .. steps_per_frame - 1
  double t_sec = 0;
  int slot = 0;              // the input slot acting, 0-based
  bool slot_starts = false;  // the slot's first step: its input starts to act now
  Eigen::Vector2d x_ref = Eigen::Vector2d::Zero();
  Eigen::Vector2d disturbance_estimate = Eigen::Vector2d::Zero();  // the axis controllers' d^ now
};

/// Told of every arm step just before it runs (to log, publish or pace it).
class ArmStepObserver {
 public:
  virtual ~ArmStepObserver() = default;
  virtual void BeforeArmStep(const ArmStep& step, const arm::ArmState& arm) = 0;
};

/// What one frame did, valid until the next Step.
struct FrameRecord {
  int index = 0;
  double t_capture_sec = 0;
  arm::ArmState at_capture;  // the arm when the image was asked for (the request's camera pose)
  mrvs::lcmt_mrvs_feature feature;
  bool valid = false;  // feature.status == STATUS_VALID
  /// The measured workspace error (NaN when not valid).
  Eigen::Vector2d e_meas = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// The commands x_ref of the frame's N input slots as they acted (row per axis).
  Eigen::MatrixXd inputs;
  Eigen::Vector2d disturbance_estimate = Eigen::Vector2d::Zero();  // after the frame, per axis
  bool switched = false;                                           // the feedforward controller's C2 acts
  double control_us = 0;                                           // wall time of both axes' Step
  double arm_us = 0;                                               // wall time of the frame's arm steps
};

class FrameStepper {
 public:
  /// The axis controllers from `design` (control::Controller per workspace axis), the arm at its initial
  /// pose. `design` must outlive the stepper.
  FrameStepper(const scenario::Scenario& s, const control::ControllerDesign& design, const control::RunTiming& timing);

  /// Runs frame `i` (frames in order from 0): the capture, the measurement at i Ty + Td, the frame's arm
  /// steps, each told to `observer` first (nullptr: none). RunError from the frame source passes through.
  const FrameRecord& Step(int i, FrameSource& frames, ArmStepObserver* observer);
  /// The capture request of frame i at the arm's pose now: before Step(i), the one Step(i) sends (so that
  /// it can be sent ahead, FrameSource::Send).
  mrvs::lcmt_mrvs_capture_request Request(int i) const;

  int num_inputs() const { return N_; }
  const arm::ArmSimulator& arm() const { return arm_; }
  /// The command acting at the end of the last frame (the last slot's), for the run's final sample.
  Eigen::Vector2d final_input() const { return u_cur_.col(N_ - 1); }

 private:
  // Hands axis a's N decided inputs to the slots: pre slots to the next frame, the others (when the
  // measurement arrived within the frame) to this one.
  void Apply(int a, const Eigen::VectorXd& decided, bool this_frame);

  const scenario::Scenario& s_;
  const control::RunTiming timing_;
  std::unique_ptr<control::Controller> axis_[2];
  int N_ = 0;
  std::vector<int> slot_start_;  // arm steps from the frame start at which slot j begins
  std::vector<bool> pre_;        // slots decided one frame ahead (delay)
  arm::ArmSimulator arm_;
  const vision::CameraModel camera_;
  Eigen::MatrixXd u_cur_, u_next_;  // x_ref of the current frame's slots, the pre slots of the next; per axis
  FrameRecord record_;
};

}  // namespace mrvs::pipeline
