#pragma once
/// SPH smoothing kernels of Müller, Charypar & Gross 2003 ("Particle-based fluid simulation for
/// interactive applications"): poly6 for density, spiky for the pressure gradient, and the
/// viscosity kernel's Laplacian. All have compact support of radius h and integrate to 1 over it.

#include <numbers>

namespace fluidcast::sph {

/// The kernels for one support radius h, with their normalisation constants precomputed.
/// Functions take r^2 or r (m) and are zero at and beyond the support.
class Kernels {
 public:
  /// `support_radius` h > 0, in metres.
  explicit Kernels(float support_radius)
      : h_(support_radius),
        h2_(support_radius * support_radius),
        poly6_norm_(static_cast<float>(315.0 / (64.0 * std::numbers::pi * pow9(support_radius)))),
        poly6_gradient_norm_(
            static_cast<float>(-945.0 / (32.0 * std::numbers::pi * pow9(support_radius)))),
        spiky_norm_(static_cast<float>(15.0 / (std::numbers::pi * pow6(support_radius)))),
        spiky_gradient_norm_(static_cast<float>(-45.0 / (std::numbers::pi * pow6(support_radius)))),
        viscosity_laplacian_norm_(
            static_cast<float>(45.0 / (std::numbers::pi * pow6(support_radius)))),
        cubic_norm_(static_cast<float>(8.0 / (std::numbers::pi * support_radius * support_radius *
                                              support_radius))),
        cubic_gradient_norm_(static_cast<float>(
            48.0 / (std::numbers::pi * support_radius * support_radius * support_radius))) {}

  /// The support radius h.
  [[nodiscard]] float support_radius() const { return h_; }
  /// h^2.
  [[nodiscard]] float support_radius_squared() const { return h2_; }

  /// W_poly6(r) = 315 / (64 pi h^9) (h^2 - r^2)^3 for r < h.
  [[nodiscard]] float poly6(float r2) const {
    if (!(r2 < h2_)) return 0.0f;
    const float d = h2_ - r2;
    return poly6_norm_ * d * d * d;
  }
  /// grad W_poly6 = factor * (x_i - x_j) with factor = -945 / (32 pi h^9) (h^2 - r^2)^2.
  [[nodiscard]] float poly6_gradient_factor(float r2) const {
    if (!(r2 < h2_)) return 0.0f;
    const float d = h2_ - r2;
    return poly6_gradient_norm_ * d * d;
  }
  /// W_spiky(r) = 15 / (pi h^6) (h - r)^3 for r < h.
  [[nodiscard]] float spiky(float r) const {
    if (!(r < h_)) return 0.0f;
    const float d = h_ - r;
    return spiky_norm_ * d * d * d;
  }
  /// grad W_spiky = factor * (x_i - x_j) with factor = -45 / (pi h^6) (h - r)^2 / r; 0 at r = 0
  /// (the direction is undefined there, so coincident particles exert no pressure on each other).
  [[nodiscard]] float spiky_gradient_factor(float r) const {
    if (!(r < h_) || !(r > 0.0f)) return 0.0f;
    const float d = h_ - r;
    return spiky_gradient_norm_ * d * d / r;
  }
  /// Laplacian of the viscosity kernel: 45 / (pi h^6) (h - r) for r < h.
  [[nodiscard]] float viscosity_laplacian(float r) const {
    if (!(r < h_)) return 0.0f;
    return viscosity_laplacian_norm_ * (h_ - r);
  }

  /// The cubic spline (Monaghan & Lattanzio 1985) with support h, as DFSPH uses it (Bender &
  /// Koschier 2017): with q = r / h, W = 8 / (pi h^3) (6 q^3 - 6 q^2 + 1) for q <= 1/2 and
  /// 16 / (pi h^3) (1 - q)^3 for 1/2 < q < 1. One kernel for density and its gradient, so that the
  /// solver's predicted density change is the change of the density it then measures.
  [[nodiscard]] float cubic(float r) const {
    const float q = r / h_;
    if (!(q < 1.0f)) return 0.0f;
    if (q <= 0.5f) return cubic_norm_ * (6.0f * q * q * (q - 1.0f) + 1.0f);
    const float d = 1.0f - q;
    return cubic_norm_ * 2.0f * d * d * d;
  }
  /// grad W_cubic = factor * (x_i - x_j): 48 / (pi h^3) q (3 q - 2) / (r h) for q <= 1/2 and
  /// -48 / (pi h^3) (1 - q)^2 / (r h) beyond; 0 at r = 0.
  [[nodiscard]] float cubic_gradient_factor(float r) const {
    const float q = r / h_;
    if (!(q < 1.0f) || !(r > 0.0f)) return 0.0f;
    if (q <= 0.5f) return cubic_gradient_norm_ * (3.0f * q - 2.0f) / h2_;
    const float d = 1.0f - q;
    return -cubic_gradient_norm_ * d * d / (r * h_);
  }

  /// The raw constants, for hot loops that inline the formulas above.
  [[nodiscard]] float poly6_norm() const { return poly6_norm_; }
  [[nodiscard]] float spiky_gradient_norm() const { return spiky_gradient_norm_; }
  [[nodiscard]] float cubic_norm() const { return cubic_norm_; }
  [[nodiscard]] float cubic_gradient_norm() const { return cubic_gradient_norm_; }

 private:
  static double pow6(double h) { return h * h * h * h * h * h; }
  static double pow9(double h) { return pow6(h) * h * h * h; }

  float h_, h2_;
  float poly6_norm_, poly6_gradient_norm_, spiky_norm_, spiky_gradient_norm_,
      viscosity_laplacian_norm_, cubic_norm_, cubic_gradient_norm_;
};

}  // namespace fluidcast::sph
