#pragma once
// How the camera's and the controller's processes use threads beyond their own.

namespace mrvs::pipeline {

/// OpenCV runs every call on the thread that makes it (cv::setNumThreads(1)), for the whole process.
/// Debian's OpenCV hands its parallel loops to TBB, whose worker then spins in sched_yield between
/// calls: about 27 000 calls in a run of config/default.yaml, 0.17 CPU seconds of the 1.9 the whole
/// command costs, on the two cores that the renderer, the encoders and the other process need. The
/// images are small: converting or annotating one takes a fraction of a millisecond on one thread.
void RunOpenCvOnCallingThreads();

}  // namespace mrvs::pipeline
