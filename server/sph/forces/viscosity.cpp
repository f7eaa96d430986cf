#include "sph/forces/viscosity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>


namespace fluidcast::sph::forces {

float lattice_viscosity_correction(float spacing, const Kernels& kernels, float volume) {
  const float dx = spacing, h = kernels.support_radius(), eta2 = 0.01f * h * h;
  const int reach = static_cast<int>(std::ceil(h / dx));
  double response = 0.0;
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const float ox = dx * static_cast<float>(i), oy = dx * static_cast<float>(j), oz = dx * static_cast<float>(k);
        const float r2 = ox * ox + oy * oy + oz * oz;
        if (!(r2 > 0.0f) || !(r2 < h * h)) continue;
        // Particle i at the origin, v_x = y^2: (v_i - v_j) . x_ij = y_j^2 x_j, grad_x = -V f x_j.
        const double f = kernels.cubic_gradient_factor(std::sqrt(r2));
        response += 10.0 * (static_cast<double>(oy) * oy * ox) * (-volume * f * ox) / (r2 + eta2);
      }
  return response > 0.0 ? static_cast<float>(2.0 / response) : 1.0f;
}

Viscosity::Viscosity(const FluidParameters& parameters, bool laminar)
    : smoothing_length_(parameters.smoothing_length),
      eta2_(0.01f * parameters.support_radius * parameters.support_radius) {
  const Kernels kernels(parameters.support_radius);
  const float correction = lattice_viscosity_correction(
      parameters.particle_spacing, kernels, parameters.particle_mass / parameters.rest_density);
  const float nu = laminar ? parameters.kinematic_viscosity : 0.0f;
  laminar_ = 10.0f * correction * nu;
  laminar_nu_ = static_cast<double>(correction) * nu;
  artificial_ = parameters.viscosity_alpha * parameters.speed_of_sound * parameters.smoothing_length;
  artificial_nu_ = 0.1 * parameters.viscosity_alpha * parameters.speed_of_sound * parameters.smoothing_length;
}

void Viscosity::accumulate(const PairView& pairs, ParticleSet& particles) {
  if (!active()) return;
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  const float* vx = particles.vx.data();
  const float* vy = particles.vy.data();
  const float* vz = particles.vz.data();
  const float* density = pairs.density;
  const float laminar = laminar_, artificial = artificial_, eta2 = eta2_;
  for_each_particle(pairs, [&](std::size_t i) {
    float ax = 0.0f, ay = 0.0f, az = 0.0f;
    for (std::uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) {
      const std::uint32_t j = pairs.neighbour[p];
      const float dx = px[i] - px[j], dy = py[i] - py[j], dz = pz[i] - pz[j];
      const float v_dot_x = (vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy + (vz[i] - vz[j]) * dz;
      // 2 / (rho_i + rho_j) instead of 1 / rho_j: the pair terms stay antisymmetric, so the
      // viscosity conserves momentum.
      const float inv_rho = 2.0f / (density[i] + density[j]);
      const float s = (laminar * v_dot_x + artificial * std::min(v_dot_x, 0.0f)) * inv_rho /
                      (dx * dx + dy * dy + dz * dz + eta2);
      ax += s * pairs.grad_x[p];
      ay += s * pairs.grad_y[p];
      az += s * pairs.grad_z[p];
    }
    particles.ax[i] += ax;
    particles.ay[i] += ay;
    particles.az[i] += az;
  });
}

double Viscosity::max_time_step() const {
  const double h = smoothing_length_;
  double dt = std::numeric_limits<double>::infinity();
  if (laminar_nu_ > 0.0) dt = std::min(dt, 0.125 * h * h / laminar_nu_);
  if (artificial_nu_ > 0.0) dt = std::min(dt, 0.125 * h * h / artificial_nu_);
  return dt;
}

}  // namespace fluidcast::sph::forces
