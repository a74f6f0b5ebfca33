#include "mrvs/pipeline/run_logger.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

WorldVideo::WorldVideo(const scenario::Scenario& s, const std::string& path)
    : view_(s),
      video_(path, 1.0 / s.timing.output_period_sec, cv::Size(WorldView::kWidth, WorldView::kHeight)),
      worker_(/*depth=*/4, [this](Job& job) { Draw(job); }) {}

WorldVideo::~WorldVideo() {
  const std::string e = Close();
  // std::fprintf: fmt::print throws when stderr cannot be written, and a destructor must not throw.
  if (!e.empty()) std::fprintf(stderr, "%s\n", e.c_str());
}

void WorldVideo::Draw(Job& job) {
  for (const auto& [t, e] : job.errors) view_.AddError(t, e);
  video_.Write(view_.Draw(job.frame));
  job.errors.clear();
}

void WorldVideo::Submit(const WorldFrame& frame) {
  pending_.frame = frame;
  worker_.Submit(std::move(pending_));
  pending_ = worker_.Recycled();  // a drawn job's buffer
  pending_.errors.clear();
}

void WorldVideo::Drain() {
  worker_.Drain();  // the thread is idle now: nothing else uses the writer until the next Submit
  video_.Drain();
}

std::string WorldVideo::Close() {
  if (closed_) return "";
  closed_ = true;
  std::string first = worker_.Close();
  try {
    video_.Close();
  } catch (const RunError& e) {
    if (first.empty()) first = e.what();
  }
  return first;
}

RunLogger::RunLogger(const scenario::Scenario& s, const std::string& out_dir, int num_inputs, bool video,
                     size_t arm_steps)
    : out_dir_(out_dir),
      num_inputs_(num_inputs),
      errors_csv_(summary::InRun(out_dir, summary::RunFile::kErrors), summary::Columns(summary::RunFile::kErrors)),
      frames_csv_(summary::InRun(out_dir, summary::RunFile::kFrames),
                  summary::Columns(summary::RunFile::kFrames, num_inputs)),
      timing_csv_(summary::InRun(out_dir, summary::RunFile::kTiming), summary::Columns(summary::RunFile::kTiming)) {
  if (video) world_video_ = std::make_unique<WorldVideo>(s, summary::InRun(out_dir, summary::RunFile::kWorldVideo));
  samples_.t_sec.reserve(arm_steps);
  samples_.e_x.reserve(arm_steps);
  samples_.e_y.reserve(arm_steps);
  cells_.reserve(static_cast<size_t>(16 + 2 * num_inputs));
}

void RunLogger::ErrorRow(double t, const Eigen::Vector2d& p_WO, const Eigen::Vector2d& x_ref, const arm::ArmState& st) {
  const Eigen::Vector2d e = p_WO - st.p_WC_m;
  errors_csv_.Row({t, p_WO.x(), p_WO.y(), st.p_WC_m.x(), st.p_WC_m.y(), e.x(), e.y(), x_ref.x(), x_ref.y(), st.q_rad[0],
                   st.q_rad[1], st.tau_nm[0], st.tau_nm[1], st.tau_dist_hat_nm[0], st.tau_dist_hat_nm[1]});
  samples_.t_sec.push_back(t);
  samples_.e_x.push_back(e.x());
  samples_.e_y.push_back(e.y());
  if (world_video_) world_video_->AddError(t, e.norm());
}

void RunLogger::FrameRow(const FrameRecord& r, const Eigen::Vector2d& e_true) {
  const mrvs::lcmt_mrvs_feature& f = r.feature;
  const double nan = std::nan("");
  cells_.clear();
  auto cell = [&](double v) { cells_.push_back(std::isnan(v) ? "nan" : FormatDouble(v)); };
  cell(r.index);
  cell(r.t_capture_sec);
  cell(r.valid ? 1 : 0);
  cell(r.valid ? f.u_px : nan);
  cell(r.valid ? f.v_px : nan);
  cell(f.u_true_px);
  cell(f.v_true_px);
  cell(f.area_px);
  cell(r.e_meas.x());
  cell(r.e_meas.y());
  cell(e_true.x());
  cell(e_true.y());
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < num_inputs_; ++j) cell(r.inputs(a, j));
  cell(r.disturbance_estimate[0]);
  cell(r.disturbance_estimate[1]);
  cell(r.switched ? 1 : 0);
  cells_.push_back(r.valid ? "" : f.reason);  // quoted by the writer where needed (RFC 4180)
  frames_csv_.TextRow(cells_);
}

double RunLogger::DrawWorld(const FrameRecord& r, const Eigen::Vector2d& p_WO) {
  if (!world_video_) return 0;
  const auto t0 = Clock::now();
  const arm::ArmState& st = r.at_capture;
  // The scene at the capture instant (the camera pose of the request).
  world_video_->Submit({r.t_capture_sec, st.q_rad, st.p_WC_m, p_WO, st.theta_rad, r.valid, r.switched});
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

void RunLogger::TimingRow(int frame, const summary::StageTimes& us) {
  std::vector<double> row = {static_cast<double>(frame)};
  row.insert(row.end(), us.begin(), us.end());
  timing_csv_.Row(row);
}

void RunLogger::EndFrame(int frame) {
  if (frame % 25 != 0) return;
  errors_csv_.Flush();
  frames_csv_.Flush();
  timing_csv_.Flush();
}

std::string RunLogger::Close() {
  std::string first;
  auto close = [&](auto& w) {
    try {
      w.Close();
    } catch (const RunError& e) {
      if (first.empty()) first = e.what();
    }
  };
  close(errors_csv_);
  close(frames_csv_);
  close(timing_csv_);
  if (world_video_) {
    const std::string e = world_video_->Close();
    if (first.empty()) first = e;
  }
  return first;
}

void RunLogger::Discard() {
  Close();
  std::error_code ec;  // a file that cannot be removed stays
  for (const summary::RunFile f : {summary::RunFile::kErrors, summary::RunFile::kFrames, summary::RunFile::kTiming})
    std::filesystem::remove(summary::InRun(out_dir_, f), ec);
  if (world_video_) std::filesystem::remove(summary::InRun(out_dir_, summary::RunFile::kWorldVideo), ec);
}

}  // namespace mrvs::pipeline
