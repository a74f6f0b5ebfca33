#pragma once
// One scenario describes one run, for every app (config/*.yaml). Loaded and validated by loader.h.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mrvs/arm/params.h"
#include "mrvs/control/params.h"
#include "mrvs/vision/params.h"

namespace mrvs::scenario {

/// One term of a "harmonics" target: amplitude_m[a] * sin(k omega_0 t + phase_rad[a]) on axis a.
struct HarmonicTerm {
  int k = 1;
  std::array<double, 2> amplitude_m = {0.0, 0.0};
  std::array<double, 2> phase_rad = {0.0, 0.0};
};

enum class TargetType { kCircle, kHarmonics, kSine };

/// Motion of the target origin O in the world plane, p_WO(t).
///   circle:    center + radius (cos(w t + phase), sin(w t + phase)),  w = 2 pi / period
///   sine:      center + amplitude_m * sin(k w t + phase), per axis
///   harmonics: center + sum over terms of amplitude_m * sin(k w t + phase_rad), per axis
struct TargetParams {
  TargetType type = TargetType::kCircle;
  std::array<double, 2> center_m = {0.2854, 0.4022};
  double radius_m = 0.1;
  double period_sec = 1.0;
  double phase_rad = 0.0;
  int order = 1;                                   // sine: k
  std::array<double, 2> amplitude_m = {0.1, 0.0};  // sine
  std::array<double, 2> sine_phase_rad = {0.0, 0.0};
  std::vector<HarmonicTerm> terms;  // harmonics
  double disc_radius_m = 0.02;      // physical radius of the rendered target disc
};

/// Faults injected on purpose (for testing the pipeline's handling of them).
struct FaultParams {
  std::vector<int> drop_frames;  // frame indices whose feature answer the camera withholds
  int drop_every = 0;            // additionally drop every n-th frame (0: none)

  /// The one rule of which frames are withheld: listed in drop_frames, or i = n, 2n, ... for drop_every n
  /// (frame 0 always arrives). The camera and the exact linear counterpart both follow it.
  bool Drops(int64_t frame) const {
    for (int i : drop_frames)
      if (i == frame) return true;
    return drop_every > 0 && frame > 0 && frame % drop_every == 0;
  }
};

struct PipelineParams {
  double peer_timeout_sec = 3.0;     // wall time without an answer before the run stops with an error
  double retry_interval_sec = 0.25;  // wall time before a capture request is sent again
  /// Simulated time between two arm states on the bus (MRVS_<run>_ARM_STATE): a whole multiple of the arm
  /// period, 0 = none; not given in the file: Tu (timing.input_period_sec).
  double arm_state_period_sec = -1.0;
};

/// Settings of mrvs_analyze (exact linear analysis; no effect on a pipeline run).
struct AnalysisParams {
  std::vector<int> error_ratio_orders;  // Fig. 10's k; empty in the file: every k below the Nyquist order
  double settle_time_sec = 2.0;         // t_s of eq (28)
  int frequency_points = 400;           // Fig. 8: log-spaced points up to the Nyquist frequency of Ty
  double min_frequency_hz = 0.05;       // Fig. 8: lowest frequency
};

struct OutputParams {
  std::string dir;                  // default: out/<name>
  bool video = true;                // camera.mp4 and world.mp4
  int camera_video_width_px = 640;  // camera.mp4's width (frames scaled down, aspect kept); 0: the camera's
  bool plots = true;                // the SVG figures
  bool linear = true;               // the exact linear counterpart in summary.json (linear, steady_rms_vs_linear)
  bool report = true;               // report.html, the page a person opens
};

struct Scenario {
  std::string file;  // where it was loaded from
  std::string name;
  uint64_t seed = 1;
  double duration_sec = 10.0;
  control::PlantParams plant;
  control::TimingParams timing;
  control::ControllerParams controller;
  arm::ArmParams arm;
  vision::CameraParams camera;
  vision::FeatureParams feature;
  TargetParams target;
  FaultParams faults;
  PipelineParams pipeline;
  AnalysisParams analysis;
  OutputParams output;
  /// The resolved scenario: every key with the value it ended up with (the file's, an override's or the
  /// default), written from these structs as YAML that the loader reads back to the same values
  /// (docs/SCENARIO.md, "The resolved scenario"; keys.h names each key). Its hash (FNV-1a, 64 bits)
  /// covers every resolved value but output.dir, which says where a run's files go, not what it computes.
  std::string resolved_yaml;
  std::string resolved_hash;
};

}  // namespace mrvs::scenario
