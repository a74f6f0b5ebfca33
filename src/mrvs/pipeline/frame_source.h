#pragma once
// Where the controller's frames come from. The controller process asks for the image taken at t = i Ty
// and gets the extracted feature back: over LCM from the camera process (LcmFrameSource, lockstep; the
// pipeline benchmark, bench/pipeline/stages.cc, measures each stage alone without one).
#include <cstdint>
#include <map>
#include <string>

#include "mrvs/messaging/messages.h"

namespace mrvs::pipeline {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Blocks until the feature answering `request` arrives. RunError when the peer fails or stops answering.
  virtual mrvs::lcmt_mrvs_feature Capture(const mrvs::lcmt_mrvs_capture_request& request) = 0;
  /// Asks for the image of `request` now, ahead of the Capture of the same request that takes its answer:
  /// the --realtime loop asks for frame i + 1 before it plays frame i out at the wall clock, so that the
  /// camera renders meanwhile. A source that does not ask ahead does nothing here (its Capture asks).
  virtual void Send(const mrvs::lcmt_mrvs_capture_request& request) { (void)request; }
  /// Wall-clock microseconds of the last Capture spent outside the camera's own stages (transport,
  /// waiting, re-requests); for a request sent ahead (Send), the time Capture waited for its answer.
  virtual double last_transport_us() const = 0;
  /// Capture requests sent again because an answer was lost.
  virtual int retries() const = 0;
  /// Messages received that did not decode (counted, ignored).
  virtual long bad_messages() const = 0;
  /// The same, per channel.
  virtual std::map<std::string, int64_t> bad_messages_by_channel() const { return {}; }
  /// Messages of other runs seen (counted, ignored).
  virtual int64_t foreign_messages() const { return 0; }
  /// Answers of this run with unsound values (never used), and the frames they made invalid because no
  /// sound answer followed.
  virtual int64_t unsound_answers() const { return 0; }
  virtual int64_t unsound_frames() const { return 0; }
};

}  // namespace mrvs::pipeline
