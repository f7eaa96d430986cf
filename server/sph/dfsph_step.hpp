#pragma once
/// One substep of divergence-free SPH after Bender & Koschier 2015 ("Divergence-free smoothed
/// particle hydrodynamics", SCA) and 2017 (IEEE TVCG 23(3)): the factor alpha_i per particle, a
/// constant-density solve that corrects the predicted velocities before the position update and a
/// divergence solve that makes the new velocity field divergence-free, both warm-started from the
/// previous step, with a CFL step on the particle diameter.
///
/// Densities are kept relative to rho0 (rho^ = rho / rho0) and every sum is written with the
/// particle volume V = m / rho0. A "pressure" k_i (m^2/s^2, p_i = k_i rho_i^2 / rho0) changes the
/// velocities by dv_i = -dt (sum_j (k_i + k_j) V grad W_ij + k_i sum_b V_b grad W_ib). Solving
/// particle by particle for the k_i that cancels its own compression (neighbours' k fixed) gives
/// k_i = (rho^*_i - 1) alpha_i / dt^2 for the density and k_i = (D rho^_i / Dt) alpha_i / dt for the
/// divergence, alpha_i = 1 / (|sum_j V grad W_ij + sum_b V_b grad W_ib|^2 + sum_j |V grad W_ij|^2).
///
/// Walls: the static boundary particles of the WCSPH solver (Akinci et al. 2012 sampling, the
/// fluid lattice continued for ceil(h / dx) layers, volume V each). A wall particle b near the
/// fluid gets a density constraint of its own, rho_b = rho0 (its density from the fluid and the
/// other wall particles), and a pressure k_b >= 0 that pushes the fluid away from it: the fluid's
/// velocity changes by -dt sum_b (k_i + k_b) V grad W_ib. Wall particles do not move, so the
/// operator stays symmetric (J J^T, with J the constraints' velocity Jacobian) and the Jacobi
/// iteration that solves it stays stable. Two simpler walls were measured and dropped
/// (docs/performance/sph.md): the mirrored k_b = k_i once (Bender & Koschier 2017, SPlisHSPlasH)
/// cannot hold a pressure on the layered lattice, whose gradient sum equals the missing fluid's
/// (under a uniform pressure the first fluid layer is pushed into the wall, a resting column
/// compresses at its floor and starts to churn); mirrored twice (the symmetric SPH force) makes
/// the operator non-symmetric and the iteration diverged on a closed box.
///
/// Neighbour data are built once per step: each particle's fluid neighbours with V grad W_ij,
/// and the iteration passes only gather. Every loop gathers per particle in a fixed neighbour
/// order, and errors are summed in fixed blocks, so results are bit-identical for any thread count.
///
/// The step holds the pressure solves; the non-pressure forces (viscosity, XSPH, surface tension,
/// adhesion, the implicit viscosity) are units of their own in sph/forces/, which read the step's
/// neighbour lists through forces::PairView.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "sph/boundary_particles.hpp"
#include "sph/fluid_parameters.hpp"
#include "sph/forces/non_pressure_forces.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_pairs.hpp"
#include "sph/particle_set.hpp"
#include "sph/repairs.hpp"
#include "sph/solve_result.hpp"

namespace fluidcast::sph {

class DfsphStep {
 public:
  /// `boundary` may be null (bouncing box only); it must outlive the step.
  DfsphStep(const FluidParameters& parameters, const BoundaryParticles* boundary);

  /// Neighbour lists with V grad W_ij, the boundary sums, density and alpha at the current
  /// positions; `particles` must be sorted by cell in `grid` (WcsphStep::sort_by_cell).
  void update_neighbours(ParticleSet& particles, const NeighbourGrid& grid);
  /// The CFL step dfsph_cfl dx / max |v| within [min, max] step and the viscosities' limits,
  /// and with FluidParameters::step_error_control the limit the last step's compression set;
  /// `error_limited`, when given, says whether that limit was the shortest.
  /// (Solver::choose_dt fits it to the output time.)
  [[nodiscard]] double time_step(const ParticleSet& particles, bool* error_limited = nullptr) const;
  /// With FluidParameters::step_error_control: the next step's limit from the compression the
  /// step of length `dt` just taken left (`particles`' densities at the new positions), e, the
  /// mean over fluid particles of max(rho / rho0 - 1, 0). Where e exceeds the density solve's
  /// last prediction of it by more than max_density_error e_max (the remainder r the linear
  /// prediction missed), the next step is at most dt max(0.2, 0.9 sqrt(e_max / r)), and never
  /// under half the CFL step; otherwise at most 1.5 dt. Off with the bouncing box as the walls
  /// (its repairs compress the fluid beyond any prediction). Returns e (0 when off).
  double limit_next_step(const ParticleSet& particles, float dt);
  /// The scene's non-pressure forces (sph/forces/) at the current neighbours: v += dt (gravity +
  /// each explicit force), the XSPH correction, then the implicit viscosity's solve.
  void apply_non_pressure_forces(ParticleSet& particles, float dt);
  /// The implicit viscosity solve of the last apply_non_pressure_forces (zero iterations when the
  /// viscosity is explicit or off).
  [[nodiscard]] const SolveResult& viscosity_result() const { return forces_.viscosity_result(); }
  /// Corrects the velocities so that the positions after dt have density rho0.
  SolveResult solve_density(ParticleSet& particles, float dt);
  /// x += dt v, the bouncing box as last guard; returns its hits and the NaN velocities it stopped.
  [[nodiscard]] Repairs advect(ParticleSet& particles, float dt);
  /// Corrects the velocities at the new positions to a divergence-free field; `dt` is the step
  /// just taken (it scales the warm start and the solver's k).
  SolveResult solve_divergence(ParticleSet& particles, float dt);

