#pragma once
// Ray-casting renderer for compiled plane scenes (docs/synth.md).
//
// Geometry: every pixel's ray r(u, v) = ((u - cx) / fx, (v - cy) / fy, 1) is
// precomputed; a face's candidate pixels come from scanning its projected
// polygon (near-plane clipped), and each candidate's depth is the exact
// ray-plane intersection z = -d_cam / (n_cam . r), kept when nearest. Inverse
// depth is affine in (u, v) for a plane, which makes the depth test one
// multiply-add per pixel.
// Shading: Lambertian, ambient + point lights with falloff
// I (n . l) / (1 + (|l| / radius)^2), no shadows; albedo = material colour
// times (1 + noise), posters override the albedo. Anti-aliasing renders the
// colour at samples x samples stratified sub-pixels and averages; depth,
// mask and plane ids are always those of the pixel-centre ray.
// Camera effects (optional): exposure gain drifting over time, vignetting,
// linear motion blur along the image motion of the centre pixel, Gaussian
// sensor noise, then sRGB-like gamma to 8 bits. Deterministic for a seed.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/synth/scene.h"

namespace popslam::synth {

struct RenderOptions {
  int width = 640;
  int height = 480;
  double fx = 0;        // 0 = 525 * width / 640 (TUM's nominal focal length)
  double fy = 0;        // 0 = fx
  double cx = -1;       // < 0 = (width - 1) / 2
  double cy = -1;       // < 0 = (height - 1) / 2
  int samples = 2;      // anti-aliasing samples per axis (1 = off)
  double noise_sigma = 1.5;      // sensor noise std [8-bit levels]
  double vignetting = 0.2;       // relative brightness loss at the corners
  double exposure_variation = 0.08;  // amplitude of the slow exposure drift
  double motion_blur = 0.0;      // shutter time / frame interval (0 = off)
  double gain = 1.0;             // global exposure gain
  int seed = 1;

  template <class V>
  void visit(V& v) {
    v("width", width, "image width [px]");
    v("height", height, "image height [px]");
    v("fx", fx, "focal length [px]; 0 = 525 * width / 640");
    v("fy", fy, "focal length [px]; 0 = fx");
    v("cx", cx, "principal point [px]; < 0 = (width - 1) / 2");
    v("cy", cy, "principal point [px]; < 0 = (height - 1) / 2");
    v("samples", samples, "anti-aliasing samples per axis (1 = off, 2 = 2x2)");
    v("noise_sigma", noise_sigma, "Gaussian sensor noise std [8-bit levels]; 0 = off");
    v("vignetting", vignetting, "brightness loss at the image corners [0-1]; 0 = off");
    v("exposure_variation", exposure_variation, "amplitude of the slow exposure drift [relative]; 0 = off");
    v("motion_blur", motion_blur, "shutter time / frame interval [0-1]; 0 = off");
    v("gain", gain, "global exposure gain");
    v("seed", seed, "seed of textures, posters, exposure and sensor noise");
  }
  void check() const;
  Camera camera() const;
  /// No sensor effects (noise, vignetting, exposure drift, blur): clean images.
  RenderOptions clean() const;
};

/// One rendered frame. rgb is 8-bit BGR (OpenCV order); depth is the camera
/// z coordinate [m] (0 = nothing hit); ground_mask 255 = floor; plane_ids
/// uint16 ids of CompiledScene::planes (0 = none); classes uint8
/// SurfaceClass of Face::segment_class (kClassNone = nothing hit).
struct RenderedFrame {
  cv::Mat rgb, depth, ground_mask, plane_ids, classes;
};

class Renderer {
 public:
  Renderer(CompiledScene scene, const RenderOptions& opt);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Image size, intrinsics and camera effects of later renders; textures,
  /// posters and light maps stay those of the constructor's seed (o.seed
  /// then seeds only the sensor noise). Far cheaper than a new Renderer, for
  /// many views of one scene with different cameras.
  void set_image_options(const RenderOptions& o);

  const Camera& camera() const;
  const CompiledScene& scene() const;

  /// Renders the view of T_world_cam at time t [s] (drives the exposure
  /// drift) with frame index `index` (seeds the sensor noise). T_prev is the
  /// previous frame's pose for motion blur (nullptr = none).
  RenderedFrame render(const SE3& T_world_cam, double t, int index, const SE3* T_prev = nullptr) const;

  /// Geometry only: depth, ground mask and plane ids (no colour).
  RenderedFrame render_geometry(const SE3& T_world_cam) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace popslam::synth
