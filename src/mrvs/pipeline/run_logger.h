#pragma once
// The files of a pipeline run, and the column lists they are written with: errors.csv (every arm step),
// frames.csv (one row per frame), timing.csv (each stage's wall-clock cost per frame) and world.mp4 (the
// top view, when videos are on). The error samples are kept for the summary's metrics.
//
// The top view is drawn beside the frame loop, in a thread of its own (WorldVideo): the loop hands over each
// frame's state and the error samples since the last one, and goes on with the next frame. The images are
// the same as when drawn in line: the view gets the same calls in the same order.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mrvs/arm/simulator.h"
#include "mrvs/common/worker.h"
#include "mrvs/io/csv.h"
#include "mrvs/io/video.h"
#include "mrvs/pipeline/frame_stepper.h"
#include "mrvs/pipeline/world_view.h"
#include "mrvs/scenario/scenario.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::pipeline {

/// world.mp4, drawn and handed to its encoder by a thread of its own.
class WorldVideo {
 public:
  /// Starts the encoder (RunError as io::VideoWriter) and the drawing thread.
  WorldVideo(const scenario::Scenario& s, const std::string& path);
  /// Stops the thread; the file is finalised (Close, if not called, with its error on stderr).
  ~WorldVideo();
  WorldVideo(const WorldVideo&) = delete;
  WorldVideo& operator=(const WorldVideo&) = delete;

  /// One sample of the error trace, for the next frame's image.
  void AddError(double t_sec, double e_norm_m) { pending_.errors.emplace_back(t_sec, e_norm_m); }
  /// Hands over one frame (with the samples added since the last); waits only when the thread is several
  /// frames behind. RunError when drawing or encoding an earlier frame failed (e.g. a full disk).
  void Submit(const WorldFrame& frame);
  /// Waits until every frame handed over is drawn and has reached the encoder (RunError as Submit).
  void Drain();
  /// Waits for every frame handed over and finalises the file; the first failure ("" when none).
  std::string Close();

 private:
  struct Job {
    std::vector<std::pair<double, double>> errors;  // (t, |e|) since the previous frame
    WorldFrame frame;
  };
  void Draw(Job& job);

  WorldView view_;
  io::VideoWriter video_;
  Job pending_;  // the samples for the next frame
  bool closed_ = false;
  Worker<Job> worker_;  // last: its thread uses the members above
};

class RunLogger {
 public:
  /// Creates the files in `out_dir` (RunError naming one that cannot be created); `num_inputs` = N sets
  /// frames.csv's input columns, `arm_steps` the number of error samples to expect.
  RunLogger(const scenario::Scenario& s, const std::string& out_dir, int num_inputs, bool video, size_t arm_steps);

  /// errors.csv's row of the arm at `t` (before its step with command x_ref), p_WO the target then.
  void ErrorRow(double t, const Eigen::Vector2d& p_WO, const Eigen::Vector2d& x_ref, const arm::ArmState& arm);
  /// frames.csv's row of a frame; e_true the true error at its capture.
  void FrameRow(const FrameRecord& frame, const Eigen::Vector2d& e_true);
  /// world.mp4's image of a frame's capture instant (nothing without video): handed to the drawing
  /// thread; the loop's wall time for it in us.
  double DrawWorld(const FrameRecord& frame, const Eigen::Vector2d& p_WO);
  /// timing.csv's row of a frame.
  void TimingRow(int frame, const summary::StageTimes& us);
  /// Flushes the logs every 25 frames: a crash of the process loses at most that many rows. world.mp4 is
  /// not waited for: its queues are bounded (4 frames to draw, 16 to encode, and Submit waits when they
  /// are full; with the frame being drawn and the one being encoded, at most 22 frames), so a crash loses
  /// at most 22 of its frames (0.9 s at Ty = 40 ms); each is written whole once encoded.
  void EndFrame(int frame);
  /// Finalises every file (the video too). Every file is closed even when one fails; the first failure
  /// is returned ("" when none).
  std::string Close();
  /// Closes every file and removes it: for a run that ends before its first frame, which has nothing
  /// to keep (what cannot be removed stays; nothing is thrown).
  void Discard();

  const summary::ErrorSamples& samples() const { return samples_; }

 private:
  const std::string out_dir_;
  const int num_inputs_;
  io::CsvWriter errors_csv_, frames_csv_, timing_csv_;
  std::unique_ptr<WorldVideo> world_video_;
  summary::ErrorSamples samples_;
  std::vector<std::string> cells_;  // frames.csv's row, reused
};

}  // namespace mrvs::pipeline
