#include "mrvs/io/video.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>
#include <x264.h>

#include "mrvs/common/error.h"

namespace mrvs::io {

namespace {

bool WriteAll(int fd, const void* data, size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {
      errno = EIO;
      return false;
    }
    p += n;
    bytes -= static_cast<size_t>(n);
  }
  return true;
}

// ISO base media file format boxes (ISO/IEC 14496-12), big-endian, appended to a byte string.
void Put8(std::string& s, uint32_t v) { s.push_back(static_cast<char>(v & 0xff)); }
void Put16(std::string& s, uint32_t v) {
  Put8(s, v >> 8);
  Put8(s, v);
}
void Put32(std::string& s, uint32_t v) {
  Put16(s, v >> 16);
  Put16(s, v);
}
void Put64(std::string& s, uint64_t v) {
  Put32(s, static_cast<uint32_t>(v >> 32));
  Put32(s, static_cast<uint32_t>(v));
}
void PutZeros(std::string& s, size_t n) { s.append(n, '\0'); }
// Opens a box: its size is patched by End().
size_t Begin(std::string& s, const char* type) {
  const size_t at = s.size();
  Put32(s, 0);
  s.append(type, 4);
  return at;
}
// A full box: version and flags after the type.
size_t BeginFull(std::string& s, const char* type, uint32_t version, uint32_t flags) {
  const size_t at = Begin(s, type);
  Put32(s, (version << 24) | flags);
  return at;
}
void End(std::string& s, size_t at) {
  const uint32_t size = static_cast<uint32_t>(s.size() - at);
  for (int i = 0; i < 4; ++i) s[at + static_cast<size_t>(i)] = static_cast<char>((size >> (24 - 8 * i)) & 0xff);
}
void PutUnityMatrix(std::string& s) {
  for (const uint32_t v : {0x00010000u, 0u, 0u, 0u, 0x00010000u, 0u, 0u, 0u, 0x40000000u}) Put32(s, v);
}

constexpr uint32_t kKeySampleFlags = 0x02000000;     // depends on no other sample
constexpr uint32_t kNonKeySampleFlags = 0x01010000;  // depends on others, not a sync sample

// The NAL units of x264's output without their 4-byte length (b_annexb = 0 writes a length, not a start
// code, in front of each).
std::string Unprefixed(const x264_nal_t& nal) {
  return nal.i_payload > 4
             ? std::string(reinterpret_cast<const char*>(nal.p_payload) + 4, static_cast<size_t>(nal.i_payload - 4))
             : std::string();
}

}  // namespace

struct VideoWriter::Encoder {
  int fd = -1;
  x264_t* x264 = nullptr;
  int width = 0, height = 0;
  uint32_t timescale = 0;        // ticks per second of the track
  uint32_t sample_duration = 0;  // ticks per frame
  uint64_t samples = 0;          // frames in the file
  off_t whole = 0;               // bytes of whole boxes in the file
  std::string sei;               // the headers' SEI (the encoder's settings), in front of the first frame
  cv::Mat yuv;                   // the frame being encoded, I420
  std::string out;               // the fragment being written

  ~Encoder() {
    if (x264) x264_encoder_close(x264);
    if (fd >= 0) ::close(fd);
  }

