#include "sph/forces/non_pressure_forces.hpp"

#include <algorithm>
#include <cstdint>

#include "sph/forces/adhesion.hpp"
#include "sph/forces/surface_tension.hpp"
#include "sph/forces/viscosity.hpp"
#include "sph/parallel_thresholds.hpp"

namespace fluidcast::sph::forces {

NonPressureForces::NonPressureForces(const FluidParameters& parameters, bool boundary_particles,
                                     ForceSelection selection)
    : gravity_(parameters.gravity) {
  const bool viscosity_and_xsph = selection == ForceSelection::all;
  const bool implicit = viscosity_and_xsph && parameters.implicit_viscosity && parameters.kinematic_viscosity > 0.0f;
  if (viscosity_and_xsph) {
    auto viscosity = std::make_unique<Viscosity>(parameters, !implicit);
    if (viscosity->active()) forces_.push_back(std::move(viscosity));
  }
  if (parameters.surface_tension > 0.0f) forces_.push_back(std::make_unique<SurfaceTension>(parameters));
  if (parameters.adhesion > 0.0f && boundary_particles) forces_.push_back(std::make_unique<Adhesion>(parameters));
  if (viscosity_and_xsph && parameters.xsph_epsilon > 0.0f) xsph_.emplace(parameters);
  if (implicit) implicit_viscosity_.emplace(parameters);
}

void NonPressureForces::accumulate(const PairView& pairs, ParticleSet& particles) {
  for (const auto& force : forces_) force->accumulate(pairs, particles);
}

void NonPressureForces::apply(const PairView& pairs, ParticleSet& particles, float dt) {
  const std::size_t count = pairs.count;
  std::fill_n(particles.ax.begin(), count, 0.0f);
  std::fill_n(particles.ay.begin(), count, 0.0f);
  std::fill_n(particles.az.begin(), count, 0.0f);
  accumulate(pairs, particles);
  if (xsph_) xsph_->correct(pairs, particles);
  const bool xsph = xsph_.has_value();
  const Vec3f g = gravity_;
  const auto n = static_cast<std::int64_t>(count);
#pragma omp parallel for schedule(static) if (n > kParallelStreamingLoop)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    particles.ax[i] += g.x;
    particles.ay[i] += g.y;
    particles.az[i] += g.z;
    particles.vx[i] += dt * particles.ax[i] + (xsph ? particles.xsph_x[i] : 0.0f);
    particles.vy[i] += dt * particles.ay[i] + (xsph ? particles.xsph_y[i] : 0.0f);
    particles.vz[i] += dt * particles.az[i] + (xsph ? particles.xsph_z[i] : 0.0f);
  }
  viscosity_result_ = implicit_viscosity_ ? implicit_viscosity_->solve(pairs, particles, dt) : SolveResult{};
}

double NonPressureForces::max_time_step() const {
  double dt = std::numeric_limits<double>::infinity();
  for (const auto& force : forces_) dt = std::min(dt, force->max_time_step());
  return dt;
}

std::vector<std::string_view> NonPressureForces::names() const {
  std::vector<std::string_view> names;
  for (const auto& force : forces_) names.push_back(force->name());
  if (xsph_) names.emplace_back("xsph");
  if (implicit_viscosity_) names.emplace_back("implicit viscosity");
  return names;
}

std::size_t NonPressureForces::bytes() const {
  std::size_t bytes = implicit_viscosity_ ? implicit_viscosity_->bytes() : 0;
  for (const auto& force : forces_) bytes += force->bytes();
  return bytes;
}

}  // namespace fluidcast::sph::forces
