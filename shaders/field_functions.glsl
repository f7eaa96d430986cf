// Metaball field functions: the formulas of common/surface/field_function.hpp.
// compact (0): (1 - d^2/R^2)^2 for d < R = field_support_scale * a
// inverse_square (1): a^2/d^2 - a^2/Rc^2 for d < Rc;  inverse_linear (2): a/d - a/Rc for d < Rc
uniform int field_kind;
uniform float field_support_scale;

const float kMinDistanceFraction = 1e-3;

// Adds one ball's value and gradient at offset `delta` = point - centre.
void add_field(vec3 delta, float a, inout float value, inout vec3 gradient) {
  float support = field_support_scale * a;
  float support_squared = support * support;
  float d2 = dot(delta, delta);
  if (d2 >= support_squared) return;
  if (field_kind == 0) {
    float q = 1.0 - d2 / support_squared;
    value += q * q;
    gradient += (-4.0 * q / support_squared) * delta;
  } else {
    float min_d = kMinDistanceFraction * a;
    d2 = max(d2, min_d * min_d);
    if (field_kind == 1) {
      float a2 = a * a;
      value += a2 / d2 - a2 / support_squared;
      gradient += (-2.0 * a2 / (d2 * d2)) * delta;
    } else {
      float d = sqrt(d2);
      value += a / d - a / support;
      gradient += (-a / (d2 * d)) * delta;
    }
  }
}

// One ball's value at squared distance d2: FieldFunction::value, operation for operation
// (`precise`: no fused multiply-adds, so the GPU field pass rounds like the CPU one).
float field_value(float d2, float a) {
  precise float support = field_support_scale * a;
  precise float support_squared = support * support;
  if (d2 >= support_squared) return 0.0;
  if (field_kind == 0) {
    precise float q = 1.0 - d2 / support_squared;
    return q * q;
  }
  float min_d = kMinDistanceFraction * a;
  precise float clamped = d2 > min_d * min_d ? d2 : min_d * min_d;
  if (field_kind == 1) {
    precise float a2 = a * a;
    precise float value = a2 / clamped - a2 / support_squared;
    return value;
  }
  precise float value = a / sqrt(clamped) - a / support;
  return value;
}