  // Opens the encoder and writes the file's header (ftyp, the empty moov). "" or the reason.
  std::string Open(const std::string& path, double fps, cv::Size size) {
    width = size.width;
    height = size.height;
    sample_duration = 1000;
    timescale = static_cast<uint32_t>(std::max(1L, std::lround(fps * sample_duration)));
    fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) return std::strerror(errno);
    if (std::string why = OpenX264(fps); !why.empty()) return why;
    x264_nal_t* nals = nullptr;
    int n = 0;
    if (x264_encoder_headers(x264, &nals, &n) < 0) return "libx264 gave no stream headers";
    std::string sps, pps;
    for (int i = 0; i < n; ++i) {
      if (nals[i].i_type == NAL_SPS) sps = Unprefixed(nals[i]);
      if (nals[i].i_type == NAL_PPS) pps = Unprefixed(nals[i]);
      if (nals[i].i_type == NAL_SEI)
        sei.assign(reinterpret_cast<const char*>(nals[i].p_payload), static_cast<size_t>(nals[i].i_payload));
    }
    if (sps.size() < 4 || pps.empty()) return "libx264 gave no SPS or PPS";
    yuv.create(height * 3 / 2, width, CV_8UC1);
    const std::string h = FileHeader(sps, pps);
    if (!WriteAll(fd, h.data(), h.size())) return std::strerror(errno);
    whole = static_cast<off_t>(h.size());
    return "";
  }

  // libx264 for this stream: one thread, no lookahead or B-frames (each frame comes out of the call that
  // takes it in), a keyframe every second of video. "" or the reason.
  std::string OpenX264(double fps) {
    x264_param_t p;
    if (x264_param_default_preset(&p, "ultrafast", nullptr) != 0) return "libx264 has no preset ultrafast";
    p.i_log_level = X264_LOG_NONE;
    p.i_threads = 1;  // deterministic bytes, and the other core is the pipeline's
    p.b_sliced_threads = 0;
    p.i_lookahead_threads = 1;
    p.i_sync_lookahead = 0;  // each frame comes out of the call that takes it in: nothing waits in x264
    p.rc.i_lookahead = 0;
    p.i_bframe = 0;
    p.i_width = width;
    p.i_height = height;
    p.i_csp = X264_CSP_I420;
    p.b_vfr_input = 0;
    p.i_fps_num = timescale;
    p.i_fps_den = sample_duration;
    p.i_timebase_num = sample_duration;
    p.i_timebase_den = timescale;
    // A keyframe every second of video, and only there.
    const int keyint = static_cast<int>(std::max(1L, std::lround(fps)));
    p.i_keyint_max = keyint;
    p.i_keyint_min = keyint;
    p.i_scenecut_threshold = 0;
    p.b_open_gop = 0;
    p.b_repeat_headers = 0;  // SPS and PPS go in the moov's avcC
    p.b_annexb = 0;
    p.b_deterministic = 1;
    x264 = x264_encoder_open(&p);
    if (!x264) return fmt::format("libx264 refused to encode {} x {} at {:g} frames per second", width, height, fps);
    return "";
  }

  // ftyp and the moov of a fragmented MP4 with one H.264 track and no samples (they come in the fragments).
  std::string FileHeader(const std::string& sps, const std::string& pps) const {
    std::string h;
    const size_t ftyp = Begin(h, "ftyp");
    h.append("iso5", 4);
    Put32(h, 512);
    h.append("iso5iso6avc1mp41", 16);
    End(h, ftyp);
    const size_t moov = Begin(h, "moov");
    const size_t mvhd = BeginFull(h, "mvhd", 0, 0);
    Put32(h, 0);     // creation time: none, so that the same frames give the same bytes
    Put32(h, 0);     // modification time
    Put32(h, 1000);  // timescale
    Put32(h, 0);     // duration: in the fragments
    Put32(h, 0x00010000);
    Put16(h, 0x0100);
    PutZeros(h, 10);
    PutUnityMatrix(h);
    PutZeros(h, 24);
    Put32(h, 2);  // next track ID
    End(h, mvhd);
    AppendTrack(h, sps, pps);
    const size_t mvex = Begin(h, "mvex");
    const size_t trex = BeginFull(h, "trex", 0, 0);
    Put32(h, 1);  // track ID
    Put32(h, 1);  // sample description
    Put32(h, sample_duration);
    Put32(h, 0);
    Put32(h, 0);
    End(h, trex);
    End(h, mvex);
    End(h, moov);
    return h;
  }

  // The track's trak box: its header, media header, handler and sample description.
  void AppendTrack(std::string& h, const std::string& sps, const std::string& pps) const {
    const size_t trak = Begin(h, "trak");
    const size_t tkhd = BeginFull(h, "tkhd", 0, 3);  // enabled, in the movie
    Put32(h, 0);
    Put32(h, 0);
    Put32(h, 1);  // track ID
    Put32(h, 0);
    Put32(h, 0);  // duration
    PutZeros(h, 8);
    Put16(h, 0);  // layer
    Put16(h, 0);  // alternate group
    Put16(h, 0);  // volume
    Put16(h, 0);
    PutUnityMatrix(h);
    Put32(h, static_cast<uint32_t>(width) << 16);
    Put32(h, static_cast<uint32_t>(height) << 16);
    End(h, tkhd);
    const size_t mdia = Begin(h, "mdia");
    const size_t mdhd = BeginFull(h, "mdhd", 0, 0);
    Put32(h, 0);
    Put32(h, 0);
    Put32(h, timescale);
    Put32(h, 0);
    Put16(h, 0x55c4);  // language "und"
    Put16(h, 0);
    End(h, mdhd);
    const size_t hdlr = BeginFull(h, "hdlr", 0, 0);
    Put32(h, 0);
    h.append("vide", 4);
    PutZeros(h, 12);
    h.append("VideoHandler", 13);  // with its terminating NUL
    End(h, hdlr);
    const size_t minf = Begin(h, "minf");
    const size_t vmhd = BeginFull(h, "vmhd", 0, 1);
    PutZeros(h, 8);
    End(h, vmhd);
    const size_t dinf = Begin(h, "dinf");
    const size_t dref = BeginFull(h, "dref", 0, 0);
    Put32(h, 1);
    End(h, BeginFull(h, "url ", 0, 1));  // the data are in this file
    End(h, dref);
    End(h, dinf);
    AppendSampleTable(h, sps, pps);
    End(h, minf);
    End(h, mdia);
    End(h, trak);
  }

  // The stbl box: the avc1 sample description with the stream's SPS and PPS, the sample tables empty.
  void AppendSampleTable(std::string& h, const std::string& sps, const std::string& pps) const {
    const size_t stbl = Begin(h, "stbl");
    const size_t stsd = BeginFull(h, "stsd", 0, 0);
    Put32(h, 1);
    const size_t avc1 = Begin(h, "avc1");
    PutZeros(h, 6);
    Put16(h, 1);  // data reference index
    PutZeros(h, 16);
    Put16(h, static_cast<uint32_t>(width));
    Put16(h, static_cast<uint32_t>(height));
    Put32(h, 0x00480000);  // 72 dpi
    Put32(h, 0x00480000);
    Put32(h, 0);
    Put16(h, 1);  // frames per sample
    const std::string compressor = "mrvs libx264";
    Put8(h, static_cast<uint32_t>(compressor.size()));
    h += compressor;
    PutZeros(h, 31 - compressor.size());
    Put16(h, 0x0018);  // depth: colour, no alpha
    Put16(h, 0xffff);
    const size_t avcc = Begin(h, "avcC");
    Put8(h, 1);
    Put8(h, static_cast<uint8_t>(sps[1]));  // profile
    Put8(h, static_cast<uint8_t>(sps[2]));  // its constraint flags
    Put8(h, static_cast<uint8_t>(sps[3]));  // level
    Put8(h, 0xff);                          // 4-byte NAL lengths
    Put8(h, 0xe1);                          // one SPS
    Put16(h, static_cast<uint32_t>(sps.size()));
    h += sps;
    Put8(h, 1);  // one PPS
    Put16(h, static_cast<uint32_t>(pps.size()));
    h += pps;
    End(h, avcc);
    End(h, avc1);
    End(h, stsd);
    for (const char* empty : {"stts", "stsc", "stco"}) {
      const size_t at = BeginFull(h, empty, 0, 0);
      Put32(h, 0);
      End(h, at);
    }
    const size_t stsz = BeginFull(h, "stsz", 0, 0);
    Put32(h, 0);
    Put32(h, 0);
    End(h, stsz);
    End(h, stbl);
  }

  // Encodes one BGR frame and appends its fragment. "" or the reason.
  std::string Encode(const cv::Mat& bgr) {
    cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);  // BT.601, limited range
    x264_picture_t in;
    x264_picture_init(&in);
    in.img.i_csp = X264_CSP_I420;
    in.img.i_plane = 3;
    uint8_t* y = yuv.data;
    const int chroma = (width / 2) * (height / 2);
    in.img.plane[0] = y;
    in.img.plane[1] = y + width * height;
    in.img.plane[2] = y + width * height + chroma;
    in.img.i_stride[0] = width;
    in.img.i_stride[1] = width / 2;
    in.img.i_stride[2] = width / 2;
    in.i_pts = static_cast<int64_t>(samples);
    return Encoded(&in);
  }

  // Whatever libx264 still holds (nothing, with its lookahead off). "" or the reason.
  std::string Flush() {
    while (x264_encoder_delayed_frames(x264) > 0) {
      const std::string error = Encoded(nullptr);
      if (!error.empty()) return error;
    }
    return "";
  }

  std::string Encoded(x264_picture_t* in) {
    x264_nal_t* nals = nullptr;
    int n = 0;
    x264_picture_t pic;
    const int bytes = x264_encoder_encode(x264, &nals, &n, in, &pic);
    if (bytes < 0) return fmt::format("libx264 could not encode frame {}", samples);
    if (bytes == 0) return "";
    size_t payload = samples == 0 ? sei.size() : 0;
    for (int i = 0; i < n; ++i) payload += static_cast<size_t>(nals[i].i_payload);

    out.clear();
    const size_t moof = Begin(out, "moof");
    const size_t mfhd = BeginFull(out, "mfhd", 0, 0);
    Put32(out, static_cast<uint32_t>(samples + 1));  // sequence number
    End(out, mfhd);
    const size_t traf = Begin(out, "traf");
    const size_t tfhd = BeginFull(out, "tfhd", 0, 0x020000);  // offsets from this moof
    Put32(out, 1);
    End(out, tfhd);
    const size_t tfdt = BeginFull(out, "tfdt", 1, 0);
    Put64(out, samples * sample_duration);  // decode time of the frame
    End(out, tfdt);
    const size_t trun = BeginFull(out, "trun", 0, 0x000701);  // data offset; duration, size, flags
    Put32(out, 1);
    const size_t data_offset = out.size();
    Put32(out, 0);
    Put32(out, sample_duration);
    Put32(out, static_cast<uint32_t>(payload));
    Put32(out, pic.b_keyframe ? kKeySampleFlags : kNonKeySampleFlags);
    End(out, trun);
    End(out, traf);
    End(out, moof);
    const uint32_t offset = static_cast<uint32_t>(out.size() - moof + 8);
    for (int i = 0; i < 4; ++i)
      out[data_offset + static_cast<size_t>(i)] = static_cast<char>((offset >> (24 - 8 * i)) & 0xff);
    Put32(out, static_cast<uint32_t>(payload + 8));
    out.append("mdat", 4);
    if (samples == 0) out += sei;
    for (int i = 0; i < n; ++i)
      out.append(reinterpret_cast<const char*>(nals[i].p_payload), static_cast<size_t>(nals[i].i_payload));
    if (!WriteAll(fd, out.data(), out.size())) {
      const int e = errno;
      // Back to the last whole fragment: a cut one would end the file in the middle of a box.
      if (::ftruncate(fd, whole) == 0) ::lseek(fd, whole, SEEK_SET);
      return std::strerror(e);
    }
    whole += static_cast<off_t>(out.size());
    ++samples;
    return "";
  }

  // Closes the file. "" or the reason.
  std::string CloseFile() {
    const int f = fd;
    fd = -1;
    return ::close(f) == 0 ? "" : std::strerror(errno);
  }
};

