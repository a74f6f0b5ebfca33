// render_floor: the camera's render against OSMesa's own floor, per frame, at both image sizes the shipped
// scenarios use (640 x 480, f = 800 px: config/default.yaml; 960 x 720, f = 1600 px: the paper_fig9_*
// ones). Five figures, measured in rounds that take turns (so that a busy machine slows all alike):
//   render        SceneRenderer::Render as the pipeline runs it (anti-aliased disc, the scenario's effects)
//   no_aa         the same scene without anti-aliasing (camera.supersampling = 1)
//   clear_read    OSMesa's floor: clear the renderer's own 8-bit framebuffer and read it back
//   flat_read     llvmpipe's floor for a drawn frame: the same full-image quad in one constant grey (no
//                 texture, nothing interpolated), into the same framebuffer, and read back
//   read          the read-back alone
// Prints one JSON object per size, with render / no_aa, render / clear_read, render / flat_read and
// flat_read / clear_read (medians over the frames), and the renderer's start-up: its construction (context,
// shaders compiled, texture made and uploaded, one warm-up frame; the first renderer of the process also
// creates llvmpipe's threads) and the texture alone.
//   usage: build/release/bench/render_floor [FRAMES=400]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <fmt/core.h>
#include <opencv2/core.hpp>

#include "mrvs/render/gl_api.h"
#include "mrvs/render/osmesa_library.h"
#include "mrvs/render/plane_texture.h"
#include "mrvs/render/scene_renderer.h"
#include "mrvs/vision/params.h"

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Frame i: the target circling 5 cm around the camera's axis, the camera turning (as in vision_bench).
struct Pose {
  Eigen::Vector2d p_WC, p_WO;
  double theta;
};
Pose PoseAt(int i) {
  const Eigen::Vector2d c(0.2854, 0.4022);
  const double a = 0.05 * i;
  return {c, c + 0.05 * Eigen::Vector2d(std::cos(a), std::sin(a)), 0.3 + 0.01 * i};
}

template <typename F>
F Gl(const char* name) {
  auto f = reinterpret_cast<F>(mrvs::render::OsMesa().GetProcAddress(name));
  if (!f) {
    fmt::print(stderr, "render_floor: OSMesa has no {}\n", name);
    std::exit(1);
  }
  return f;
}

// A program that shades every fragment of a quad given in clip coordinates one constant grey, and the
// quad covering the whole viewport, made in the context current now.
struct FlatQuad {
  const mrvs::render::GlApi* g = nullptr;
  GLuint program = 0, vao = 0, vbo = 0;

  explicit FlatQuad(const mrvs::render::GlApi& api) : g(&api) {
    const char* vs =
        "#version 330 core\nlayout(location = 0) in vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n";
    const char* fs = "#version 330 core\nout vec4 colour;\nvoid main() { colour = vec4(0.6, 0.6, 0.6, 1.0); }\n";
    program = g->CreateProgram();
    for (auto [kind, source] : {std::pair{GLenum{GL_VERTEX_SHADER}, vs}, std::pair{GLenum{GL_FRAGMENT_SHADER}, fs}}) {
      const GLuint s = g->CreateShader(kind);
      g->ShaderSource(s, 1, &source, nullptr);
      g->CompileShader(s);
      g->AttachShader(program, s);
      g->DeleteShader(s);
    }
    g->LinkProgram(program);
    GLint ok = 0;
    g->GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      fmt::print(stderr, "render_floor: the flat program does not link\n");
      std::exit(1);
    }
    const float corners[] = {-1.0f, -1.0f, 1.0f, -1.0f, -1.0f, 1.0f, 1.0f, 1.0f};
    g->GenVertexArrays(1, &vao);
    g->BindVertexArray(vao);
    g->GenBuffers(1, &vbo);
    g->BindBuffer(GL_ARRAY_BUFFER, vbo);
    g->BufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    g->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    g->EnableVertexAttribArray(0);
  }
  // Draws the quad (blending off) into the bound framebuffer.
  void Draw() const {
    g->UseProgram(program);
    g->BindVertexArray(vao);
    g->Disable(GL_BLEND);
    g->DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }
};

