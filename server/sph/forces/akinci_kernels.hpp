#pragma once
/// Akinci, Akinci & Teschner 2013's ("Versatile surface tension and adhesion for SPH fluids")
/// cohesion kernel C(r) and adhesion kernel A(r), support h, with their powers of h computed once
/// (they are evaluated per pair and step).

#include <cmath>
#include <numbers>

namespace fluidcast::sph::forces {

/// C(r) and A(r) of support h.
struct AkinciKernels {
  explicit AkinciKernels(float support)
      : h(support),
        cohesion_norm(32.0f / (std::numbers::pi_v<float> * std::pow(support, 9.0f))),
        cohesion_offset(std::pow(support, 6.0f) / 64.0f),
        adhesion_norm(0.007f / std::pow(support, 3.25f)) {}
  /// Repulsive below h / 2, attractive beyond, zero from h on.
  [[nodiscard]] float cohesion(float r) const {
    if (!(r < h) || !(r > 0.0f)) return 0.0f;
    const float a = (h - r) * (h - r) * (h - r) * r * r * r;
    return 2.0f * r > h ? cohesion_norm * a : cohesion_norm * (2.0f * a - cohesion_offset);
  }
  /// Nonzero on h / 2 < r < h.
  [[nodiscard]] float adhesion(float r) const {
    if (!(r < h) || !(2.0f * r > h)) return 0.0f;
    return adhesion_norm * std::pow(-4.0f * r * r / h + 6.0f * r - 2.0f * h, 0.25f);
  }
  float h, cohesion_norm, cohesion_offset, adhesion_norm;
};

}  // namespace fluidcast::sph::forces
