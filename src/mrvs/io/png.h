#pragma once
// PNG files written without OpenCV's image codecs, which bring a long list of shared libraries (GDAL,
// GDCM, ...) into every process that links them, each loaded at every start (docs/PERFORMANCE.md). A PNG
// is a signature, an IHDR, one zlib-compressed IDAT and an IEND (ISO/IEC 15948).
#include <string>

#include <opencv2/core.hpp>

namespace mrvs::io {

/// Writes an 8-bit grey (CV_8UC1) or BGR (CV_8UC3) image as PNG, atomically (io/json.h WriteFileAtomic).
/// RunError "cannot write PATH: REASON"; a programming error for another image type.
void WritePng(const std::string& path, const cv::Mat& image);

}  // namespace mrvs::io