void Measure(int width, int height, double focal, int frames) {
  mrvs::vision::CameraParams cam;
  cam.width_px = width;
  cam.height_px = height;
  cam.focal_px = focal;
  cam.principal_point_px = {width / 2.0, height / 2.0};
  mrvs::vision::CameraParams plain = cam;
  plain.supersampling = 1;
  const auto c0 = Clock::now();
  mrvs::render::SceneRenderer renderer(cam, 0.02, 1);
  const double start_ms = std::chrono::duration<double, std::milli>(Clock::now() - c0).count();
  const auto c1 = Clock::now();
  const mrvs::render::PlaneTexture texture = mrvs::render::MakePlaneTexture(2);
  const double texture_ms = std::chrono::duration<double, std::milli>(Clock::now() - c1).count();
  mrvs::render::SceneRenderer no_aa(plain, 0.02, 1);
  auto clear_colour = Gl<void (*)(GLfloat, GLfloat, GLfloat, GLfloat)>("glClearColor");
  auto clear = Gl<void (*)(GLbitfield)>("glClear");
  auto read_pixels = Gl<void (*)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*)>("glReadPixels");
  auto finish = Gl<void (*)()>("glFinish");
  cv::Mat buffer(height, width, CV_8UC1);
  const mrvs::render::GlApi api = mrvs::render::GlApi::Load();  // no_aa's context is the current one
  const FlatQuad flat(api);
  std::vector<double> t_render, t_no_aa, t_clear_read, t_flat_read, t_read;
  for (int i = -10; i < frames; ++i) {  // the first 10: warm-up
    const Pose p = PoseAt(i);
    renderer.Render(p.p_WC, p.theta, p.p_WO);
    const double r = renderer.last_render_time_us();
    no_aa.Render(p.p_WC, p.theta, p.p_WO);
    const double n = no_aa.last_render_time_us();
    // no_aa's context is current with its framebuffer bound: the same size and format as the renderer's.
    const auto t0 = Clock::now();
    clear_colour(0.5f, 0.5f, 0.5f, 1.0f);
    clear(GL_COLOR_BUFFER_BIT);
    read_pixels(0, 0, width, height, GL_RED, GL_UNSIGNED_BYTE, buffer.data);
    const auto t1 = Clock::now();
    finish();
    const auto t2 = Clock::now();
    read_pixels(0, 0, width, height, GL_RED, GL_UNSIGNED_BYTE, buffer.data);
    const auto t3 = Clock::now();
    flat.Draw();
    read_pixels(0, 0, width, height, GL_RED, GL_UNSIGNED_BYTE, buffer.data);
    const auto t4 = Clock::now();
    if (i == 0 && buffer.at<uint8_t>(height / 2, width / 2) != 153) {  // 0.6 of 255
      fmt::print(stderr, "render_floor: the flat quad did not reach the framebuffer ({})\n",
                 buffer.at<uint8_t>(height / 2, width / 2));
      std::exit(1);
    }
    if (i < 0) continue;
    t_render.push_back(r);
    t_no_aa.push_back(n);
    t_clear_read.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    t_read.push_back(std::chrono::duration<double, std::micro>(t3 - t2).count());
    t_flat_read.push_back(std::chrono::duration<double, std::micro>(t4 - t3).count());
  }
  const double render = Median(t_render), plain_us = Median(t_no_aa), floor = Median(t_clear_read);
  const double flat_us = Median(t_flat_read);
  fmt::print(
      R"({{"width": {}, "height": {}, "frames": {}, "renderer": "{}", "render_us": {:.1f}, "no_aa_us": {:.1f}, )"
      R"("clear_read_us": {:.1f}, "flat_read_us": {:.1f}, "read_us": {:.1f}, "render_over_no_aa": {:.3f}, )"
      R"("render_over_clear_read": {:.3f}, "render_over_flat_read": {:.3f}, "flat_read_over_clear_read": {:.3f}, )"
      R"("start_ms": {:.1f}, "texture_ms": {:.1f}, "texels": {}}})"
      "\n",
      width, height, frames, renderer.gl_renderer(), render, plain_us, floor, flat_us, Median(t_read),
      render / plain_us, render / floor, render / flat_us, flat_us / floor, start_ms, texture_ms, texture.texels.cols);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 400;
  if (frames < 1) {
    fmt::print(stderr, "usage: render_floor [FRAMES=400]\n");
    return 2;
  }
  Measure(640, 480, 800.0, frames);
  Measure(960, 720, 1600.0, frames);
  return 0;
}
