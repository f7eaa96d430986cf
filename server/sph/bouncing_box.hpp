#pragma once
/// The bouncing box, both solvers' last guard at the domain walls: a position outside the box (or
/// NaN) is put back on the wall, the normal velocity reflected and scaled by the restitution, the
/// tangential one by (1 - friction).

#include <cmath>

#include "protocol/messages.hpp"

namespace fluidcast::sph {

/// Applies the box to one particle's new position `x` and velocity `v`; true when it acted.
inline bool bounce_into_box(float (&x)[3], float (&v)[3], const Box3f& box, float restitution,
                            float keep_tangential) {
  const float lo[3] = {box.min.x, box.min.y, box.min.z};
  const float hi[3] = {box.max.x, box.max.y, box.max.z};
  bool hit = false;
  int normal_axis[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    if (!(x[a] >= lo[a])) {  // NaN lands on the wall too
      x[a] = lo[a];
      if (!(v[a] >= 0.0f)) v[a] = -restitution * (std::isfinite(v[a]) ? v[a] : 0.0f);
      hit = true;
      normal_axis[a] = 1;
    } else if (x[a] > hi[a]) {
      x[a] = hi[a];
      if (v[a] > 0.0f) v[a] = -restitution * v[a];
      hit = true;
      normal_axis[a] = 1;
    }
  }
  if (hit && keep_tangential < 1.0f) {
    for (int a = 0; a < 3; ++a)
      if (normal_axis[a] == 0) v[a] *= keep_tangential;
  }
  return hit;
}

}  // namespace fluidcast::sph
