#pragma once
// How the camera's and the controller's processes use threads beyond their own.

namespace mrvs::pipeline {

/// OpenCV runs every call on the thread that makes it (cv::setNumThreads(1)), for the whole process.
/// Debian's OpenCV hands its parallel loops to TBB, whose worker then spins in sched_yield between
/// calls, on the cores that the renderer, the encoders and the other process need, while the images are
/// small enough for one thread (docs/PERFORMANCE.md has the measurement).
void RunOpenCvOnCallingThreads();

}  // namespace mrvs::pipeline
