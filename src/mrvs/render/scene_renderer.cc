#include "mrvs/render/scene_renderer.h"

#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include <fmt/core.h>
#include <opencv2/core.hpp>

#include "mrvs/common/error.h"
#include "mrvs/render/gl_api.h"
#include "mrvs/render/osmesa_library.h"

namespace mrvs::render {

namespace {

// Every vertex: camera-frame position p_C [m], texture coordinate (world position / tile size), and the
// disc-local position (p_W - p_WO) / disc radius. Computed in double on the CPU, so the only float
// arithmetic left to GL is the projection of points within a metre of the camera.
constexpr int kFloatsPerVertex = 7;
constexpr int kPlaneVertices = 4;      // triangle strip covering the view
constexpr int kDiscVertices = 4;       // triangle strip around the disc
constexpr double kQuadMarginPx = 2.0;  // the quads reach this far beyond the image / the disc edge
constexpr int kWindowSide = 16;        // the OSMesa window buffer; the image goes to a framebuffer object

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 p_C;
layout(location = 1) in vec2 tex_uv;
layout(location = 2) in vec2 q_disc;
uniform mat4 projection;
out vec2 v_tex;
out vec2 v_q;
void main() {
  gl_Position = projection * vec4(p_C, 1.0);
  v_tex = tex_uv;
  v_q = q_disc;
}
)";

// The plane: its texture, scaled by the lighting gain.
const char* kPlaneFragmentShader = R"(#version 330 core
in vec2 v_tex;
in vec2 v_q;
uniform sampler2D plane;
uniform float gain;
out vec4 colour;
void main() {
  float g = clamp(texture(plane, v_tex).r * gain, 0.0, 1.0);
  colour = vec4(g, g, g, 1.0);
}
)";

// The disc: coverage of the pixel from s x s regular sub-pixel samples (sample (a, b) at offset
// ((a + 1/2) / s - 1/2, (b + 1/2) / s - 1/2) pixels from the pixel centre), found through the exact screen
// derivatives of the disc-local position (affine in window coordinates: the plane faces the camera).
// Blended over the plane with alpha = coverage; pixels the disc cannot reach are left untouched.
const char* kDiscFragmentShader = R"(#version 330 core
in vec2 v_tex;
in vec2 v_q;
uniform float disc_level;
uniform float gain;
uniform int samples;
out vec4 colour;
void main() {
  vec2 dx = dFdx(v_q);
  vec2 dy = dFdy(v_q);
  float r = length(v_q);
  float reach = 0.5 * (length(dx) + length(dy));  // farthest sample from the pixel centre, disc units
  float coverage;
  if (r - 1.0 > reach) {
    discard;
  } else if (1.0 - r > reach) {
    coverage = 1.0;
  } else {
    int inside = 0;
    float step = 1.0 / float(samples);
    for (int a = 0; a < samples; ++a) {
      for (int b = 0; b < samples; ++b) {
        vec2 q = v_q + dx * ((float(a) + 0.5) * step - 0.5) + dy * ((float(b) + 0.5) * step - 0.5);
        if (dot(q, q) <= 1.0) ++inside;
      }
    }
    if (inside == 0) discard;
    coverage = float(inside) / float(samples * samples);
  }
  float g = clamp(disc_level * gain, 0.0, 1.0);
  colour = vec4(g, g, g, coverage);
}
)";

}  // namespace

