#pragma once
/// Metaball field functions, the same formulas as shaders/field_functions.glsl.
///
/// Compact (the default): w(d) = (1 - d^2/R^2)^2 for d < R, else 0, with R = radius_scale * a.
/// This is the polynomial of the "soft objects" family (Wyvill, McPheeters & Wyvill 1986,
/// "Data structure for soft objects"; the squared form after Geiss 2000, "Metaballs"). With
/// R = sqrt(2) a a lone ball at iso 0.25 shows exactly at radius a; in general its surface is the
/// sphere r* = R sqrt(1 - sqrt(iso)).
///
/// Inverse square a^2/d^2 (Blinn 1982, "A generalization of algebraic surface drawing", as the
/// report writes it) and inverse linear a/d (what the original code evaluates) have unbounded
/// support; here they are cut off at Rc = cutoff_scale * a and shifted by their value at Rc so the
/// field stays continuous: f(d) = g(d) - g(Rc) for d < Rc, else 0. Near d = 0 the distance is
/// clamped to kMinDistanceFraction * a so the field stays finite.

#include <cmath>
#include <cstdint>

namespace fluidcast::surface {

/// One metaball: centre and radius a, metres (the layout of wire::Particle and of one texel).
struct Metaball {
  float x = 0, y = 0, z = 0, radius = 0;
};

/// Which formula the field uses.
enum class FieldKind : std::int32_t { compact = 0, inverse_square = 1, inverse_linear = 2 };

/// The smallest distance, as a fraction of a, the inverse fields evaluate (keeps them finite).
inline constexpr float kMinDistanceFraction = 1e-3f;

/// A field function with its support: the field of a ball is zero beyond support_radius(a).
struct FieldFunction {
  FieldKind kind = FieldKind::compact;
  /// R / a for the compact field.
  float radius_scale = 1.41421356f;
  /// Rc / a for the inverse fields.
  float cutoff_scale = 4.0f;

  /// Distance beyond which a ball of radius `ball_radius` contributes nothing.
  [[nodiscard]] constexpr float support_radius(float ball_radius) const {
    return (kind == FieldKind::compact ? radius_scale : cutoff_scale) * ball_radius;
  }

  /// Contribution of one ball of radius `ball_radius` at squared distance `distance_squared`.
  [[nodiscard]] float value(float distance_squared, float ball_radius) const {
    const float support = support_radius(ball_radius);
    const float support_squared = support * support;
    if (distance_squared >= support_squared) return 0.0f;
    switch (kind) {
      case FieldKind::compact: {
        const float q = 1.0f - distance_squared / support_squared;
        return q * q;
      }
      case FieldKind::inverse_square: {
        const float min_d = kMinDistanceFraction * ball_radius;
        const float d2 = distance_squared > min_d * min_d ? distance_squared : min_d * min_d;
        const float a2 = ball_radius * ball_radius;
        return a2 / d2 - a2 / support_squared;
      }
      case FieldKind::inverse_linear: {
        const float min_d = kMinDistanceFraction * ball_radius;
        const float d2 = distance_squared > min_d * min_d ? distance_squared : min_d * min_d;
        return ball_radius / std::sqrt(d2) - ball_radius / support;
      }
    }
    return 0.0f;
  }

  /// Radius of the surface of a lone compact ball at `iso_level`: R sqrt(1 - sqrt(iso)).
  [[nodiscard]] float lone_ball_surface_radius(float ball_radius, float iso_level) const;
};

/// Parses "compact", "inverse_square" or "inverse_linear"; false when the name is unknown.
[[nodiscard]] bool parse_field_kind(const char* name, FieldKind& out);
/// The name parse_field_kind accepts.
[[nodiscard]] const char* field_kind_name(FieldKind kind);

}  // namespace fluidcast::surface
