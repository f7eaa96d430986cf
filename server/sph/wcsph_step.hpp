#pragma once
/// One substep of weakly compressible SPH after Becker & Teschner 2007 ("Weakly compressible
/// SPH for free surface flows"): density by poly6 summation, pressure from the Tait equation (or
/// the ideal-gas law p = K (rho - rho0)) with negative pressures clamped to 0, the symmetric
/// momentum-conserving pressure force with the spiky gradient (Müller et al. 2003), Monaghan's
/// artificial viscosity (Monaghan 1992), optional XSPH (Monaghan 1989), gravity, symplectic Euler
/// integration and the bouncing-box walls. Every loop gathers per particle in a fixed neighbour
/// order, so results are bit-identical for any thread count.

#include <memory>

#include "sph/boundary_particles.hpp"
#include "sph/fluid_parameters.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/particle_set.hpp"
#include "sph/repairs.hpp"

namespace fluidcast::sph {

/// The largest speed and acceleration after a force evaluation (inputs of the time step).
struct MotionExtremes {
  float max_speed = 0.0f;
  float max_acceleration = 0.0f;
};

/// The stages of a WCSPH substep, callable one by one (tests and the benchmark time them).
class WcsphStep {
 public:
  /// `boundary` may be null (bouncing box only); it must outlive the step.
  WcsphStep(const FluidParameters& parameters, const BoundaryParticles* boundary);

  /// Rebuilds `grid` on the current positions and reorders `particles` by cell.
  void sort_by_cell(ParticleSet& particles, NeighbourGrid& grid) const;
  /// Density (fluid and boundary neighbours) and pressure from the equation of state.
  void compute_density(ParticleSet& particles, const NeighbourGrid& grid) const;
  /// Accelerations (pressure, viscosity, gravity) and the XSPH correction; needs the neighbour
  /// masks of `compute_density` on the same grid and positions.
  void compute_forces(ParticleSet& particles, const NeighbourGrid& grid) const;
  /// max |v| and max |a|; exact (max is order independent).
  [[nodiscard]] MotionExtremes extremes(const ParticleSet& particles) const;
  /// The stable substep: min(CFL, force criterion, max_time_step), never below the CFL step at
  /// the speed limit (the clamp keeps such steps stable) and within the viscosity's limit.
  /// (Solver::choose_dt fits it to the output time.)
  [[nodiscard]] double time_step(const MotionExtremes& extremes) const;
  /// Symplectic Euler, the speed limit, then the walls; returns what the last two had to repair.
  [[nodiscard]] Repairs integrate(ParticleSet& particles, float dt) const;

  [[nodiscard]] const FluidParameters& parameters() const { return parameters_; }
  [[nodiscard]] const Kernels& kernels() const { return kernels_; }

 private:
  FluidParameters parameters_;
  Kernels kernels_;
  const BoundaryParticles* boundary_;
};

}  // namespace fluidcast::sph