Eigen::Matrix4d GlProjection(const vision::CameraParams& camera, double near_m, double far_m) {
  // Window coordinates of a camera-frame point: x_w = f x_C / z_C + u0 + 1/2 (pixel i spans [i, i + 1] in
  // window coordinates, its centre i + 1/2 is u = i), likewise y_w with v. With NDC x = 2 x_w / W - 1 and
  // clip w = z_C, x_clip = (2 f / W) x_C + (2 (u0 + 1/2) / W - 1) z_C. Window row y_w = v + 1/2 is memory
  // row v of the OSMesa buffer (its row 0 is window y in [0, 1]), so memory rows are image rows.
  const double W = camera.width_px, H = camera.height_px, f = camera.focal_px;
  const double u0 = camera.principal_point_px[0], v0 = camera.principal_point_px[1];
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * f / W;
  P(0, 2) = 2.0 * (u0 + 0.5) / W - 1.0;
  P(1, 1) = 2.0 * f / H;
  P(1, 2) = 2.0 * (v0 + 0.5) / H - 1.0;
  P(2, 2) = (far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = 1.0;
  return P;
}

struct SceneRenderer::Gl {
  const OsMesaApi* os = nullptr;  // set before the context
  OSMesaContext context = nullptr;
  GlApi api;
  GLuint plane_program = 0, disc_program = 0;
  GLuint vao = 0, vbo = 0, texture = 0;
  GLuint framebuffer = 0, colour = 0;  // the image, one 8-bit channel

  // Destroying the context frees every object it holds (deleting them one by one would need the context
  // current, and another renderer's may be).
  ~Gl() {
    if (context != nullptr) os->DestroyContext(context);
  }

  GLuint Compile(GLenum kind, const char* source, const char* what) const {
    GLuint s = api.CreateShader(kind);
    api.ShaderSource(s, 1, &source, nullptr);
    api.CompileShader(s);
    GLint ok = 0;
    api.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      std::array<char, 2048> log{};
      api.GetShaderInfoLog(s, log.size(), nullptr, log.data());
      api.DeleteShader(s);
      throw RunError(fmt::format("renderer: the {} shader does not compile: {}", what, log.data()));
    }
    return s;
  }

  GLuint Link(const char* fragment_source, const char* what) const {
    GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader, "vertex");
    GLuint fs = Compile(GL_FRAGMENT_SHADER, fragment_source, what);
    GLuint p = api.CreateProgram();
    api.AttachShader(p, vs);
    api.AttachShader(p, fs);
    api.LinkProgram(p);
    api.DeleteShader(vs);
    api.DeleteShader(fs);
    GLint ok = 0;
    api.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      std::array<char, 2048> log{};
      api.GetProgramInfoLog(p, log.size(), nullptr, log.data());
      api.DeleteProgram(p);
      throw RunError(fmt::format("renderer: the {} program does not link: {}", what, log.data()));
    }
    return p;
  }

  void CheckError(const char* where) const {
    const GLenum e = api.GetError();
    if (e != GL_NO_ERROR) throw RunError(fmt::format("renderer: OpenGL error {} {}", e, where));
  }
};

SceneRenderer::SceneRenderer(const vision::CameraParams& camera, double disc_radius_m, uint64_t seed)
    : camera_(camera),
      disc_radius_m_(disc_radius_m),
      seed_(seed),
      texture_(MakePlaneTexture(seed)),
      effects_(camera, seed),
      gl_(std::make_unique<Gl>()),
      rgba_(kWindowSide * kWindowSide * 4),
      vertices_(static_cast<size_t>(kFloatsPerVertex) * (kPlaneVertices + kDiscVertices)) {
  MRVS_CHECK(disc_radius_m > 0.0, "the target disc radius must be positive");
  MRVS_CHECK(camera.supersampling >= 1, "supersampling must be at least 1");

  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  gl_->os = &OsMesa();  // waits for the library if StartLoadingOsMesa is still opening it
  gl_->context = gl_->os->CreateContextAttribs(attribs, nullptr);
  if (gl_->context == nullptr) throw RunError("renderer: OSMesa cannot create an OpenGL 3.3 core context");
  MakeCurrent();
  gl_->api = GlApi::Load();
  const GlApi& g = gl_->api;
  const GLubyte* name = g.GetString(GL_RENDERER);
  gl_renderer_ = name ? reinterpret_cast<const char*>(name) : "unknown";

  gl_->plane_program = gl_->Link(kPlaneFragmentShader, "plane");
  gl_->disc_program = gl_->Link(kDiscFragmentShader, "disc");
  g.GenTextures(1, &gl_->texture);

  // One vertex buffer for both quads, allocated once and rewritten every frame.
  g.GenVertexArrays(1, &gl_->vao);
  g.BindVertexArray(gl_->vao);
  g.GenBuffers(1, &gl_->vbo);
  g.BindBuffer(GL_ARRAY_BUFFER, gl_->vbo);
  g.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(float)), nullptr, GL_DYNAMIC_DRAW);
  const GLsizei stride = kFloatsPerVertex * sizeof(float);
  g.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(0));
  g.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(3 * sizeof(float)));
  g.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(5 * sizeof(float)));
  g.EnableVertexAttribArray(0);
  g.EnableVertexAttribArray(1);
  g.EnableVertexAttribArray(2);

  // The image is drawn into a one-channel 8-bit framebuffer object and read straight into clean_: the OSMesa
  // window buffer (rgba_) is only what the context needs to be current and is never drawn into.
  g.GenRenderbuffers(1, &gl_->colour);
  g.GenFramebuffers(1, &gl_->framebuffer);
  Configure(/*upload_texture=*/true);
}

