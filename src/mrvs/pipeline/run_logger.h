#pragma once
// The files of a pipeline run, and the column lists they are written with: errors.csv (every arm step),
// frames.csv (one row per frame), timing.csv (each stage's wall-clock cost per frame) and world.mp4 (the
// top view, when videos are on). The error samples are kept for the summary's metrics.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrvs/arm/simulator.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/video.h"
#include "mrvs/pipeline/frame_stepper.h"
#include "mrvs/pipeline/metrics.h"
#include "mrvs/pipeline/run_summary.h"
#include "mrvs/pipeline/world_view.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

class RunLogger {
 public:
  /// Creates the files in `out_dir` (RunError naming one that cannot be created); `num_inputs` = N sets
  /// frames.csv's input columns, `arm_steps` the number of error samples to expect.
  RunLogger(const scenario::Scenario& s, const std::string& out_dir, int num_inputs, bool video, size_t arm_steps);

  /// errors.csv's row of the arm at `t` (before its step with command x_ref), p_WO the target then.
  void ErrorRow(double t, const Eigen::Vector2d& p_WO, const Eigen::Vector2d& x_ref, const arm::ArmState& arm);
  /// frames.csv's row of a frame; e_true the true error at its capture.
  void FrameRow(const FrameRecord& frame, const Eigen::Vector2d& e_true);
  /// world.mp4's image of a frame's capture instant (nothing without video); its wall time in us.
  double DrawWorld(const FrameRecord& frame, const Eigen::Vector2d& p_WO);
  /// timing.csv's row of a frame.
  void TimingRow(int frame, const StageTimes& us);
  /// Flushes the logs every 25 frames: a crash of the process loses at most one second of them.
  void EndFrame(int frame);
  /// Finalises every file (the video too). Every file is closed even when one fails; the first failure
  /// is returned ("" when none).
  std::string Close();

  const ErrorSamples& samples() const { return samples_; }

 private:
  const int num_inputs_;
  io::CsvWriter errors_csv_, frames_csv_, timing_csv_;
  std::unique_ptr<io::VideoWriter> world_video_;
  std::unique_ptr<WorldView> world_view_;
  ErrorSamples samples_;
  std::vector<std::string> cells_;  // frames.csv's row, reused
};

}  // namespace mrvs::pipeline
