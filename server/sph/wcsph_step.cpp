#include "sph/wcsph_step.hpp"

#include "sph/parallel_thresholds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace fluidcast::sph {

namespace {
using Index = std::int64_t;
inline std::size_t at(Index i) { return static_cast<std::size_t>(i); }
}  // namespace

WcsphStep::WcsphStep(const FluidParameters& parameters, const BoundaryParticles* boundary)
    : parameters_(parameters), kernels_(parameters.support_radius), boundary_(boundary) {}

void WcsphStep::sort_by_cell(ParticleSet& particles, NeighbourGrid& grid) const {
  grid.build(particles.x, particles.y, particles.z);
  particles.permute(grid.order());
}

void WcsphStep::compute_density(ParticleSet& particles, const NeighbourGrid& grid) const {
  const float h2 = kernels_.support_radius_squared();
  const float fluid_factor = parameters_.particle_mass * kernels_.poly6_norm();
  const float boundary_factor = boundary_ != nullptr ? boundary_->psi() * kernels_.poly6_norm() : 0;
  const float rho0 = parameters_.rest_density;
  const float stiffness = parameters_.stiffness;
  const bool tait = parameters_.equation_of_state == scene::EquationOfState::Tait;
  const float gamma = parameters_.tait_exponent;
  const bool gamma_is_7 = gamma == 7.0f;
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  const Index n = static_cast<Index>(particles.size());
#pragma omp parallel for schedule(static) if(n > kParallelNeighbourLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    const float xi = px[i], yi = py[i], zi = pz[i];
    float sum = 0.0f;
    grid.for_each_candidate_range(xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t j = begin; j < end; ++j) {
        const float dx = xi - px[j], dy = yi - py[j], dz = zi - pz[j];
        const float r2 = dx * dx + dy * dy + dz * dz;
        const float d = r2 < h2 ? h2 - r2 : 0.0f;
        sum += d * d * d;
      }
    });
    float density = fluid_factor * sum;
    if (boundary_ != nullptr) {
      const float* bx = boundary_->x().data();
      const float* by = boundary_->y().data();
      const float* bz = boundary_->z().data();
      float boundary_sum = 0.0f;
      boundary_->grid().for_each_candidate_range(
          xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
            for (std::uint32_t j = begin; j < end; ++j) {
              const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
              const float r2 = dx * dx + dy * dy + dz * dz;
              const float d = r2 < h2 ? h2 - r2 : 0.0f;
              boundary_sum += d * d * d;
            }
          });
      density += boundary_factor * boundary_sum;
    }
    particles.density[i] = density;
    float pressure;
    if (tait) {
      const float ratio = density / rho0;
      const float power = gamma_is_7 ? ratio * ratio * ratio * ratio * ratio * ratio * ratio
                                     : std::pow(ratio, gamma);
      pressure = stiffness * (power - 1.0f);
    } else {
      pressure = stiffness * (density - rho0);
    }
    // Clamped: a free surface has too few neighbours, and negative pressure would clump it.
    particles.pressure[i] = pressure > 0.0f ? pressure : 0.0f;
  }
}

void WcsphStep::compute_forces(ParticleSet& particles, const NeighbourGrid& grid) const {
  const float h = kernels_.support_radius();
  const float h2 = kernels_.support_radius_squared();
  const float gradient_norm = kernels_.spiky_gradient_norm();
  const float mass = parameters_.particle_mass;
  const float psi = boundary_ != nullptr ? boundary_->psi() : 0.0f;
  const float smoothing = parameters_.smoothing_length;
  const float eta2 = 0.01f * smoothing * smoothing;
  // Monaghan's Pi_ij = -alpha c h (v_ij . x_ij) / ((r^2 + eta^2) rho_avg) for approaching pairs.
  const float viscosity_coefficient = parameters_.viscosity_alpha * parameters_.speed_of_sound * smoothing;
  const bool viscous = viscosity_coefficient > 0.0f;
  const bool xsph = parameters_.xsph_epsilon > 0.0f;
  const float xsph_factor = parameters_.xsph_epsilon * mass * kernels_.poly6_norm();
  const Vec3f g = parameters_.gravity;
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  const float* vx = particles.vx.data();
  const float* vy = particles.vy.data();
  const float* vz = particles.vz.data();
  const float* rho = particles.density.data();
  const float* p = particles.pressure.data();
  // p / rho^2 per particle, computed in the loop below from the same inputs on every thread.
  const Index n = static_cast<Index>(particles.size());
#pragma omp parallel for schedule(static) if(n > kParallelNeighbourLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    const float xi = px[i], yi = py[i], zi = pz[i];
    const float vxi = vx[i], vyi = vy[i], vzi = vz[i];
    const float rhoi = rho[i];
    const float pressure_term_i = p[i] / (rhoi * rhoi);
    float ax = 0.0f, ay = 0.0f, az = 0.0f;
    float cx = 0.0f, cy = 0.0f, cz = 0.0f;
    grid.for_each_candidate_range(xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t j = begin; j < end; ++j) {
        const float dx = xi - px[j], dy = yi - py[j], dz = zi - pz[j];
        const float r2 = dx * dx + dy * dy + dz * dz;
        if (!(r2 < h2) || !(r2 > 0.0f)) continue;
        const float r = std::sqrt(r2);
        const float rhoj = rho[j];
        float s = pressure_term_i + p[j] / (rhoj * rhoj);
        const float dvx = vxi - vx[j], dvy = vyi - vy[j], dvz = vzi - vz[j];
        if (viscous) {
          const float v_dot_x = dvx * dx + dvy * dy + dvz * dz;
          if (v_dot_x < 0.0f) s -= viscosity_coefficient * v_dot_x / ((r2 + eta2) * 0.5f * (rhoi + rhoj));
        }
        const float q = h - r;
        const float f = mass * s * gradient_norm * q * q / r;  // grad W = f_spiky (x_i - x_j)
        ax -= f * dx;
        ay -= f * dy;
        az -= f * dz;
        if (xsph) {
          const float d = h2 - r2;
          const float w = xsph_factor * d * d * d / (0.5f * (rhoi + rhoj));
          cx -= w * dvx;
          cy -= w * dvy;
          cz -= w * dvz;
        }
      }
    });
    if (boundary_ != nullptr) {
      const float* bx = boundary_->x().data();
      const float* by = boundary_->y().data();
      const float* bz = boundary_->z().data();
      const float s_pressure = 2.0f * pressure_term_i;
      boundary_->grid().for_each_candidate_range(
          xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
            for (std::uint32_t j = begin; j < end; ++j) {
              const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
              const float r2 = dx * dx + dy * dy + dz * dz;
              if (!(r2 < h2) || !(r2 > 0.0f)) continue;
              const float r = std::sqrt(r2);
              float s = s_pressure;
              if (viscous) {
                // The wall is at rest: v_ib = v_i; its density is taken as the fluid's.
                const float v_dot_x = vxi * dx + vyi * dy + vzi * dz;
                if (v_dot_x < 0.0f) s -= viscosity_coefficient * v_dot_x / ((r2 + eta2) * rhoi);
              }
              const float q = h - r;
              const float f = psi * s * gradient_norm * q * q / r;
              ax -= f * dx;
              ay -= f * dy;
              az -= f * dz;
            }
          });
    }
    particles.ax[i] = ax + g.x;
    particles.ay[i] = ay + g.y;
    particles.az[i] = az + g.z;
    if (xsph) {
      particles.xsph_x[i] = cx;
      particles.xsph_y[i] = cy;
      particles.xsph_z[i] = cz;
    }
  }
}

