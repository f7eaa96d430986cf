#include "sph/forces/adhesion.hpp"

#include <cmath>
#include <cstdint>


namespace fluidcast::sph::forces {

Adhesion::Adhesion(const FluidParameters& parameters)
    : kernels_(parameters.support_radius), beta_(parameters.adhesion) {}

void Adhesion::accumulate(const PairView& pairs, ParticleSet& particles) {
  if (!(beta_ > 0.0f) || pairs.boundary == nullptr) return;
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  const float* bx = pairs.boundary->x().data();
  const float* by = pairs.boundary->y().data();
  const float* bz = pairs.boundary->z().data();
  const float* psi = pairs.boundary->psis().data();
  const unsigned char* sheet = pairs.boundary->sheet().data();
  for_each_particle(pairs, [&](std::size_t i) {
    float ax = 0.0f, ay = 0.0f, az = 0.0f;
    for (std::uint32_t p = pairs.wall_offset[i]; p < pairs.wall_offset[i + 1]; ++p) {
      const std::uint32_t b = pairs.wall_neighbour[p];
      if (!sheet[b]) continue;
      const float dx = px[i] - bx[b], dy = py[i] - by[b], dz = pz[i] - bz[b];
      const float r = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (!(r > 0.0f)) continue;
      const float s = -beta_ * psi[b] * kernels_.adhesion(r) / r;
      ax += s * dx;
      ay += s * dy;
      az += s * dz;
    }
    particles.ax[i] += ax;
    particles.ay[i] += ay;
    particles.az[i] += az;
  });
}

}  // namespace fluidcast::sph::forces