  /// Forgets the walls' pressures (back to the initial state); with `hydrostatic_start`, the next
  /// update_neighbours sets the density solve's pressures from hydrostatics.
  void reset();
  /// Bytes of the per-step neighbour data.
  [[nodiscard]] std::size_t bytes() const;

 private:
  /// Predicted compression (rho* - 1), or the compression rate, of every fluid and active wall
  /// particle from the current velocities; returns the mean violation per fluid particle. Also leaves in `k_` and `wall_k_` the projected pressure change max(kappa + w e alpha /
  /// dt^n, 0) - kappa of every fluid and active wall particle.
  double compute_residual(const ParticleSet& particles, const std::vector<float>& kappa,
                          const std::vector<float>& wall_kappa, float dt, bool divergence);
  /// v_i -= dt (sum_j (k_i + k_j) grad_ij + sum_b (k_i + k_b) grad_ib) for the k in `k` and
  /// `wall_k`; adds them to `kappa` and `wall_kappa` when given.
  void apply_pressure(ParticleSet& particles, const std::vector<float>& k,
                      const std::vector<float>& wall_k, std::vector<float>* kappa,
                      std::vector<float>* wall_kappa, float dt);
  /// The wall pairs by wall particle, the walls' densities, alphas and active list.
  void update_walls(std::size_t n);
  /// k = |g| d for the fluid standing on the floor (d its depth in its contiguous column), and for
  /// each wall particle next to it that pressure carried to the wall particle's height.
  void start_hydrostatic(ParticleSet& particles);
  SolveResult solve(ParticleSet& particles, std::vector<float>& kappa, std::vector<float>& wall_kappa,
                    float warm_start, double target, int min_iterations, float dt, bool divergence);
  /// The density prediction's remainder at the current velocities, into `remainder_` (per fluid
  /// particle) and `wall_remainder_` (per active wall particle): the relative density at the
  /// predicted positions, sum_j V W(|x_i + dt v_i - x_j - dt v_j|) + sum_b psi_b / m V
  /// W(|x_i + dt v_i - x_b|), less the linear prediction rho_i + dt sum (v_i - v_j) . grad W_ij,
  /// where positive; for a wall particle the fluid's share likewise.
  void measure_remainder(const ParticleSet& particles, float dt);

  FluidParameters parameters_;
  Kernels kernels_;
  const BoundaryParticles* boundary_;
  float volume_;
  /// This step's neighbour lists (fluid and wall pairs) and their sums.
  NeighbourPairs pairs_;
  forces::NonPressureForces forces_;
  /// Fewer neighbours than this (fluid and boundary): a free-surface particle.
  std::uint32_t surface_neighbours_;
  /// Per particle: alpha.
  std::vector<float> alpha_;
  /// Per step: the transpose of the wall pairs, each wall particle's fluid neighbours (fluid slot,
  /// V grad W_ib), in fluid order.
  std::vector<std::uint32_t> wall_pair_start_, wall_fluid_, wall_cursor_;
  std::vector<float> wall_fluid_gx_, wall_fluid_gy_, wall_fluid_gz_;
  /// Per wall particle (all of them, in the wall's own fixed order): rho_b / rho0 from the other
  /// wall particles (constant), this step's rho_b / rho0, alpha_b, and the pressures of both solves.
  std::vector<float> wall_self_density_, wall_density_, wall_alpha_;
  /// The longest next step the step controller allows (limit_next_step; infinite when off).
  double error_step_limit_ = std::numeric_limits<double>::infinity();
  /// The smallest diagonal a wall particle's step uses (see update_walls).
  float wall_alpha_floor_ = 0.0f;
  std::vector<float> wall_kappa_density_, wall_kappa_divergence_;
  /// The wall particles with fluid neighbours this step (the solve's wall unknowns).
  std::vector<std::uint32_t> wall_active_;
  /// Per particle scratch: this iteration's k (fluid, and wall in wall order).
  std::vector<float> k_, wall_k_;
  std::vector<double> wall_block_sums_;
  std::vector<double> block_sums_, block_compression_;
  /// The last density residual's predicted compression: the mean over fluid particles of
  /// max(rho* - 1, 0), the measure the step controller compares the realized one with.
  double predicted_compression_ = 0.0;
  /// The share of the Jacobi step the current solve takes (halved whenever its error grows).
  float relaxation_ = 1.0f;
  /// The wall lattice's share of a fluid particle's density at the walls' clearance (0: no
  /// clearance constraint; each particle's own share is in pairs_).
  float clearance_share_ = 0.0f;
  /// Per fluid particle: the clearance multiplier's next increment and its total over the current
  /// density solve.
  std::vector<float> clearance_k_, clearance_total_;
  /// Whether the current solve carries the clearance constraint (the density solve, with walls).
  bool clearance_applies_ = false;
  /// Per fluid and per wall particle: the density prediction's nonlinear remainder
  /// (measure_remainder), and whether the current solve adds it to the linear prediction.
  std::vector<float> remainder_, wall_remainder_, clearance_remainder_;
  /// Scratch: x + dt v per fluid particle.
  std::vector<float> predicted_x_, predicted_y_, predicted_z_;
  bool remainder_applies_ = false;
  /// Whether the next update_neighbours starts the pressures from hydrostatics.
  bool hydrostatic_pending_ = false;
  /// Corrections the current solve has computed (since its last damping), and Chebyshev's weight.
  int chebyshev_iteration_ = 0;
  float chebyshev_omega_ = 1.0f;
};

}  // namespace fluidcast::sph
