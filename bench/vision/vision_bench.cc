// Speed of the camera: render (OSMesa), extract (each backend), render + extract, at 640 x 480, per frame;
// and ViSP's vpImageSimulator drawing the same scene, timed in the same run; the run ends with the ratio of
// the two medians.
// Every benchmark reports the median per frame (counter median_us) next to Google Benchmark's mean.
//   build/<dir>/bench/vision_bench [--benchmark_min_time=2]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "mrvs/render/scene_renderer.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/feature.h"
#include "visp_simulator_scene.h"

namespace mrvs::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDiscRadiusM = 0.02;
const Eigen::Vector2d kCamera(0.2854, 0.4022);

double g_render_median_us = 0.0, g_visp_median_us = 0.0;  // set by BM_Render and BM_VispImageSimulator

double Micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Frame i of a moving scene: the target circling 5 cm around the camera's axis, the camera turning.
struct Pose {
  Eigen::Vector2d p_WC, p_WO;
  double theta;
};
Pose PoseAt(int i) {
  const double a = 0.05 * i;
  return {kCamera, kCamera + 0.05 * Eigen::Vector2d(std::cos(a), std::sin(a)), 0.3 + 0.01 * i};
}

vision::FeatureParams Backend(int b) {
  vision::FeatureParams p;
  p.backend = b == 0 ? vision::FeatureBackend::kOpenCv : vision::FeatureBackend::kVispDot2;
  return p;
}

void BM_Render(benchmark::State& state) {
  const vision::CameraParams cam;
  render::SceneRenderer renderer(cam, kDiscRadiusM, 1);
  std::vector<double> t;
  int i = 0;
  for (auto _ : state) {
    const Pose p = PoseAt(i++);
    benchmark::DoNotOptimize(renderer.Render(p.p_WC, p.theta, p.p_WO).data);
    t.push_back(renderer.last_render_time_us());
  }
  g_render_median_us = Median(t);
  state.counters["median_us"] = g_render_median_us;
}
BENCHMARK(BM_Render)->Unit(benchmark::kMicrosecond);

void BM_Extract(benchmark::State& state) {
  const vision::CameraParams cam;
  render::SceneRenderer renderer(cam, kDiscRadiusM, 1);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 64; ++i) {
    const Pose p = PoseAt(i);
    frames.push_back(renderer.Render(p.p_WC, p.theta, p.p_WO).clone());
  }
  auto extractor = vision::MakeFeatureExtractor(Backend(static_cast<int>(state.range(0))), cam);
  std::vector<double> t;
  int i = 0, invalid = 0;
  for (auto _ : state) {
    const vision::Feature f = extractor->Extract(frames[i++ % frames.size()]);
    invalid += !f.valid;
    t.push_back(f.extract_time_us);
  }
  state.counters["median_us"] = Median(t);
  state.counters["invalid"] = invalid;
  state.SetLabel(state.range(0) == 0 ? "opencv" : "visp_dot2");
}
BENCHMARK(BM_Extract)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_RenderExtract(benchmark::State& state) {
  const vision::CameraParams cam;
  render::SceneRenderer renderer(cam, kDiscRadiusM, 1);
  auto extractor = vision::MakeFeatureExtractor(Backend(static_cast<int>(state.range(0))), cam);
  std::vector<double> t;
  int i = 0, invalid = 0;
  for (auto _ : state) {
    const Pose p = PoseAt(i++);
    const auto start = Clock::now();
    const vision::Feature f = extractor->Extract(renderer.Render(p.p_WC, p.theta, p.p_WO));
    t.push_back(Micros(start, Clock::now()));
    invalid += !f.valid;
  }
  state.counters["median_us"] = Median(t);
  state.counters["invalid"] = invalid;
  state.SetLabel(state.range(0) == 0 ? "opencv" : "visp_dot2");
}
BENCHMARK(BM_RenderExtract)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// ViSP's vpImageSimulator on the same scene. Its median and BM_Render's are compared at the end of the run
// (main below). The two are not interleaved frame by frame: interleaved, the renderer's two threads came out
// twice as slow, as if sharing one core.
void BM_VispImageSimulator(benchmark::State& state) {
  const vision::CameraParams cam;
  // The scene as a texture for vpImageSimulator: the footprint drawn by the renderer at twice the resolution.
  vision::CameraParams fine = cam;
  fine.width_px *= 2;
  fine.height_px *= 2;
  fine.focal_px *= 2;
  fine.principal_point_px = {2 * cam.principal_point_px[0] + 0.5, 2 * cam.principal_point_px[1] + 0.5};
  render::SceneRenderer texture_renderer(fine, kDiscRadiusM, 1);
  const Pose ref = PoseAt(0);
  VispSimulatorScene visp(cam, texture_renderer.Render(ref.p_WC, ref.theta, ref.p_WO).clone());
  std::vector<double> t;
  int i = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    benchmark::DoNotOptimize(visp.Render(0.01 * i++, 0.0, 0.0).data);
    t.push_back(Micros(start, Clock::now()));
  }
  g_visp_median_us = Median(t);
  state.counters["median_us"] = g_visp_median_us;
}
BENCHMARK(BM_VispImageSimulator)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mrvs::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  using mrvs::bench::g_render_median_us, mrvs::bench::g_visp_median_us;
  if (g_render_median_us > 0.0 && g_visp_median_us > 0.0)
    fmt::print("vpImageSimulator / SceneRenderer, median per frame: {:.0f} us / {:.0f} us = {:.2f}\n", g_visp_median_us,
               g_render_median_us, g_visp_median_us / g_render_median_us);
  return 0;
}
