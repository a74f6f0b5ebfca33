#include "mrvs/pipeline/threads.h"

#include <opencv2/core/utility.hpp>

namespace mrvs::pipeline {

void RunOpenCvOnCallingThreads() { cv::setNumThreads(1); }

}  // namespace mrvs::pipeline
