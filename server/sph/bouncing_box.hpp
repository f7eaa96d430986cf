#pragma once
/// The bouncing box, both solvers' last guard at the domain walls: a position outside the box (or
/// NaN) is put back on the wall, the normal velocity reflected and scaled by the restitution, the
/// tangential one by (1 - friction).

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "protocol/messages.hpp"
#include "sph/particle_set.hpp"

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

/// Both solvers' last step for particle i: the new position `x` (NaN counts as lost) through the
/// box, then position and velocity `v` stored. Adds to `non_finite` and `clamped` what it repaired.
inline void store_guarded(ParticleSet& particles, std::size_t i, float (&x)[3], float (&v)[3], const Box3f& box,
                          float restitution, float keep_tangential, bool lost, std::uint64_t& non_finite,
                          std::uint64_t& clamped) {
  if (lost || !(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))) ++non_finite;
  if (bounce_into_box(x, v, box, restitution, keep_tangential)) ++clamped;
  particles.x[i] = x[0];
  particles.y[i] = x[1];
  particles.z[i] = x[2];
  particles.vx[i] = v[0];
  particles.vy[i] = v[1];
  particles.vz[i] = v[2];
}

}  // namespace fluidcast::sph
