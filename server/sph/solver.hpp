#pragma once
/// The SPH solver the server drives: a scene's fluid stepped with weakly compressible SPH
/// (Becker & Teschner 2007, see wcsph_step.hpp) or divergence-free SPH (Bender & Koschier 2015,
/// see dfsph_step.hpp), as the scene's "solver" says, in adaptive substeps up to each output time.
/// Pure library: no I/O, no logging, no globals. Bit-identical results for any thread count.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "scene/scene.hpp"
#include "sph/boundary_particles.hpp"
#include "sph/dfsph_step.hpp"
#include "sph/forces/non_pressure_forces.hpp"
#include "sph/neighbour_pairs.hpp"
#include "sph/repairs.hpp"
#include "sph/fluid_parameters.hpp"
#include "sph/thread_tuner.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/particle_set.hpp"
#include "sph/wcsph_step.hpp"

namespace fluidcast::sph {

/// Steps one scene. Particles are kept sorted by grid cell, so their order changes between
/// frames; `ids()` gives each one's index in the scene's initial list.
class Solver {
 public:
  /// Builds the fluid (and the boundary particles when the scene asks for them).
  /// `threads` = 0 uses the OpenMP default, kAdaptiveThreads adapts the count from 1 to the
  /// OpenMP default by measuring the frames (ThreadTuner). Throws scene::SceneError for
  /// impossible scenes.
  explicit Solver(const scene::Scene& scene, int threads = 0);
  static constexpr int kAdaptiveThreads = -1;

  /// Advances one output interval 1/frame_rate in as many substeps as stability needs.
  void advance_frame();
  /// The same, calling `after_substep(dt)` after each substep: for observables that must be time
  /// means over the substeps rather than samples at output times (a pressure that oscillates
  /// from substep to substep aliases with the frame rate when sampled once a frame).
  void advance_frame(const std::function<void(double dt)>& after_substep);
  /// One adaptive substep of at most `max_dt` seconds (tests count steps with it).
  void advance_substep(double max_dt);
  /// Simulated seconds since the start.
  [[nodiscard]] double time() const { return time_; }
  /// Frames advanced since the start (or the last reset()).
  [[nodiscard]] std::uint64_t frame_index() const { return frame_index_; }
  /// Number of fluid particles (boundary particles excluded).
  [[nodiscard]] std::size_t size() const { return particles_.size(); }
  /// Fluid particle positions (m, domain coordinates), in cell order.
  [[nodiscard]] std::span<const float> x() const { return particles_.x; }
  [[nodiscard]] std::span<const float> y() const { return particles_.y; }
  [[nodiscard]] std::span<const float> z() const { return particles_.z; }
  /// Velocities (m/s), in the same order.
  [[nodiscard]] std::span<const float> vx() const { return particles_.vx; }
  [[nodiscard]] std::span<const float> vy() const { return particles_.vy; }
  [[nodiscard]] std::span<const float> vz() const { return particles_.vz; }
  /// Density (kg/m^3) and pressure (Pa) from the last force evaluation.
  [[nodiscard]] std::span<const float> densities() const { return particles_.density; }
  [[nodiscard]] std::span<const float> pressures() const { return particles_.pressure; }
  /// Original index of each particle, in the same order.
  [[nodiscard]] std::span<const std::uint32_t> ids() const { return particles_.id; }
  /// |v| per fluid particle into `out` (size() entries).
  void speeds(std::span<float> out) const;
  /// Back to the initial state at time 0.
  void reset();

  /// What the last advance_frame() did.
  struct FrameStats {
    int substeps = 0;
    double min_dt = 0, max_dt = 0;
    double max_speed = 0;
    double max_density_ratio = 0;
    /// Mean over fluid particles of max(rho / rho0 - 1, 0) at the end of the frame.
    double mean_compression = 0;
    /// DFSPH (zero with WCSPH): iterations of the density and divergence solves summed over the
    /// frame's substeps, the largest of one solve, the mean error each solve reached (fraction;
    /// 1/s), and the solves that stopped at the iteration limit above their target.
    int density_iterations = 0, divergence_iterations = 0;
    int max_density_iterations = 0, max_divergence_iterations = 0;
    double density_error = 0, divergence_error = 0;
    int unconverged_solves = 0;
    /// DFSPH's implicit viscosity: CG iterations summed over the frame's substeps.
    int viscosity_iterations = 0;
    /// DFSPH with step_error_control: substeps shortened by the step controller (the compression
    /// the previous step left, not the CFL number, set their length).
    int error_limited_steps = 0;
    /// What the guards repaired during the frame (speed limit, NaN, bouncing box), both solvers.
    Repairs repairs;
    /// Any stability event: a repair or an unconverged solve.
    [[nodiscard]] bool eventful() const {
      return unconverged_solves > 0 || repairs.speed_limited > 0 || repairs.non_finite > 0 ||
             repairs.positions_clamped > 0;
    }
  };
  [[nodiscard]] const FrameStats& last_frame_stats() const { return stats_; }

