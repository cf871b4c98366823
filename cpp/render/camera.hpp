// Pinhole camera producing the primary rays of the functional renderer, the simulator and
// the RTL ray generator (docs/bvh.md "Camera", docs/unit.md "Ray generation in hardware").
//
// Once per frame, in double (the host's work):
//   f = normalize(target - eye), r = normalize(f x up), u = r x f,
//   h = tan(vfov / 2), a = width / height,
//   dir00 = f + ((1 / width - 1) h a) r + ((1 - 1 / height) h) u   (through pixel (0, 0)'s centre),
//   dx = (2 h a / width) r,  dy = -(2 h / height) u,
// each component rounded to binary32 (a subnormal flushed to the zero of its sign); origin =
// eye rounded the same way. Per pixel (x, y), y = 0 the top row, in binary32 with the units'
// arithmetic (fp::mul / fp::add: round to nearest even, subnormals flushed):
//   d = (dir00 + float(x) * dx) + float(y) * dy, per component,
// not normalized (Moller-Trumbore and the slab test do not need unit directions; t is in
// units of |d|); tmin = 0, tmax = +inf. The RTL ray generator computes exactly this.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "model/intersect.hpp"

namespace trisect::render {

// One frame's camera as binary32 bit patterns: the origin, the direction through the centre
// of pixel (0, 0) and the per-pixel steps along x and y.
struct RayFrame {
  model::Vec3 origin{}, dir00{}, dx{}, dy{};
};

// The exact conversion of a pixel coordinate (< 2^24) to binary32.
inline fp::bits pixel_to_float(std::uint32_t x) { return fp::from_float(float(x)); }

// Primary ray of pixel (x, y): the ray generator's arithmetic, operation by operation.
inline model::Ray primary_ray(const RayFrame& f, std::uint32_t x, std::uint32_t y) {
  const fp::bits fx = pixel_to_float(x), fy = pixel_to_float(y);
  model::Ray r;
  r.o = f.origin;
  for (int i = 0; i < 3; ++i) r.d[i] = fp::add(fp::add(f.dir00[i], fp::mul(fx, f.dx[i])), fp::mul(fy, f.dy[i]));
  r.tmin = 0u;
  r.tmax = fp::kPosInf;
  return r;
}

class Camera {
 public:
  using D3 = std::array<double, 3>;

  Camera(const D3& eye, const D3& target, const D3& up, double vfov_deg, std::uint32_t width,
         std::uint32_t height)
      : width_(width), height_(height) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(eye[i]) || !std::isfinite(target[i]) || !std::isfinite(up[i]))
        throw std::invalid_argument("camera eye, target and up must be finite");
    }
    if (!(vfov_deg > 0.0 && vfov_deg < 180.0))
      throw std::invalid_argument("camera vertical field of view must be in (0, 180) degrees, got " +
                                  std::to_string(vfov_deg));
    if (width == 0 || height == 0)
      throw std::invalid_argument("image width and height must be positive, got " +
                                  std::to_string(width) + "x" + std::to_string(height));
    D3 f = sub(target, eye);
    const double fl = len(f);
    if (!(fl > 0.0)) throw std::invalid_argument("camera target equals eye (zero-length view direction)");
    f = scale(f, 1.0 / fl);
    const double ul = len(up);
    if (!(ul > 0.0)) throw std::invalid_argument("camera up vector has zero length");
    D3 r = cross(f, up);
    const double rl = len(r);
    // |f x up| = |up| sin(angle): parallel (or nearly, beyond double precision) is an error.
    if (!(rl > 1e-9 * ul)) throw std::invalid_argument("camera up vector is parallel to the view direction");
    r = scale(r, 1.0 / rl);
    const D3 u = cross(r, f);
    const double h = std::tan(vfov_deg * (M_PI / 360.0));
    const double a = double(width) / double(height);
    const double sx0 = (1.0 / width - 1.0) * h * a, sy0 = (1.0 - 1.0 / height) * h;
    const double step_x = 2.0 * h * a / width, step_y = -2.0 * h / height;
    for (int i = 0; i < 3; ++i) {
      frame_.origin[i] = to_bits(eye[i]);
      frame_.dir00[i] = to_bits(f[i] + sx0 * r[i] + sy0 * u[i]);
      frame_.dx[i] = to_bits(step_x * r[i]);
      frame_.dy[i] = to_bits(step_y * u[i]);
    }
  }

  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }

  // The four binary32 vectors the ray generator is programmed with (control registers).
  const RayFrame& frame() const { return frame_; }

  model::Ray ray(std::uint32_t x, std::uint32_t y) const { return primary_ray(frame_, x, y); }

 private:
  // Round to binary32 and flush a subnormal result to the zero of its sign, so the bits do
  // not depend on the calling thread's MXCSR flush flags.
  static fp::bits to_bits(double x) { return fp::daz(fp::from_float(float(x))); }
  static D3 sub(const D3& a, const D3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
  static D3 scale(const D3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
  static D3 cross(const D3& a, const D3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }
  static double len(const D3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

  std::uint32_t width_, height_;
  RayFrame frame_{};
};

}  // namespace trisect::render