VideoWriter::VideoWriter(const std::string& path, double fps, cv::Size size) : path_(path), size_(size) {
  if (size.width < 2 || size.height < 2 || size.width % 2 || size.height % 2)
    throw RunError(fmt::format("cannot create {}: H.264 in 4:2:0 needs an even width and height, not {} x {}", path,
                               size.width, size.height));
  if (!(fps > 0.0) || !std::isfinite(fps))
    throw RunError(fmt::format("cannot create {}: frame rate {} is not positive", path, fps));
  auto encoder = std::make_unique<Encoder>();
  const std::string error = encoder->Open(path, fps, size);
  if (!error.empty()) throw RunError("cannot create " + path + ": " + error);
  encoder_ = std::move(encoder);
  for (int i = 0; i < kQueue; ++i) {
    buffers_.emplace_back(size.height, size.width, CV_8UC3);
    prepare_.emplace_back();
    free_.push_back(i);
  }
  writer_ = std::thread(&VideoWriter::WriterLoop, this);
}

void VideoWriter::WriterLoop() {
  while (true) {
    int b;
    bool failed;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return !full_.empty() || closing_; });
      if (full_.empty()) return;  // closing and nothing left
      b = full_.front();
      failed = failed_;
    }
    // Once the writer has failed, queued frames are dropped.
    std::string error;
    if (!failed) {
      const size_t i = static_cast<size_t>(b);
      if (prepare_[i]) {
        try {
          prepared_.create(size_, CV_8UC3);
          prepare_[i](buffers_[i], prepared_);
          if (prepared_.size() != size_ || prepared_.type() != CV_8UC3)
            error = "a prepared frame is not CV_8UC3 of the writer's size";
          else
            error = encoder_->Encode(prepared_);
        } catch (const std::exception& e) {
          error = e.what();
        }
      } else {
        error = encoder_->Encode(buffers_[i]);
      }
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      full_.pop_front();
      free_.push_back(b);
      if (!error.empty() && !failed_) {
        failed_ = true;
        error_ = path_ + ": encoder failed: " + error;
      }
    }
    cv_.notify_all();
  }
}

