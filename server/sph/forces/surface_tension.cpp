#include "sph/forces/surface_tension.hpp"

#include <cmath>
#include <cstdint>


namespace fluidcast::sph::forces {

SurfaceTension::SurfaceTension(const FluidParameters& parameters)
    : kernels_(parameters.support_radius), gamma_(parameters.surface_tension), mass_(parameters.particle_mass) {}

void SurfaceTension::compute_normals(const PairView& pairs) {
  // The stored gradients are V grad W_ij with V = m / rho0 and the density is rho / rho0.
  const float h = kernels_.h;
  normal_x_.resize(pairs.count);
  normal_y_.resize(pairs.count);
  normal_z_.resize(pairs.count);
  for_each_particle(pairs, [&](std::size_t i) {
    float nx = 0.0f, ny = 0.0f, nz = 0.0f;
    for (std::uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) {
      const float inv = 1.0f / pairs.density[pairs.neighbour[p]];
      nx += inv * pairs.grad_x[p];
      ny += inv * pairs.grad_y[p];
      nz += inv * pairs.grad_z[p];
    }
    normal_x_[i] = h * nx;
    normal_y_[i] = h * ny;
    normal_z_[i] = h * nz;
  });
}

void SurfaceTension::accumulate(const PairView& pairs, ParticleSet& particles) {
  if (!(gamma_ > 0.0f)) return;
  compute_normals(pairs);
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  for_each_particle(pairs, [&](std::size_t i) {
    float ax = 0.0f, ay = 0.0f, az = 0.0f;
    for (std::uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) {
      const std::uint32_t j = pairs.neighbour[p];
      const float dx = px[i] - px[j], dy = py[i] - py[j], dz = pz[i] - pz[j];
      const float r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const float cohesion = r > 0.0f ? mass_ * kernels_.cohesion(r) / r : 0.0f;
      const float k = -gamma_ * 2.0f / (pairs.density[i] + pairs.density[j]);
      ax += k * (cohesion * dx + normal_x_[i] - normal_x_[j]);
      ay += k * (cohesion * dy + normal_y_[i] - normal_y_[j]);
      az += k * (cohesion * dz + normal_z_[i] - normal_z_[j]);
    }
    particles.ax[i] += ax;
    particles.ay[i] += ay;
    particles.az[i] += az;
  });
}

std::size_t SurfaceTension::bytes() const {
  return (normal_x_.capacity() + normal_y_.capacity() + normal_z_.capacity()) * sizeof(float);
}

}  // namespace fluidcast::sph::forces
