#include "sph/forces/xsph.hpp"

#include <cmath>
#include <cstdint>

#include "sph/parallel_thresholds.hpp"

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
  const auto n = static_cast<std::int64_t>(pairs.count);
#pragma omp parallel for schedule(static) if (n > kParallelNeighbourLoop)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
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
  }
}

}  // namespace fluidcast::sph::forces