void SceneRenderer::Reset(const vision::CameraParams& camera, double disc_radius_m, uint64_t seed) {
  MRVS_CHECK(disc_radius_m > 0.0, "the target disc radius must be positive");
  MRVS_CHECK(camera.supersampling >= 1, "supersampling must be at least 1");
  camera_ = vision::CameraModel(camera);
  disc_radius_m_ = disc_radius_m;
  const bool new_texture = seed != seed_;
  if (new_texture) texture_ = MakePlaneTexture(seed);
  seed_ = seed;
  effects_ = ImageEffects(camera, seed);
  Configure(new_texture);
}

void SceneRenderer::Configure(bool upload_texture) {
  const vision::CameraParams& camera = camera_.params();
  clean_.create(camera.height_px, camera.width_px, CV_8UC1);  // reallocated only for another size
  image_.create(camera.height_px, camera.width_px, CV_8UC1);
  MakeCurrent();
  const GlApi& g = gl_->api;

  // Projection, the same for both programs (near and far planes bracket the target plane).
  const Eigen::Matrix4f P = GlProjection(camera, 0.5 * camera.depth_m, 2.0 * camera.depth_m).cast<float>();
  for (GLuint p : {gl_->plane_program, gl_->disc_program}) {
    g.UseProgram(p);
    g.UniformMatrix4fv(g.GetUniformLocation(p, "projection"), 1, GL_FALSE, P.data());  // column-major
    g.Uniform1f(g.GetUniformLocation(p, "gain"), static_cast<float>(camera.light_gain));
  }
  g.UseProgram(gl_->plane_program);
  g.Uniform1i(g.GetUniformLocation(gl_->plane_program, "plane"), 0);
  g.UseProgram(gl_->disc_program);
  g.Uniform1f(g.GetUniformLocation(gl_->disc_program, "disc_level"), kDiscLevel / 255.0f);
  g.Uniform1i(g.GetUniformLocation(gl_->disc_program, "samples"), camera.supersampling);

  // Plane texture, repeated over the plane.
  g.ActiveTexture(GL_TEXTURE0);
  g.BindTexture(GL_TEXTURE_2D, gl_->texture);
  if (upload_texture) {
    g.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    g.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, texture_.texels.cols, texture_.texels.rows, 0, GL_RED, GL_UNSIGNED_BYTE,
                 texture_.texels.data);
    g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    mipmapped_ = false;
  }
  // A texel covering at least a pixel is only ever magnified: bilinear filtering is all it needs. Smaller
  // texels need mipmaps (trilinear filtering), made once for the texels they are of.
  const bool magnified = texture_.texel_m / camera_.metres_per_px() >= 1.0;
  if (!magnified && !mipmapped_) {
    g.GenerateMipmap(GL_TEXTURE_2D);
    mipmapped_ = true;
  }
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, magnified ? GL_LINEAR : GL_LINEAR_MIPMAP_LINEAR);
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);

  // The framebuffer at the image's size.
  g.BindRenderbuffer(GL_RENDERBUFFER, gl_->colour);
  if (framebuffer_size_ != cv::Size(camera.width_px, camera.height_px)) {
    g.RenderbufferStorage(GL_RENDERBUFFER, GL_R8, camera.width_px, camera.height_px);
    framebuffer_size_ = cv::Size(camera.width_px, camera.height_px);
  }
  g.BindFramebuffer(GL_FRAMEBUFFER, gl_->framebuffer);
  g.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, gl_->colour);
  if (g.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RunError("renderer: the 8-bit framebuffer object is incomplete");

  g.Viewport(0, 0, camera.width_px, camera.height_px);
  g.Disable(GL_DEPTH_TEST);
  g.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  g.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_->CheckError("while setting up the renderer");
  // The software rasteriser compiles its shader variants on first use (~0.1 s): do it now, not in frame 1.
  Rasterise(Eigen::Vector2d::Zero(), 0.0, Eigen::Vector2d::Zero());
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::MakeCurrent() {
  if (gl_->os->GetCurrentContext() == gl_->context) return;
  if (!gl_->os->MakeCurrent(gl_->context, rgba_.data(), GL_UNSIGNED_BYTE, kWindowSide, kWindowSide))
    throw RunError("renderer: OSMesa cannot bind its colour buffer");
}

const cv::Mat& SceneRenderer::Render(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& p_WO) {
  const auto start = std::chrono::steady_clock::now();
  Rasterise(p_WC, theta_rad, p_WO);
  effects_.Apply(clean_, &image_);
  last_render_time_us_ = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return image_;
}

void SceneRenderer::Rasterise(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& p_WO) {
  MakeCurrent();
  const GlApi& g = gl_->api;
  const vision::CameraParams& c = camera_.params();
  const Eigen::Matrix2d R = vision::CameraRotation(theta_rad);
  const double z = c.depth_m, tile = texture_.tile_m();

  // Texture coordinates p_W / tile, shifted by whole tiles (the same shift for every vertex of the frame)
  // so that float keeps texel precision anywhere on the plane.
  const Eigen::Vector2d tile_shift = (p_WC / tile).array().floor();
  float* out = vertices_.data();
  auto put = [&](const Eigen::Vector2d& p_W, const Eigen::Vector2d& q) {
    const Eigen::Vector2d xy_C = R * (p_W - p_WC);
    const Eigen::Vector2d st = p_W / tile - tile_shift;
    *out++ = static_cast<float>(xy_C.x());
    *out++ = static_cast<float>(xy_C.y());
    *out++ = static_cast<float>(z);
    *out++ = static_cast<float>(st.x());
    *out++ = static_cast<float>(st.y());
    *out++ = static_cast<float>(q.x());
    *out++ = static_cast<float>(q.y());
  };
  // The plane: the image's footprint on the plane, a little wider.
  const double m = kQuadMarginPx;
  for (const auto& uv : {Eigen::Vector2d(-m, -m), Eigen::Vector2d(c.width_px + m, -m),
                         Eigen::Vector2d(-m, c.height_px + m), Eigen::Vector2d(c.width_px + m, c.height_px + m)})
    put(camera_.BackProject(p_WC, theta_rad, uv), Eigen::Vector2d::Zero());
  // The disc: a square around it, reaching kQuadMarginPx beyond its edge.
  const double h = disc_radius_m_ + m * camera_.metres_per_px();
  for (const auto& d : {Eigen::Vector2d(-h, -h), Eigen::Vector2d(h, -h), Eigen::Vector2d(-h, h), Eigen::Vector2d(h, h)})
    put(p_WO + d, d / disc_radius_m_);

  g.BindVertexArray(gl_->vao);
  g.BindBuffer(GL_ARRAY_BUFFER, gl_->vbo);
  g.BufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(vertices_.size() * sizeof(float)), vertices_.data());
  g.UseProgram(gl_->plane_program);
  g.BindTexture(GL_TEXTURE_2D, gl_->texture);
  g.Disable(GL_BLEND);
  g.DrawArrays(GL_TRIANGLE_STRIP, 0, kPlaneVertices);
  g.UseProgram(gl_->disc_program);
  g.Enable(GL_BLEND);
  g.DrawArrays(GL_TRIANGLE_STRIP, kPlaneVertices, kDiscVertices);
  // Memory row r of the read-back is window y in [r, r + 1], image row v = r (GlProjection).
  g.ReadPixels(0, 0, c.width_px, c.height_px, GL_RED, GL_UNSIGNED_BYTE, clean_.data);
  gl_->CheckError("while rendering a frame");
}

}  // namespace mrvs::render
