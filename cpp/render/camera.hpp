// Pinhole camera producing the primary rays of the functional renderer and the simulator.
//
// Formula (docs/bvh.md "Camera"), all in double:
//   f = normalize(target - eye), r = normalize(f x up), u = r x f,
//   h = tan(vfov / 2), a = width / height,
//   pixel (x, y), y = 0 the top row:
//     sx = (2 (x + 0.5) / width - 1) * h * a,  sy = (1 - 2 (y + 0.5) / height) * h,
//     d = normalize(f + sx r + sy u), then each component rounded to binary32 (a subnormal
//     result flushed to zero of its sign);
//   origin = eye rounded to binary32, tmin = 0, tmax = +inf.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "model/intersect.hpp"

namespace trisect::render {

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
    fwd_ = f;
    right_ = r;
    up_ = cross(r, f);
    tan_half_ = std::tan(vfov_deg * (M_PI / 360.0));
    aspect_ = double(width) / double(height);
    for (int i = 0; i < 3; ++i) origin_[i] = to_bits(eye[i]);
  }

  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }

  model::Ray ray(std::uint32_t x, std::uint32_t y) const {
    const double sx = (2.0 * (x + 0.5) / width_ - 1.0) * tan_half_ * aspect_;
    const double sy = (1.0 - 2.0 * (y + 0.5) / height_) * tan_half_;
    D3 d;
    for (int i = 0; i < 3; ++i) d[i] = fwd_[i] + sx * right_[i] + sy * up_[i];
    d = scale(d, 1.0 / len(d));
    model::Ray r;
    r.o = origin_;
    for (int i = 0; i < 3; ++i) r.d[i] = to_bits(d[i]);
    r.tmin = 0u;
    r.tmax = fp::kPosInf;
    return r;
  }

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
  D3 fwd_{}, right_{}, up_{};
  double tan_half_ = 0.0, aspect_ = 1.0;
  model::Vec3 origin_{};
};

}  // namespace trisect::render