MotionExtremes WcsphStep::extremes(const ParticleSet& particles) const {
  float max_v2 = 0.0f, max_a2 = 0.0f;
  const Index n = static_cast<Index>(particles.size());
#pragma omp parallel for schedule(static) reduction(max : max_v2, max_a2) if(n > kParallelStreamingLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    const float v2 = particles.vx[i] * particles.vx[i] + particles.vy[i] * particles.vy[i] +
                     particles.vz[i] * particles.vz[i];
    const float a2 = particles.ax[i] * particles.ax[i] + particles.ay[i] * particles.ay[i] +
                     particles.az[i] * particles.az[i];
    max_v2 = std::max(max_v2, v2);
    max_a2 = std::max(max_a2, a2);
  }
  return {std::sqrt(max_v2), std::sqrt(max_a2)};
}

double WcsphStep::time_step(const MotionExtremes& e, double remaining) const {
  const double length = parameters_.smoothing_length;
  const double c = parameters_.speed_of_sound;
  const double cfl = parameters_.cfl_number;
  double dt = std::min<double>(parameters_.max_time_step, cfl * length / (c + e.max_speed));
  if (e.max_acceleration > 0.0f)
    dt = std::min(dt, parameters_.force_factor * std::sqrt(length / e.max_acceleration));
  const double floor = cfl * length / (c + parameters_.speed_limit);
  dt = std::max(dt, std::min<double>(floor, parameters_.max_time_step));
  if (!(dt > 0.0) || !std::isfinite(dt)) dt = std::min<double>(floor, parameters_.max_time_step);
  // End exactly on the output time, without leaving a sliver of a step.
  if (dt >= remaining) return remaining;
  if (2.0 * dt > remaining) return 0.5 * remaining;
  return dt;
}

void WcsphStep::integrate(ParticleSet& particles, float dt) const {
  const bool xsph = parameters_.xsph_epsilon > 0.0f;
  const float limit = parameters_.speed_limit;
  const float limit2 = limit * limit;
  const float restitution = parameters_.restitution;
  const float keep_tangential = 1.0f - parameters_.friction;
  const Box3f box = parameters_.domain;
  const Index n = static_cast<Index>(particles.size());
#pragma omp parallel for schedule(static) if(n > kParallelStreamingLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    float v[3] = {particles.vx[i] + dt * particles.ax[i], particles.vy[i] + dt * particles.ay[i],
                  particles.vz[i] + dt * particles.az[i]};
    const float v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (!(v2 <= limit2)) {
      // Also catches NaN: a particle that lost its velocity is stopped rather than spread.
      const float scale = v2 > 0.0f && std::isfinite(v2) ? limit / std::sqrt(v2) : 0.0f;
      for (float& c : v) c *= scale;
    }
    float x[3] = {particles.x[i] + dt * (v[0] + (xsph ? particles.xsph_x[i] : 0.0f)),
                  particles.y[i] + dt * (v[1] + (xsph ? particles.xsph_y[i] : 0.0f)),
                  particles.z[i] + dt * (v[2] + (xsph ? particles.xsph_z[i] : 0.0f))};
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
    particles.x[i] = x[0];
    particles.y[i] = x[1];
    particles.z[i] = x[2];
    particles.vx[i] = v[0];
    particles.vy[i] = v[1];
    particles.vz[i] = v[2];
  }
}

}  // namespace fluidcast::sph
