#pragma once
// The controller side of the pipeline (mrvs_controller): owns the simulation clock, the two-link arm with
// its joint disturbance observer and workspace controller (every arm period, 1 ms), and one visual
// controller per workspace axis (input every Tu, measurement every Ty, delay Td).
//
// Each frame is one FrameStepper::Step (frame_stepper.h: capture, measurement at i Ty + Td, the N
// inputs, the arm steps); the node adds the files (RunLogger, run_logger.h), the messages, the pacing and
// the summary (summary::RunSummary, summary/run_summary.h). This process evaluates the target's path
// p_WO(t) only to log the true error e = p_WO - p_WC; the controller never sees it.
//
// Outputs in out_dir: errors.csv (every arm step), frames.csv (one row per frame, simulated quantities),
// timing.csv (wall-clock cost of each stage per frame), summary.json, world.mp4 (top view). Every failure
// while running (a dead camera, SIGINT) still leaves flushed, parseable logs and a finalised video, and a
// summary marked incomplete.
#include <atomic>
#include <cstdio>
#include <functional>
#include <string>

#include "mrvs/control/design.h"
#include "mrvs/messaging/messages.h"
#include "mrvs/pipeline/frame_source.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

struct ControllerOptions {
  std::string out_dir;
  bool video = true;
  bool realtime = false;  // pace simulated time to the wall clock
  std::string run_id;
  /// Called every pipeline.arm_state_period_sec (simulated time), e.g. to publish MRVS_<run>_ARM_STATE.
  std::function<void(const mrvs::lcmt_mrvs_arm_state&)> publish_arm_state;
  /// Called when each input command starts to act (every Tu), e.g. to publish MRVS_<run>_INPUT.
  std::function<void(const mrvs::lcmt_mrvs_input&)> publish_input;
  /// A terminal to show progress on: one line, rewritten about 5 times a second (simulated time, frames,
  /// the error now, the real-time factor), erased at the end. nullptr: none.
  std::FILE* progress = nullptr;
  /// Set (e.g. by a SIGINT handler) to stop the run at the next frame.
  const std::atomic<bool>* stop_requested = nullptr;
  /// The visual controller's design when the caller has made it already (DesignVisualController); the
  /// node makes it otherwise.
  const control::ControllerDesign* design = nullptr;
  /// Called once the node has made its files and state, before the first frame: waits for the frames' peer
  /// (the camera, which may still be starting), so that what the node makes first is not on the way
  /// between the camera's start and the first frame. A RunError from it ends Run with that error, before
  /// any frame, and the files made are removed.
  std::function<void()> wait_for_frames;
  /// Called once, as the frame loop begins (the files are open, the first frame comes next), e.g. to tell
  /// the launcher that the start is over. Not called for a run that fails before.
  std::function<void()> on_loop_start;
  /// Called once, as the frame loop ends, before the node closes its files (the last flush, world.mp4's
  /// last frames) and writes the summary: with whether the run is complete so far, why not, and the
  /// simulated time reached. E.g. to tell the camera to finish its own files meanwhile. Not called for a
  /// run that fails before the loop; what it throws is ignored (the caller tells the camera again after).
  std::function<void(bool complete, const std::string& error, double t_sec)> on_loop_end;
  /// Called once summary.json is written (every other file of the node closed before it), with whether
  /// the run is complete: before Run lets go of its state (the video's buffers, the threads), e.g. to tell
  /// the launcher that the files can be read. What it throws is ignored.
  std::function<void(bool complete)> on_files_written;
};

struct RunResult {
  bool complete = false;
  std::string error;  // why the run stopped early ("" when complete)
  int frames_done = 0;
  int frames_total = 0;
};

class ControllerNode {
 public:
  ControllerNode(const scenario::Scenario& s, ControllerOptions options);
  /// Runs the whole scenario. Failures while running do not throw: they end the run, are reported in the
  /// result and summary.json, and every file is finalised. UserError (a bad design) is thrown before
  /// anything runs.
  RunResult Run(FrameSource& frames);

 private:
  const scenario::Scenario& s_;
  ControllerOptions opt_;
};

}  // namespace mrvs::pipeline
