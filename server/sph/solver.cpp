#include "sph/solver.hpp"

#include "sph/kernels.hpp"
#include "sph/mesh_sampling.hpp"
#include "sph/parallel_thresholds.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <string>
#include <cmath>

namespace fluidcast::sph {

namespace {

FluidParameters parameters_for(const scene::Scene& scene, const scene::InitialParticles& initial) {
  return FluidParameters::from_scene(scene, initial.positions, initial.velocities);
}

std::unique_ptr<BoundaryParticles> boundary_for(const FluidParameters& p, const scene::Scene& scene) {
  if (p.boundary_model != scene::BoundaryModel::BoundaryParticles) return nullptr;
  const int layers = static_cast<int>(std::ceil(p.support_radius / p.particle_spacing - 1e-4f));
  std::vector<Vec3f> sheet;
  for (const auto& obstacle : scene.obstacles) {
    const auto samples = sample_surface(obstacle.triangles, p.particle_spacing);
    sheet.insert(sheet.end(), samples.begin(), samples.end());
  }
  // Akinci's sheet volumes with the kernel the solver sums its density with.
  const Kernels kernels(p.support_radius);
  const bool cubic = p.solver == scene::SolverKind::Dfsph;
  return std::make_unique<BoundaryParticles>(
      p.domain, p.particle_spacing, layers, p.particle_mass, p.support_radius, sheet, p.rest_density,
      [kernels, cubic](float r2) { return cubic ? kernels.cubic(std::sqrt(r2)) : kernels.poly6(r2); });
}

Box3f grid_bounds(const FluidParameters& p) {
  const float m = p.support_radius;
  return {{p.domain.min.x - m, p.domain.min.y - m, p.domain.min.z - m},
          {p.domain.max.x + m, p.domain.max.y + m, p.domain.max.z + m}};
}

/// Runs `body` with the solver's thread count, restoring the caller's setting.
template <class Body>
void with_threads(int threads, Body&& body) {
  if (threads <= 0) {
    body();
    return;
  }
  const int previous = omp_get_max_threads();
  omp_set_num_threads(threads);
  body();
  omp_set_num_threads(previous);
}

/// Threads runnable on the machine right now, this one included (Linux's /proc/stat
/// procs_running); -1 where it cannot be read.
int runnable_threads() {
  std::ifstream stat("/proc/stat");
  std::string key;
  while (stat >> key) {
    if (key == "procs_running") {
      int n = -1;
      stat >> n;
      return n;
    }
    stat.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return -1;
}

}  // namespace

Solver::Solver(const scene::Scene& scene, int threads)
    : initial_(scene::generate_particles(scene)),
      boundary_(boundary_for(parameters_for(scene, initial_), scene)),
      step_(parameters_for(scene, initial_), boundary_.get()),
      dfsph_(step_.parameters().solver == scene::SolverKind::Dfsph
                 ? std::make_unique<DfsphStep>(step_.parameters(), boundary_.get())
                 : nullptr),
      grid_(grid_bounds(step_.parameters()), step_.parameters().support_radius),
      threads_(threads) {
  const FluidParameters& p = step_.parameters();
  if (!dfsph_ && (p.surface_tension > 0.0f || p.adhesion > 0.0f)) {
    // The units' sums are written with the cubic spline: V is the volume a cubic-spline lattice
    // gives a particle, so that the lists' density is rho0 on the initial lattice.
    const float volume = FluidParameters::lattice_particle_mass_cubic(p.rest_density, p.particle_spacing,
                                                                      p.support_radius) /
                         p.rest_density;
    wcsph_material_ = std::make_unique<WcsphMaterial>(WcsphMaterial{
        NeighbourPairs(p.support_radius, volume, p.particle_mass, boundary_.get()),
        forces::NonPressureForces(p, boundary_ != nullptr, forces::ForceSelection::without_viscosity_and_xsph)});
  }
  if (threads == kAdaptiveThreads) {
    tuner_ = std::make_unique<ThreadTuner>(omp_get_max_threads());
    threads_ = tuner_->threads();
  }
  load_initial_state();
}

int Solver::threads_in_use() const { return threads_ > 0 ? threads_ : omp_get_max_threads(); }

void Solver::load_initial_state() {
  const std::size_t n = initial_.positions.size();
  particles_.resize(n, step_.parameters().xsph_epsilon > 0.0f);
  particles_.kappa_density.assign(dfsph_ ? n : 0, 0.0f);
  particles_.kappa_divergence.assign(dfsph_ ? n : 0, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    particles_.x[i] = initial_.positions[i].x;
    particles_.y[i] = initial_.positions[i].y;
    particles_.z[i] = initial_.positions[i].z;
    particles_.vx[i] = initial_.velocities[i].x;
    particles_.vy[i] = initial_.velocities[i].y;
    particles_.vz[i] = initial_.velocities[i].z;
    particles_.id[i] = static_cast<std::uint32_t>(i);
  }
  time_ = 0;
  frame_index_ = 0;
  evaluated_ = false;
  stats_ = {};
  totals_ = {};
  if (dfsph_) dfsph_->reset();
  with_threads(threads_, [&] { evaluate(); });
}

void Solver::reset() { load_initial_state(); }

void Solver::evaluate() {
  step_.sort_by_cell(particles_, grid_);
  if (dfsph_) {
    dfsph_->update_neighbours(particles_, grid_);
  } else {
    step_.compute_density(particles_, grid_);
    step_.compute_forces(particles_, grid_);
    if (wcsph_material_) {
      wcsph_material_->pairs.build(particles_, grid_, false);
      wcsph_material_->forces.accumulate(wcsph_material_->pairs.view(), particles_);
    }
  }
  evaluated_ = true;
}

double Solver::choose_dt(double remaining, bool* error_limited) const {
  const double dt = dfsph_ ? dfsph_->time_step(particles_, error_limited)
                           : step_.time_step(step_.extremes(particles_));
  // End exactly on the output time, without leaving a sliver of a step. A step limit stored as a
  // float (a fixed step, the frame interval) falls a rounding short of the double remainder:
  // within that it is the whole remainder, not two halves.
  if (dt >= remaining * (1.0 - 1e-6)) return remaining;
  // The rest of the frame in equal steps no longer than dt (recomputed each substep, so a limit
  // that shrinks mid-frame is still met). Steps of 5, 5, 3.3 and 3.3 ms cost a deep column's
  // warm-started DFSPH solve 400-500 iterations at each short-to-long change (the pressure it
  // carries is built for the previous step's length); 4 x 4.17 ms cost 43-51 a step
  // (docs/performance/scene.md, "Equal substeps, shipped"). The frame-end density error then also
  // stops reading the short last substep's.
  return remaining / std::ceil(remaining / dt * (1.0 - 1e-9));
}

Repairs Solver::dfsph_substep(float dt, FrameStats& stats) {
  dfsph_->apply_non_pressure_forces(particles_, dt);
  const SolveResult& viscosity = dfsph_->viscosity_result();
  stats.viscosity_iterations += viscosity.iterations;
  totals_.viscosity_iterations += static_cast<std::uint64_t>(viscosity.iterations);
  // A viscosity solve that ran and stopped short of its target counts like the others.
  const int viscosity_unconverged = viscosity.iterations > 0 && !viscosity.converged ? 1 : 0;
  stats.unconverged_solves += viscosity_unconverged;
  totals_.unconverged_solves += static_cast<std::uint64_t>(viscosity_unconverged);
  const SolveResult density = dfsph_->solve_density(particles_, dt);
  const Repairs repairs = dfsph_->advect(particles_, dt);
  step_.sort_by_cell(particles_, grid_);
  dfsph_->update_neighbours(particles_, grid_);
  dfsph_->limit_next_step(particles_, dt);
  const SolveResult divergence = dfsph_->solve_divergence(particles_, dt);
  stats.density_iterations += density.iterations;
  stats.divergence_iterations += divergence.iterations;
  stats.max_density_iterations = std::max(stats.max_density_iterations, density.iterations);
  stats.max_divergence_iterations = std::max(stats.max_divergence_iterations, divergence.iterations);
  // Summed here, divided by the substeps at the end of the frame.
  stats.density_error += density.error;
  stats.divergence_error += divergence.error;
  const int unconverged = (density.converged ? 0 : 1) + (divergence.converged ? 0 : 1);
  stats.unconverged_solves += unconverged;
  totals_.density_iterations += static_cast<std::uint64_t>(density.iterations);
  totals_.divergence_iterations += static_cast<std::uint64_t>(divergence.iterations);
  totals_.unconverged_solves += static_cast<std::uint64_t>(unconverged);
  return repairs;
}

void Solver::substep(double dt, FrameStats& stats) {
  Repairs repairs;
  if (dfsph_) {
    repairs = dfsph_substep(static_cast<float>(dt), stats);
  } else {
    repairs = step_.integrate(particles_, static_cast<float>(dt));
    evaluate();
  }
  // With the bouncing box as the walls, its hits are the wall model at work, not a repair.
  if (!boundary_) repairs.positions_clamped = 0;
  stats.repairs += repairs;
  totals_.repairs += repairs;
  ++totals_.substeps;
}

void Solver::advance_substep(double max_dt) {
  FrameStats stats;
  with_threads(threads_, [&] {
    if (!evaluated_) evaluate();
    const double dt = choose_dt(max_dt);
    substep(dt, stats);
    time_ += dt;
  });
}

void Solver::advance_frame() { advance_frame({}); }

void Solver::advance_frame(const std::function<void(double dt)>& after_substep) {
  const auto started = std::chrono::steady_clock::now();
  ++frame_index_;
  const double frame_end = static_cast<double>(frame_index_) / step_.parameters().frame_rate;
  FrameStats stats;
  stats.min_dt = 1e30;
  // A trial of more threads needs idle cores for them: without, it is skipped unmeasured
  // (ThreadTuner::skip_trial).
  if (tuner_ && tuner_->trial_up_pending()) {
    const int runnable = runnable_threads();
    const int extra = tuner_->threads() - tuner_->chosen();
    if (runnable > 0 && omp_get_num_procs() - runnable < extra) {
      tuner_->skip_trial();
      threads_ = tuner_->threads();
    }
  }
  with_threads(threads_, [&] {
    while (time_ < frame_end) {
      bool error_limited = false;
      const double dt = choose_dt(frame_end - time_, &error_limited);
      if (error_limited) {
        ++stats.error_limited_steps;
        ++totals_.error_limited_steps;
      }
      substep(dt, stats);
      time_ = (frame_end - time_ <= dt) ? frame_end : time_ + dt;
      ++stats.substeps;
      stats.min_dt = std::min(stats.min_dt, dt);
      stats.max_dt = std::max(stats.max_dt, dt);
      if (after_substep) after_substep(dt);
    }
    const MotionExtremes e = step_.extremes(particles_);
    stats.max_speed = e.max_speed;
    float max_density = 0.0f;
    const auto n = static_cast<std::int64_t>(particles_.size());
#pragma omp parallel for schedule(static) reduction(max : max_density) if(n > kParallelStreamingLoop)
    for (std::int64_t i = 0; i < n; ++i)
      max_density = std::max(max_density, particles_.density[static_cast<std::size_t>(i)]);
    stats.max_density_ratio = max_density / step_.parameters().rest_density;
  });
  stats.mean_compression = particles_.mean_compression(step_.parameters().rest_density);
  if (stats.substeps > 0) {
    stats.density_error /= stats.substeps;
    stats.divergence_error /= stats.substeps;
  }
  if (stats.substeps == 0) stats.min_dt = 0;
  stats_ = stats;
  if (tuner_) {
    tuner_->record(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), stats.substeps);
    threads_ = tuner_->threads();
  }
}

void Solver::speeds(std::span<float> out) const {
  const std::size_t n = std::min(out.size(), particles_.size());
  for (std::size_t i = 0; i < n; ++i)
    out[i] = std::sqrt(particles_.vx[i] * particles_.vx[i] + particles_.vy[i] * particles_.vy[i] +
                       particles_.vz[i] * particles_.vz[i]);
}

}  // namespace fluidcast::sph
