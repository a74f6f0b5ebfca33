#include "mrvs/pipeline/scheduling.h"

#include <sched.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fmt/core.h>

#include "mrvs/common/error.h"

namespace mrvs::pipeline {

namespace {

bool FifoWanted() {
  const char* env = std::getenv("MRVS_LOOP_PRIORITY");
  const std::string v = env ? env : "";
  if (v.empty() || v == "fifo") return true;
  if (v == "normal") return false;
  throw UserError("MRVS_LOOP_PRIORITY=" + v + ": use fifo (the default) or normal");
}

}  // namespace

void CheckLoopPriorityEnvironment() { (void)FifoWanted(); }

std::string EnterCriticalPathScheduling() {
  if (!FifoWanted()) return "SCHED_OTHER: MRVS_LOOP_PRIORITY=normal";
  sched_param p{};
  p.sched_priority = kCriticalPathPriority;
  if (sched_setscheduler(0, SCHED_FIFO | SCHED_RESET_ON_FORK, &p) == 0)
    return fmt::format("SCHED_FIFO priority {}", kCriticalPathPriority);
  return fmt::format("SCHED_OTHER: SCHED_FIFO refused: {}", std::strerror(errno));
}

}  // namespace mrvs::pipeline