  /// Counts since the start (or the last reset()).
  struct Totals {
    std::uint64_t substeps = 0;
    std::uint64_t density_iterations = 0, divergence_iterations = 0;
    std::uint64_t unconverged_solves = 0;
    std::uint64_t viscosity_iterations = 0;
    std::uint64_t error_limited_steps = 0;
    Repairs repairs;
  };
  [[nodiscard]] const Totals& totals() const { return totals_; }
  /// Which solver steps this scene.
  [[nodiscard]] scene::SolverKind solver_kind() const { return step_.parameters().solver; }
  /// The thread count the next frame runs with.
  [[nodiscard]] int threads_in_use() const;
  /// The adaptive count's tuner (nullptr unless built with kAdaptiveThreads).
  [[nodiscard]] const ThreadTuner* thread_tuner() const { return tuner_.get(); }

  /// The derived numbers (mass, speed of sound, ...).
  [[nodiscard]] const FluidParameters& parameters() const { return step_.parameters(); }
  /// Number of boundary particles (0 with the bouncing box).
  [[nodiscard]] std::size_t boundary_size() const { return boundary_ ? boundary_->size() : 0; }
  /// Bytes held by the fluid state, the grid and DFSPH's per-step pair data (boundary particles
  /// excluded).
  [[nodiscard]] std::size_t fluid_bytes() const {
    return particles_.bytes() + grid_.bytes() + (dfsph_ ? dfsph_->bytes() : 0) +
           (wcsph_material_ ? wcsph_material_->pairs.bytes() + wcsph_material_->forces.bytes() : 0);
  }
  /// The stages, for the benchmark: sort, density, forces, integrate in that order.
  [[nodiscard]] WcsphStep& step() { return step_; }
  [[nodiscard]] ParticleSet& particles() { return particles_; }
  [[nodiscard]] NeighbourGrid& grid() { return grid_; }

 private:
  void load_initial_state();
  /// Sort, density and forces at the current state (accelerations ready for the next dt).
  void evaluate();
  /// One substep of `dt` (the solver's own choice) and its statistics.
  void substep(double dt, FrameStats& stats);
  /// DFSPH's substep: non-pressure forces, density solve, advection, neighbours, divergence solve;
  /// returns what the advection's guards repaired.
  [[nodiscard]] Repairs dfsph_substep(float dt, FrameStats& stats);
  /// The solver's stable step, fitted to the `remaining` time to the next output.
  /// `error_limited`, when given: whether DFSPH's step controller chose the step.
  [[nodiscard]] double choose_dt(double remaining, bool* error_limited = nullptr) const;

  scene::InitialParticles initial_;
  std::unique_ptr<BoundaryParticles> boundary_;
  WcsphStep step_;
  std::unique_ptr<DfsphStep> dfsph_;
  /// WCSPH with surface tension or adhesion: the cubic-spline neighbour lists those units read
  /// and the units themselves (its viscosity and XSPH stay in its own pressure pass); null otherwise.
  struct WcsphMaterial {
    NeighbourPairs pairs;
    forces::NonPressureForces forces;
  };
  std::unique_ptr<WcsphMaterial> wcsph_material_;
  NeighbourGrid grid_;
  ParticleSet particles_;
  int threads_;
  std::unique_ptr<ThreadTuner> tuner_;
  double time_ = 0;
  std::uint64_t frame_index_ = 0;
  bool evaluated_ = false;
  FrameStats stats_;
  Totals totals_;
};

}  // namespace fluidcast::sph
