#include "sph/forces/xsph.hpp"

#include <cmath>
#include <cstdint>


namespace fluidcast::sph::forces {

Xsph::Xsph(const FluidParameters& parameters)
    : kernels_(parameters.support_radius),
      factor_(parameters.xsph_epsilon * parameters.particle_mass / parameters.rest_density) {}

void Xsph::correct(const PairView& pairs, ParticleSet& particles) const {
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  const float* vx = particles.vx.data();
  const float* vy = particles.vy.data();
  const float* vz = particles.vz.data();
  for_each_particle(pairs, [&](std::size_t i) {
    float cx = 0.0f, cy = 0.0f, cz = 0.0f;
    for (std::uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) {
      const std::uint32_t j = pairs.neighbour[p];
      const float dx = px[i] - px[j], dy = py[i] - py[j], dz = pz[i] - pz[j];
      const float w = factor_ * 2.0f / (pairs.density[i] + pairs.density[j]) *
                      kernels_.cubic(std::sqrt(dx * dx + dy * dy + dz * dz));
      cx -= w * (vx[i] - vx[j]);
      cy -= w * (vy[i] - vy[j]);
      cz -= w * (vz[i] - vz[j]);
    }
    particles.xsph_x[i] = cx;
    particles.xsph_y[i] = cy;
    particles.xsph_z[i] = cz;
  });
}

}  // namespace fluidcast::sph::forces
