#include "surface/field_function.hpp"

#include <cmath>
#include <cstring>
#include <initializer_list>

namespace fluidcast::surface {

float FieldFunction::lone_ball_surface_radius(float ball_radius, float iso_level) const {
  const float support = support_radius(ball_radius);
  switch (kind) {
    case FieldKind::compact:
      return support * std::sqrt(1.0f - std::sqrt(iso_level));
    case FieldKind::inverse_square: {
      // a^2/d^2 - a^2/Rc^2 = iso  =>  d = a / sqrt(iso + a^2/Rc^2)
      const float shift = ball_radius * ball_radius / (support * support);
      return ball_radius / std::sqrt(iso_level + shift);
    }
    case FieldKind::inverse_linear:
      return ball_radius / (iso_level + ball_radius / support);
  }
  return 0.0f;
}

bool parse_field_kind(const char* name, FieldKind& out) {
  for (FieldKind k : {FieldKind::compact, FieldKind::inverse_square, FieldKind::inverse_linear}) {
    if (std::strcmp(name, field_kind_name(k)) == 0) {
      out = k;
      return true;
    }
  }
  return false;
}

const char* field_kind_name(FieldKind kind) {
  switch (kind) {
    case FieldKind::compact: return "compact";
    case FieldKind::inverse_square: return "inverse_square";
    case FieldKind::inverse_linear: return "inverse_linear";
  }
  return "unknown";
}

}  // namespace fluidcast::surface