VideoWriter::~VideoWriter() {
  try {
    Close();
  } catch (const RunError& e) {
    // std::fprintf: fmt::print throws when stderr cannot be written, and a destructor must not throw.
    std::fprintf(stderr, "%s\n", e.what());  // the video is cut: say so even without a Close() call
  }
}

void VideoWriter::Write(const cv::Mat& frame) {
  MRVS_CHECK(frame.size() == size_, "video frame size differs from the writer's for " + path_);
  MRVS_CHECK(frame.type() == CV_8UC3 || frame.type() == CV_8UC1, "video frames must be CV_8UC3 or CV_8UC1");
  Enqueue(frame, nullptr);
}

void VideoWriter::Write(const cv::Mat& source, Prepare prepare) {
  MRVS_CHECK(prepare != nullptr, "a video frame to prepare needs a Prepare for " + path_);
  Enqueue(source, std::move(prepare));
}

void VideoWriter::Enqueue(const cv::Mat& frame, Prepare prepare) {
  if (!encoder_) {
    if (!error_.empty()) throw RunError(error_);
    throw RunError("video " + path_ + " is already closed");
  }
  int b;
  {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !free_.empty() || failed_; });
    if (failed_) {
      reported_ = true;
      throw RunError(error_);
    }
    b = free_.back();  // the one freed last: its pages are in memory already, and in the cache
    free_.pop_back();
  }
  cv::Mat& dst = buffers_[static_cast<size_t>(b)];
  if (prepare)
    frame.copyTo(dst);  // as it is: the Prepare reads it on the writer thread
  else if (frame.type() == CV_8UC1)
    cv::cvtColor(frame, dst, cv::COLOR_GRAY2BGR);
  else
    frame.copyTo(dst);
  prepare_[static_cast<size_t>(b)] = std::move(prepare);
  {
    std::lock_guard<std::mutex> lock(mu_);
    full_.push_back(b);
  }
  cv_.notify_all();
  ++frames_;
}

void VideoWriter::Drain() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return full_.empty() || failed_; });
}

void VideoWriter::Finish() {
  if (!encoder_) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
  std::string error = failed_ ? "" : encoder_->Flush();
  const std::string close_error = encoder_->CloseFile();
  if (error.empty()) error = close_error;
  encoder_.reset();
  if (error_.empty() && !error.empty()) error_ = path_ + ": encoder failed: " + error;
}

void VideoWriter::Close() {
  Finish();
  if (!error_.empty() && !reported_) {
    reported_ = true;
    throw RunError(error_);
  }
}

}  // namespace mrvs::io
