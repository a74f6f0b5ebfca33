#pragma once
// How the threads that each frame waits for are scheduled. (Apart from threads.h, whose OpenCV call
// would make every program that checks the environment load OpenCV.)
#include <string>

namespace mrvs::pipeline {

/// The threads that each frame waits for, the camera's serving thread and the controller's loop, take a
/// core first when they wake: SCHED_FIFO at kCriticalPathPriority (low among real-time priorities, below
/// --realtime's pacing thread), where the process may (root, CAP_SYS_NICE, or an RLIMIT_RTPRIO limit),
/// with SCHED_RESET_ON_FORK so that the threads and processes they start are ordinary ones. Both block
/// between their parts of a frame (a message, the renderer's threads, a full video queue), so they hold a
/// core only for a frame's own work; the encoders and the renderer's threads share the rest as before.
/// MRVS_LOOP_PRIORITY=normal in the environment leaves the thread as it is. Returns what the thread got,
/// for the summaries: "SCHED_FIFO priority 5", or "SCHED_OTHER: " and why.
inline constexpr int kCriticalPathPriority = 5;
/// --realtime's pacing thread (ControllerNode): SCHED_FIFO above the frame's threads, so that an arm step
/// starts at its deadline even while the controller's loop and the camera's serving thread compute; still
/// low among real-time priorities (the kernel's own threads stay above it).
inline constexpr int kRealtimePacingPriority = 10;
static_assert(kRealtimePacingPriority > kCriticalPathPriority, "the pacing thread goes first");
std::string EnterCriticalPathScheduling();

/// UserError for an MRVS_LOOP_PRIORITY that is neither fifo (the default) nor normal; the apps check it
/// as they start.
void CheckLoopPriorityEnvironment();

}  // namespace mrvs::pipeline
