#pragma once
// The camera's side of the lockstep protocol of lcm_link.h: serving one run, or waiting for controllers
// that call for a camera. Kept apart from the controller's side so that a controller's process does not
// link the renderer and the feature extractors.
#include <atomic>
#include <functional>
#include <map>
#include <string>

#include "mrvs/messaging/bus.h"
#include "mrvs/pipeline/camera_server.h"
#include "mrvs/pipeline/lcm_link.h"
#include "mrvs/scenario/scenario.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::pipeline {

/// What a camera reports of a run it served: camera_summary.json, and the text of its DONE message.
using CameraServeResult = summary::CameraSummary;

/// The camera's side of one run (`run_id`): answers capture requests with `server` until STOP (or SIGINT
/// via `stop_requested`, or the controller going silent for peer_timeout_sec). Finalises the video, always.
/// Publishes READY every kReadyIntervalSec until the first request, and at once when the controller's
/// READY says that it waits. `cpu_sec_before`: the process's CPU seconds (ProcessCpuSec) when the run
/// began, before `server` was made (0: the process is this run's).
CameraServeResult ServeCamera(messaging::Bus& bus, CameraServer& server, const scenario::Scenario& s,
                              const std::string& run_id, const std::atomic<bool>* stop_requested,
                              double startup_allowance_sec, double cpu_sec_before = 0.0);

/// CPU seconds (user + system, every thread) this process has used so far.
double ProcessCpuSec();

/// The camera of run `run_id` could not start (`why`): publishes ERROR on the run's control channel, so
/// that its controller stops at once with the reason.
void ReportCameraFailure(messaging::Bus& bus, const std::string& run_id, const std::string& why);

/// mrvs_camera serve without a run id: waits on MRVS_CAMERA_CALL for controllers (mrvs_run --camera
/// external), accepts the first whose camera-relevant scenario matches, serves its run into
/// out_dir/<run id>/ (camera.mp4, camera_summary.json), then waits for the next (`once`: returns after
/// one run). `log` gets one line per event. Returns when stopped (SIGINT/SIGTERM) or after `once`; the
/// result is that of the last run (ok with no run when stopped while idle).
CameraServeResult ServeCameras(messaging::Bus& bus, const scenario::Scenario& s, const std::string& out_dir, bool once,
                               const std::atomic<bool>* stop_requested,
                               const std::function<void(const std::string&)>& log);

}  // namespace mrvs::pipeline
