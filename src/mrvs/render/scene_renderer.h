#pragma once
// Off-screen renderer of what the camera sees (OSMesa, software rasteriser, no X server, no GPU).
//
// Scene: the target plane (textured, plane_texture.h) at depth z below the camera, and on it the target, a
// dark disc of radius disc_radius_m centred at p_WO. Camera: the pinhole of eq (27) (vision/camera_model.h).
// The intrinsics map exactly to the GL projection (GlProjection below), so that a plane point lands on the
// pixel position the camera model gives it; see docs/VISION.md for the derivation.
//
// Anti-aliasing: the disc's coverage of each pixel is supersampled on a regular s x s grid of sample points
// inside the pixel (s = camera.supersampling), exactly the samples a render at s times the resolution
// followed by an s x s box filter would take, but evaluated only where the disc's edge crosses a pixel.
// The plane texture is smooth at the pixel scale and is filtered by the texture unit (bilinear while a
// texel spans at least a pixel, trilinear with mipmaps otherwise), in float (osmesa_library.h kGallivmPerf).
//
// One OSMesa context per renderer, created in the constructor with every buffer of the renderer's own (the
// images, the vertices, the read-back): no frame allocates an image. Underneath, llvmpipe bins each frame in
// blocks of 64 KiB that it frees after the frame, and OpenCV's blur builds its filter per call
// (tests/render/alloc_test.cc counts them). Deterministic: the same sequence of poses gives the same bytes.
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mrvs/render/image_effects.h"
#include "mrvs/render/plane_texture.h"
#include "mrvs/vision/camera_model.h"
#include "mrvs/vision/params.h"

namespace mrvs::render {

/// The GL projection matrix of the camera's intrinsics, acting on camera-frame points (x_C, y_C, z_C) with
/// z_C > 0 in front of the camera: window x_w = u + 1/2 and window y_w = v + 1/2 for the pixel position
/// (u, v) of eq (27), depth mapped from [near_m, far_m] to [-1, 1].
Eigen::Matrix4d GlProjection(const vision::CameraParams& camera, double near_m, double far_m);

class SceneRenderer {
 public:
  /// RunError if the GL context, shaders or buffers cannot be created.
  SceneRenderer(const vision::CameraParams& camera, double disc_radius_m, uint64_t seed);
  /// Makes this renderer what a new one of these arguments would be (the same bytes for the same poses)
  /// without a new context: its OpenGL context, programs and shader variants are kept, the plane texture
  /// is made again only for another seed. What a camera that serves run after run (mrvs_camera worker)
  /// saves at each run: about 50 ms of set-up.
  void Reset(const vision::CameraParams& camera, double disc_radius_m, uint64_t seed);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// The grey image (CV_8UC1, width x height; a buffer reused by every call) the camera at p_WC, theta
  /// sees with the target at p_WO, after the image effects. Positions in metres in the world plane.
  const cv::Mat& Render(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& p_WO);

  /// The image before blur and noise (light_gain applied), from the last Render().
  const cv::Mat& clean_image() const { return clean_; }
  /// Wall time of the last Render(), rasterisation and effects [us].
  double last_render_time_us() const { return last_render_time_us_; }

  const vision::CameraModel& camera() const { return camera_; }
  double disc_radius_m() const { return disc_radius_m_; }
  const PlaneTexture& texture() const { return texture_; }
  /// GL_RENDERER of the context ("llvmpipe ...").
  const std::string& gl_renderer() const { return gl_renderer_; }

 private:
  struct Gl;  // OSMesa context and GL objects
  // Everything of the scene's set-up in GL (uniforms, the texture, the framebuffer's size), then a warm-up
  // frame; upload_texture: texture_ is new.
  void Configure(bool upload_texture);
  void MakeCurrent();
  void Rasterise(const Eigen::Vector2d& p_WC, double theta_rad, const Eigen::Vector2d& p_WO);  // into clean_

  vision::CameraModel camera_;
  double disc_radius_m_;
  uint64_t seed_;
  PlaneTexture texture_;
  ImageEffects effects_;
  std::unique_ptr<Gl> gl_;
  std::string gl_renderer_;
  std::vector<uint8_t> rgba_;  // the small OSMesa window buffer (the image is drawn in a framebuffer object)
  std::vector<float> vertices_;
  cv::Mat clean_;  // CV_8UC1
  cv::Mat image_;  // CV_8UC1, what Render returns
  double last_render_time_us_ = 0.0;
  bool mipmapped_ = false;           // the texture's mipmaps are made for its texels
  cv::Size framebuffer_size_{0, 0};  // the framebuffer's storage
};

}  // namespace mrvs::render
