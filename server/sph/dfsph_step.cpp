#include "sph/dfsph_step.hpp"

#include "sph/bouncing_box.hpp"
#include "sph/parallel_thresholds.hpp"


#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

namespace fluidcast::sph {

namespace {
using Index = std::int64_t;
inline std::size_t at(Index i) { return static_cast<std::size_t>(i); }

/// Particles per block of the deterministic error sums (and per task of the residual loops).
constexpr std::size_t kBlock = 512;
/// Share of the previous step's pressure each solve starts from (Bender & Koschier 2017 warm-start
/// both solvers). The density solve's pressure is mostly the hydrostatic field, the same from step
/// to step, which a Jacobi solve would otherwise rebuild over ~depth^2 iterations; the divergence
/// solve's changes sign between steps, so it starts from half (as SPlisHSPlasH does).
constexpr float kDensityWarmStart = 1.0f;
constexpr float kDivergenceWarmStart = 0.5f;
/// Share of a Jacobi step taken when it lowers a pressure (see compute_residual).
constexpr float kLowering = 0.25f;
/// An iteration whose error grows by more than this factor is diverging (in a shaft a few particles
/// wide the walls' coupling takes the Jacobi step past its stable range: error x2-3 per
/// iteration, then NaN); from then on that solve takes half the step, halved again at each growth.
/// Measured: 1.5 holds the 3-particle shaft, 3 is too late; the dam break's iterations do not change.
constexpr double kGrowth = 1.5;
/// The correction of a solve from which Chebyshev acceleration acts (Wang 2015 delays it by a few
/// iterations too): the shallow scenes' solves, which converge within it, run plain Jacobi.
constexpr int kChebyshevDelay = 5;
/// The density prediction's remainder: iterations between measurements, and the most checks of
/// a converged solve against a fresh one.
constexpr int kRemainderRound = 10;
constexpr int kRemainderChecks = 2;
/// The step controller's factors (FluidParameters::step_error_control), the usual ones of an
/// error-per-step controller (Hairer, Norsett & Wanner, "Solving Ordinary Differential Equations
/// I", 2nd ed., II.4: safety 0.9, growth at most 1.5-5 per step, here the low end, since a deep
/// column's warm start pays for each change of step length). The shrink bound never bound on the
/// dam break (docs/performance/scene.md, "2026-12-25, fourth session").
constexpr double kErrorSafety = 0.9;
constexpr double kErrorGrowth = 1.5;
constexpr double kErrorShrink = 0.2;
/// The shortest step the controller takes, as a share of the CFL step.
constexpr double kErrorFloor = 0.5;
/// ... or by more than this factor over the smallest error since the solve began (or last halved).
constexpr double kDiverged = 10.0;
/// Below this share of a full interior neighbourhood a particle is taken to be at the free
/// surface, where the divergence solve leaves it alone (20 of ~33 at h = 2 dx, as SPlisHSPlasH).
constexpr double kSurfaceNeighbourShare = 0.6;

/// Lattice points within `support` of one lattice point (itself included).
std::uint32_t lattice_neighbours(float spacing, float support) {
  const int n = static_cast<int>(std::ceil(support / spacing));
  std::uint32_t count = 0;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const float r2 = spacing * spacing * static_cast<float>(i * i + j * j + k * k);
        if (r2 < support * support) ++count;
      }
  return count;
}
}  // namespace

DfsphStep::DfsphStep(const FluidParameters& parameters, const BoundaryParticles* boundary)
    : parameters_(parameters),
      kernels_(parameters.support_radius),
      boundary_(boundary),
      volume_(parameters.particle_mass / parameters.rest_density),
      pairs_(parameters.support_radius, volume_, parameters.particle_mass, boundary),
      forces_(parameters, boundary != nullptr),
      surface_neighbours_(static_cast<std::uint32_t>(
          kSurfaceNeighbourShare *
          lattice_neighbours(parameters.particle_spacing, parameters.support_radius))) {
  if (boundary_ == nullptr) return;
  // Each wall particle's density from the other wall particles: constant, computed once.
  const std::size_t m = boundary_->size();
  wall_self_density_.assign(m, 0.0f);
  const float* bx = boundary_->x().data();
  const float* by = boundary_->y().data();
  const float* bz = boundary_->z().data();
  const float h2 = kernels_.support_radius_squared();
  for (std::size_t b = 0; b < m; ++b) {
    float rho = 0.0f;
    boundary_->grid().for_each_candidate_range(bx[b], by[b], bz[b], [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t c = begin; c < end; ++c) {
        const float dx = bx[b] - bx[c], dy = by[b] - by[c], dz = bz[b] - bz[c];
        const float r2 = dx * dx + dy * dy + dz * dz;
        // The walls' own lattice only: a sheet lying on a wall (an obstacle standing on the floor)
        // would otherwise fill the wall particle's neighbourhood beyond rho0 with solid, leaving a
        // constraint no fluid pressure can meet.
        if (r2 < h2 && !boundary_->sheet()[c]) rho += volume_ * kernels_.cubic(std::sqrt(r2));
      }
    });
    wall_self_density_[b] = rho;
  }
  wall_density_.assign(m, 0.0f);
  wall_alpha_.assign(m, 0.0f);
  // sum_i |V grad W_ib|^2 of a first-layer wall particle under a fluid lattice half-space.
  double s2 = 0.0;
  const float dx = parameters_.particle_spacing;
  const int reach = static_cast<int>(std::ceil(parameters_.support_radius / dx));
  for (int k = -reach; k <= reach; ++k)
    for (int j = 0; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const float ox = dx * static_cast<float>(i), oy = dx * (static_cast<float>(j) + 1.0f),
                    oz = dx * static_cast<float>(k);
        const float r = std::sqrt(ox * ox + oy * oy + oz * oz);
        const double f = volume_ * kernels_.cubic_gradient_factor(r);
        s2 += f * f * r * r;
      }
  wall_alpha_floor_ = static_cast<float>(s2);
  // The clearance bound: the walls' share of the density of a particle `wall_clearance` spacings
  // from a flat wall's face, its `reach` lattice layers beginning half a spacing beyond the face.
  if (parameters_.wall_clearance > 0.0f) {
    double share = 0.0;
    for (int k = -reach; k <= reach; ++k)
      for (int j = 0; j < reach; ++j)
        for (int i = -reach; i <= reach; ++i) {
          const float ox = dx * static_cast<float>(i), oz = dx * static_cast<float>(k);
          const float oy = dx * (parameters_.wall_clearance + 0.5f + static_cast<float>(j));
          share += volume_ * kernels_.cubic(std::sqrt(ox * ox + oy * oy + oz * oz));
        }
    clearance_share_ = static_cast<float>(share);
  }
  // A sheet particle stands for the solid behind the obstacle's surface: its own density is that of
  // a wall lattice particle under a flat wall (the lattice half-space it would head, itself
  // included), so that fluid resting against it meets the same constraint as at a wall. Its sheet
  // neighbours' Akinci volumes would sum to rho0 on their own and leave the fluid no room.
  double half_space = 0.0;
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= 0; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const float r = dx * std::sqrt(static_cast<float>(i * i + j * j + k * k));
        half_space += volume_ * kernels_.cubic(r);
      }
  for (std::size_t b = 0; b < m; ++b)
    if (boundary_->sheet()[b]) wall_self_density_[b] = static_cast<float>(half_space);
  wall_kappa_density_.assign(m, 0.0f);
  wall_kappa_divergence_.assign(m, 0.0f);
  wall_k_.assign(m, 0.0f);
  wall_pair_start_.assign(m + 1, 0);
  wall_cursor_.assign(m, 0);
}

void DfsphStep::update_neighbours(ParticleSet& particles, const NeighbourGrid& grid) {
  const std::size_t n = particles.size();
  for (auto* a : {&alpha_, &k_, &clearance_k_, &clearance_total_}) a->resize(n);
  if (particles.kappa_density.size() != n) particles.kappa_density.assign(n, 0.0f);
  if (particles.kappa_divergence.size() != n) particles.kappa_divergence.assign(n, 0.0f);
  // The lattice's share is needed only with a clearance.
  pairs_.build(particles, grid, boundary_ != nullptr && clearance_share_ > 0.0f);
  const float alpha_floor = 1e-6f / (parameters_.particle_spacing * parameters_.particle_spacing);
  for (std::size_t i = 0; i < n; ++i) {
    particles.density[i] = pairs_.density[i] * parameters_.rest_density;
    const float sx = pairs_.grad_sum_x[i], sy = pairs_.grad_sum_y[i], sz = pairs_.grad_sum_z[i];
    const float denominator = sx * sx + sy * sy + sz * sz + pairs_.grad_square_sum[i];
    alpha_[i] = denominator > alpha_floor ? 1.0f / denominator : 0.0f;
  }
  if (boundary_ != nullptr) update_walls(n);
  if (hydrostatic_pending_) {
    start_hydrostatic(particles);
    hydrostatic_pending_ = false;
  }
  // The particles' pressure p = k rho^2 / rho0 of the last step: both solves' k, as both pushed
  // the velocities with the same operator (the density solve's alone understates it).
  for (std::size_t i = 0; i < n; ++i)
    particles.pressure[i] = (particles.kappa_density[i] + particles.kappa_divergence[i]) * pairs_.density[i] *
                            pairs_.density[i] * parameters_.rest_density;
}

void DfsphStep::start_hydrostatic(ParticleSet& particles) {
  const Vec3f g = parameters_.gravity;
  const float g_norm = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
  if (!(g_norm > 0.0f)) return;
  // Heights along -g, and two axes across it that bin the particles into columns one spacing wide.
  const std::array<double, 3> up{-g.x / g_norm, -g.y / g_norm, -g.z / g_norm};
  const std::array<double, 3> helper = std::abs(up[0]) < 0.9 ? std::array<double, 3>{1, 0, 0} : std::array<double, 3>{0, 1, 0};
  const auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const auto across_a = cross(up, helper);
  const double length = std::sqrt(across_a[0] * across_a[0] + across_a[1] * across_a[1] + across_a[2] * across_a[2]);
  const std::array<double, 3> a{across_a[0] / length, across_a[1] / length, across_a[2] / length};
  const auto b = cross(up, a);
  const auto dot = [](const std::array<double, 3>& u, double x, double y, double z) { return u[0] * x + u[1] * y + u[2] * z; };
  const double dx = parameters_.particle_spacing;
  const Box3f& box = parameters_.domain;
  double floor = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 8; ++c)
    floor = std::min(floor, dot(up, c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y,
                                c & 4 ? box.max.z : box.min.z));
  const std::size_t n = particles.size();
  struct Member {
    std::int64_t a, b;  ///< the column's cell across the gravity
    double height;
    std::uint32_t particle;
  };
  std::vector<Member> by_column(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = particles.x[i], y = particles.y[i], z = particles.z[i];
    by_column[i] = {static_cast<std::int64_t>(std::floor(dot(a, x, y, z) / dx)),
                    static_cast<std::int64_t>(std::floor(dot(b, x, y, z) / dx)), dot(up, x, y, z),
                    static_cast<std::uint32_t>(i)};
  }
  // Each column from the bottom up: while the next particle is within 1.5 spacings of the one
  // below, it is part of the column standing on the floor (if its lowest particle does).
  std::sort(by_column.begin(), by_column.end(), [](const Member& l, const Member& r) {
    return std::tie(l.a, l.b, l.height) < std::tie(r.a, r.b, r.height);
  });
  std::fill(particles.kappa_density.begin(), particles.kappa_density.end(), 0.0f);
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin;
    while (end < n && by_column[end].a == by_column[begin].a && by_column[end].b == by_column[begin].b) ++end;
    if (by_column[begin].height - floor <= 1.5 * dx) {
      std::size_t top = begin;
      while (top + 1 < end && by_column[top + 1].height - by_column[top].height <= 1.5 * dx) ++top;
      // Measured from the top particle, not from the block's face half a spacing above it: in the
      // converged solve the top layer carries no pressure (its density lacks the neighbours above),
      // and k = |g| (d + dx / 2) threw the 20-layer column 1.1 % up (0.7 % from the top particle).
      const double surface = by_column[top].height;
      for (std::size_t k = begin; k <= top; ++k)
        particles.kappa_density[by_column[k].particle] = static_cast<float>(g_norm * (surface - by_column[k].height));
    }
    begin = end;
  }
  if (boundary_ == nullptr) return;
  // A wall particle carries the largest hydrostatic pressure of its fluid neighbours, at its height.
  const float* bx = boundary_->x().data();
  const float* by = boundary_->y().data();
  const float* bz = boundary_->z().data();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(particles.kappa_density[i] > 0.0f)) continue;
    for (std::uint32_t p = pairs_.wall_offset[i]; p < pairs_.wall_offset[i + 1]; ++p) {
      const std::uint32_t w = pairs_.wall_neighbour[p];
      const double k = particles.kappa_density[i] +
                       g_norm * (dot(up, particles.x[i], particles.y[i], particles.z[i]) - dot(up, bx[w], by[w], bz[w]));
      wall_kappa_density_[w] = std::max(wall_kappa_density_[w], static_cast<float>(k));
    }
  }
}

void DfsphStep::update_walls(std::size_t n) {
  // The fluid-wall pairs by wall particle (a counting sort in fluid order: deterministic), the
  // wall particles' densities and alphas, and the list of those next to the fluid.
  const std::size_t m = boundary_->size();
  const std::size_t pairs = pairs_.wall_neighbour.size();
  std::fill(wall_pair_start_.begin(), wall_pair_start_.end(), 0u);
  for (std::size_t p = 0; p < pairs; ++p) ++wall_pair_start_[pairs_.wall_neighbour[p] + 1];
  for (std::size_t b = 0; b < m; ++b) wall_pair_start_[b + 1] += wall_pair_start_[b];
  wall_fluid_.resize(pairs);
  for (auto* a : {&wall_fluid_gx_, &wall_fluid_gy_, &wall_fluid_gz_}) a->resize(pairs);
  std::copy(wall_pair_start_.begin(), wall_pair_start_.end() - 1, wall_cursor_.begin());
  wall_active_.clear();
  // Densities: the constant wall part plus each fluid neighbour's W, summed in the same pass.
  std::copy(wall_self_density_.begin(), wall_self_density_.end(), wall_density_.begin());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = pairs_.wall_offset[i]; p < pairs_.wall_offset[i + 1]; ++p) {
      const std::uint32_t b = pairs_.wall_neighbour[p];
      // The wall particle sees the fluid particle's own volume: the pair's values without psi_b / m.
      const float unscale = 1.0f / pairs_.wall_scale[b];
      wall_density_[b] += unscale * pairs_.wall_w[p];
      const std::uint32_t slot = wall_cursor_[b]++;
      wall_fluid_[slot] = static_cast<std::uint32_t>(i);
      wall_fluid_gx_[slot] = unscale * pairs_.wall_grad_x[p];
      wall_fluid_gy_[slot] = unscale * pairs_.wall_grad_y[p];
      wall_fluid_gz_[slot] = unscale * pairs_.wall_grad_z[p];
    }
  }
  for (std::size_t b = 0; b < m; ++b) {
    const std::uint32_t first = wall_pair_start_[b], last = wall_pair_start_[b + 1];
    if (first == last) {
      // No fluid near: its pressure is released (the next contact starts from zero).
      wall_kappa_density_[b] = 0.0f;
      wall_kappa_divergence_[b] = 0.0f;
      wall_k_[b] = 0.0f;
      continue;
    }
    float s2 = 0.0f;
    for (std::uint32_t p = first; p < last; ++p)
      s2 += wall_fluid_gx_[p] * wall_fluid_gx_[p] + wall_fluid_gy_[p] * wall_fluid_gy_[p] +
            wall_fluid_gz_[p] * wall_fluid_gz_[p];
    // A wall particle that the fluid barely reaches has a tiny diagonal, and a full Jacobi step on
    // it would throw the few fluid particles it touches: its step is limited to that of a wall
    // particle under a full fluid half-space.
    // Its pressure moves the fluid by psi_b / m times what the fluid's motion changes its density.
    wall_alpha_[b] = 1.0f / (pairs_.wall_scale[b] * std::max(s2, wall_alpha_floor_));
    wall_active_.push_back(static_cast<std::uint32_t>(b));
  }
}

double DfsphStep::time_step(const ParticleSet& particles, bool* error_limited) const {
  float max_v2 = 0.0f;
  const Index n = static_cast<Index>(particles.size());
#pragma omp parallel for schedule(static) reduction(max : max_v2) if (n > kParallelStreamingLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    max_v2 = std::max(max_v2, particles.vx[i] * particles.vx[i] + particles.vy[i] * particles.vy[i] +
                                  particles.vz[i] * particles.vz[i]);
  }
  const double v = std::sqrt(static_cast<double>(max_v2));
  double dt = parameters_.dfsph_max_time_step;
  if (v > 0 && std::isfinite(v)) dt = std::min(dt, parameters_.dfsph_cfl * parameters_.particle_spacing / v);
  // The non-pressure forces' own limits (the explicit viscosity's 0.125 h^2 / nu).
  dt = std::min(dt, forces_.max_time_step());
  if (error_limited) *error_limited = error_step_limit_ < dt;
  // Never below kErrorFloor of the CFL step: a remainder that a step that short does not bring
  // under the target is not the step's doing, and the cost stays bounded.
  dt = std::min(dt, std::max(error_step_limit_, kErrorFloor * dt));
  return std::max(dt, static_cast<double>(parameters_.dfsph_min_time_step));
}

double DfsphStep::limit_next_step(const ParticleSet& particles, float dt) {
  // With the bouncing box as the walls, the positions it puts back compress the fluid beyond any
  // prediction; that is no remainder of the step's, and shorter steps do not lower it.
  if (!parameters_.step_error_control || boundary_ == nullptr) return 0.0;
  // The frame's own measure (Solver::advance_frame), the same for any thread count.
  const double e = particles.mean_compression(parameters_.rest_density);
  // What the linear prediction missed: the kernel's curvature over the step, which grows as
  // dt^2. Past the target, the next step is the one that would have met it, with the usual safety
  // factor; otherwise the limit lifts by kErrorGrowth a step. (Shortening whenever the remainder
  // nears the target, without that threshold, read 0.0086 % on the dam break but shortened the
  // 40-layer column's steps at rest, where the remainder hovers at the target, and its pressure
  // slope left the 2 % gate: docs/performance/scene.md, "2026-12-25, fourth session".)
  const double target = parameters_.max_density_error;
  const double missed = e - predicted_compression_;
  const double factor =
      missed > target ? std::max(kErrorSafety * std::sqrt(target / missed), kErrorShrink) : kErrorGrowth;
  error_step_limit_ = static_cast<double>(dt) * factor;
  return e;
}

void DfsphStep::apply_non_pressure_forces(ParticleSet& particles, float dt) {
  forces_.apply(pairs_.view(), particles, dt);
}

double DfsphStep::compute_residual(const ParticleSet& particles, const std::vector<float>& kappa,
                                   const std::vector<float>& wall_kappa, float dt, bool divergence) {
  const std::size_t n = particles.size();
  const float* vx = particles.vx.data();
  const float* vy = particles.vy.data();
  const float* vz = particles.vz.data();
  const auto blocks = static_cast<Index>((n + kBlock - 1) / kBlock);
  block_sums_.resize(static_cast<std::size_t>(blocks));
  block_compression_.resize(static_cast<std::size_t>(blocks));
  const std::uint32_t surface = surface_neighbours_;
  // k = residual alpha / dt^2 (density) or residual alpha / dt (divergence).
  const float k_scale = divergence ? 1.0f / dt : 1.0f / (dt * dt);
  // The divergence residual is reported as the compression it would cause over the step,
  // dt D(rho/rho0)/Dt (SPlisHSPlasH's measure), so that both targets are fractions of rho0.
  const float rate_to_error = divergence ? dt : 1.0f;
  // The density solve also counts a share of the over-pressure: an expanded particle (e < 0) that
  // still carries pressure kappa is pushed apart by up to min(-e, kappa / (alpha k_scale)) too
  // much. With compression alone the solve stops as soon as nothing is compressed, and a warm
  // start that carries the impulse of a step which had to stop the fluid throws it upwards
  // (docs/performance/scene.md, "2026-12-23" and "2026-12-23, evening").
  const float over_weight = divergence ? 0.0f : parameters_.over_pressure_weight;
  const auto over_pressure = [over_weight, k_scale](float e, float total, float alpha) {
    return over_weight > 0.0f && e < 0.0f && alpha > 0.0f ? over_weight * std::min(-e, total / (alpha * k_scale))
                                                           : 0.0f;
  };
  // The residual keeps its sign: where the pressure is positive, too little density lowers it
  // again. The pressure itself is projected onto k >= 0 (projected Jacobi, the clamp IISPH puts
  // on its pressure), so the solver never pulls (no tension at a free surface). Raising a
  // pressure takes the full Jacobi step, lowering it a quarter: the iteration matrix has
  // eigenvalues up to ~3 (measured: plain Jacobi at 0.7 diverges, at 0.6 converges), and the
  // quarter step keeps the pair of steps contracting for eigenvalues up to 5.
  const float omega = relaxation_;
  // The walls' clearance (FluidParameters::wall_clearance): a second constraint on each fluid
  // particle's density solve, the wall lattice's share of its density, predicted over the step,
  // at most its share at the clearance, met by a multiplier of its own (below).
  const bool clearance = clearance_applies_;  // set by solve(): the density solve, with walls
  const bool remainder = remainder_applies_ && !divergence;
  const float clearance_share = clearance_share_;
  // Chebyshev semi-iterative acceleration (Wang 2015, "A Chebyshev semi-iterative approach for
  // accelerating projective and position-based dynamics"): from correction kChebyshevDelay on,
  // each correction is w times the Jacobi one plus (w - 1) times the previous correction (kept in
  // k_ from the last call), w = 2 / (2 - rho^2) and then w_k = 4 / (4 - rho^2 w_{k-1}), rho the
  // iteration's spectral radius. A deep column's Jacobi converges like rho^k with rho close to 1
  // (the hydrostatic pressure travels a layer per iteration); the recurrence shortens that to
  // about sqrt of the count (docs/performance/scene.md, "2026-12-25").
  const float rho = parameters_.chebyshev_rho;
  const int iteration = chebyshev_iteration_++;
  if (rho <= 0.0f || iteration < kChebyshevDelay)
    chebyshev_omega_ = 1.0f;
  else if (iteration == kChebyshevDelay)
    chebyshev_omega_ = 2.0f / (2.0f - rho * rho);
  else
    chebyshev_omega_ = 4.0f / (4.0f - rho * rho * chebyshev_omega_);
  const float w = chebyshev_omega_;
  const auto project = [omega, w](float total, float step, bool active, float previous) {
    float next = total + omega * (step > 0.0f ? step : kLowering * step);
    if (w > 1.0f) next = total + w * (next - total) + (w - 1.0f) * previous;
    return active ? std::max(next, 0.0f) - total : -total;
  };
#pragma omp parallel for schedule(static) if (static_cast<Index>(n) > kParallelNeighbourLoop)
  for (Index b = 0; b < blocks; ++b) {
    double sum = 0.0, compression = 0.0;
    const std::size_t end = std::min(n, (at(b) + 1) * kBlock);
    for (std::size_t i = at(b) * kBlock; i < end; ++i) {
      float s = 0.0f;
      for (std::uint32_t p = pairs_.offset[i]; p < pairs_.offset[i + 1]; ++p) {
        const std::uint32_t j = pairs_.neighbour[p];
        s += (vx[i] - vx[j]) * pairs_.grad_x[p] + (vy[i] - vy[j]) * pairs_.grad_y[p] + (vz[i] - vz[j]) * pairs_.grad_z[p];
      }
      for (std::uint32_t p = pairs_.wall_offset[i]; p < pairs_.wall_offset[i + 1]; ++p)
        s += vx[i] * pairs_.wall_grad_x[p] + vy[i] * pairs_.wall_grad_y[p] + vz[i] * pairs_.wall_grad_z[p];
      float e;
      bool active = true;
      if (divergence) {
        e = s;
        active = pairs_.neighbour_count[i] >= surface;
      } else {
        e = pairs_.density[i] + dt * s - 1.0f;
        if (remainder) e += remainder_[i];
        compression += std::max(e, 0.0f);
        if (clearance) {
          // The clearance's own multiplier, pushing through the wall lattice's gradient alone (the
          // walls' normal force): its diagonal dt^2 |g|^2 is exact for the particle, where the
          // density constraint's alpha is not (a full neighbourhood cancels the wall's gradient).
          const float gx = pairs_.lattice_gx[i], gy = pairs_.lattice_gy[i], gz = pairs_.lattice_gz[i];
          const float g2 = gx * gx + gy * gy + gz * gz;
          float ec = pairs_.lattice_share[i] + dt * (vx[i] * gx + vy[i] * gy + vz[i] * gz) - clearance_share;
          if (remainder) ec += clearance_remainder_[i];
          const float total = clearance_total_[i];
          clearance_k_[i] = g2 > 0.0f ? std::max(total + ec / (dt * dt * g2), 0.0f) - total : -total;
          if (ec > 0.0f) sum += ec;
        }
      }
      k_[i] = project(kappa[i], e * alpha_[i] * k_scale, active, k_[i]);
      sum += active && e > 0.0f ? e * rate_to_error : over_pressure(e, kappa[i], alpha_[i]);
    }
    block_sums_[at(b)] = sum;
    block_compression_[at(b)] = compression;
  }
  double total = 0.0;
  for (const double s : block_sums_) total += s;
  predicted_compression_ = 0.0;
  for (const double s : block_compression_) predicted_compression_ += s;
  if (n > 0) predicted_compression_ /= static_cast<double>(n);
  // The walls' constraints: rho_b* = rho_b + dt sum_i (0 - v_i) . grad W_bi = rho_b + dt sum_i
  // v_i . V grad W_ib. Active for the divergence only where the fluid covers the particle
  // (rho_b >= rho0), as the free-surface rule does for the fluid.
  const auto walls = static_cast<Index>(wall_active_.size());
  const auto wall_blocks = (walls + static_cast<Index>(kBlock) - 1) / static_cast<Index>(kBlock);
  wall_block_sums_.resize(static_cast<std::size_t>(wall_blocks));
#pragma omp parallel for schedule(static) if (walls > kParallelNeighbourLoop)
  for (Index wb = 0; wb < wall_blocks; ++wb) {
    double sum = 0.0;
    const auto end = std::min(walls, (wb + 1) * static_cast<Index>(kBlock));
    for (Index a = wb * static_cast<Index>(kBlock); a < end; ++a) {
      const std::uint32_t b = wall_active_[at(a)];
      float s = 0.0f;
      for (std::uint32_t p = wall_pair_start_[b]; p < wall_pair_start_[b + 1]; ++p) {
        const std::uint32_t i = wall_fluid_[p];
        s += vx[i] * wall_fluid_gx_[p] + vy[i] * wall_fluid_gy_[p] + vz[i] * wall_fluid_gz_[p];
      }
      float e;
      bool active = true;
      if (divergence) {
        e = s;
        active = wall_density_[b] >= 1.0f;
      } else {
        e = wall_density_[b] + dt * s - 1.0f;
        if (remainder) e += wall_remainder_[b];
      }
      wall_k_[b] = project(wall_kappa[b], e * wall_alpha_[b] * k_scale, active, wall_k_[b]);
      sum += active && e > 0.0f ? e * rate_to_error : over_pressure(e, wall_kappa[b], wall_alpha_[b]);
    }
    wall_block_sums_[at(wb)] = sum;
  }
  for (const double s : wall_block_sums_) total += s;
  return n > 0 ? total / static_cast<double>(n) : 0.0;
}

void DfsphStep::apply_pressure(ParticleSet& particles, const std::vector<float>& k,
                               const std::vector<float>& wall_k, std::vector<float>* kappa,
                               std::vector<float>* wall_kappa, float dt) {
  const Index n = static_cast<Index>(particles.size());
  const float* kk = k.data();
  const float* wk = wall_k.data();
#pragma omp parallel for schedule(static) if (n > kParallelNeighbourLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    const float ki = kk[i];
    float sx = 0.0f, sy = 0.0f, sz = 0.0f;
    for (std::uint32_t p = pairs_.offset[i]; p < pairs_.offset[i + 1]; ++p) {
      const float s = ki + kk[pairs_.neighbour[p]];
      sx += s * pairs_.grad_x[p];
      sy += s * pairs_.grad_y[p];
      sz += s * pairs_.grad_z[p];
    }
    for (std::uint32_t p = pairs_.wall_offset[i]; p < pairs_.wall_offset[i + 1]; ++p) {
      const float s = ki + wk[pairs_.wall_neighbour[p]];
      sx += s * pairs_.wall_grad_x[p];
      sy += s * pairs_.wall_grad_y[p];
      sz += s * pairs_.wall_grad_z[p];
    }
    if (clearance_applies_ && kappa != nullptr) {
      const float c = clearance_k_[i];
      sx += c * pairs_.lattice_gx[i];
      sy += c * pairs_.lattice_gy[i];
      sz += c * pairs_.lattice_gz[i];
      clearance_total_[i] += c;
    }
    particles.vx[i] -= dt * sx;
    particles.vy[i] -= dt * sy;
    particles.vz[i] -= dt * sz;
    if (kappa != nullptr) (*kappa)[i] += ki;
  }
  if (wall_kappa != nullptr)
    for (const std::uint32_t b : wall_active_) (*wall_kappa)[b] += wk[b];
}

namespace {
/// The iteration both solves share, from the pressures the velocities already carry: corrections
/// until the mean residual is at most `target` after at least `min_iterations`, or
/// `max_iterations` are spent. The pressures hold what was applied over the step (the next
/// step's warm start); `residual` leaves the change of each particle's pressure that the next
/// correction applies.
template <class Residual, class Apply, class Damp>
SolveResult iterate(double target, int min_iterations, int max_iterations, Residual&& residual, Apply&& apply,
                    Damp&& damp) {
  SolveResult result;
  result.error = residual();
  // A slow divergence (1.4x per iteration, as a shaft's Jacobi does with viscosity) never grows
  // 1.5x in one iteration: growth past kDiverged times the smallest error of the solve (since the
  // last halving) is caught too.
  double smallest = result.error;
  while ((result.error > target || result.iterations < min_iterations) &&
         result.iterations < max_iterations) {
    apply();
    const double previous = result.error;
    result.error = residual();
    ++result.iterations;
    if (result.error > kGrowth * previous || result.error > kDiverged * smallest) {
      damp();
      smallest = result.error;
    } else {
      smallest = std::min(smallest, result.error);
    }
  }
  result.converged = result.error <= target;
  return result;
}
}  // namespace

SolveResult DfsphStep::solve(ParticleSet& particles, std::vector<float>& kappa, std::vector<float>& wall_kappa,
                              float warm_start, double target, int min_iterations, float dt, bool divergence) {
  relaxation_ = 1.0f;
  chebyshev_iteration_ = 0;
  clearance_applies_ = !divergence && clearance_share_ > 0.0f && boundary_ != nullptr;
  if (clearance_applies_) {
    std::fill(clearance_total_.begin(), clearance_total_.end(), 0.0f);
    std::fill(clearance_k_.begin(), clearance_k_.end(), 0.0f);
  }
  // Warm start: a share of the previous step's pressure (all of the density solve's), applied.
  const float share = parameters_.warm_start ? warm_start : 0.0f;
  for (float& k : kappa) k *= share;
  for (float& k : wall_kappa) k *= share;
  if (share > 0.0f) apply_pressure(particles, kappa, wall_kappa, nullptr, nullptr, dt);
  // The density prediction rho + dt D(rho)/Dt is linear in the velocities and misses how the
  // kernel's slope changes over the step (a particle moving half a spacing is compressed more
  // than its gradient says). With FluidParameters::nonlinear_prediction the remainder, measured
  // here at the warm-started velocities and again below, is carried through the iteration.
  remainder_applies_ = !divergence && parameters_.nonlinear_prediction;
  if (remainder_applies_) measure_remainder(particles, dt);
  const auto run = [&](int min_count, int max_count) {
    return iterate(
      target, min_count, max_count,
      [&] { return compute_residual(particles, kappa, wall_kappa, dt, divergence); },
      [&] { apply_pressure(particles, k_, wall_k_, &kappa, &wall_kappa, dt); },
      [&] {
        relaxation_ *= 0.5f;
        chebyshev_iteration_ = 0;  // and plain Jacobi again until the delay has passed
        for (float& k : k_) k *= 0.5f;
        if (clearance_applies_)
          for (float& k : clearance_k_) k *= 0.5f;
        for (const std::uint32_t b : wall_active_) wall_k_[b] *= 0.5f;
      });
  };
  if (!remainder_applies_) return run(min_iterations, parameters_.max_iterations);
  // The remainder is measured at the velocities of the moment; the iteration moves them, so it is
  // measured again every kRemainderRound iterations and once the solve has converged, until a
  // converged solve needs no further iteration with a fresh one (or kRemainderChecks such checks).
  SolveResult result;
  int checks = 0;
  for (bool first = true;; first = false) {
    if (!first) {
      measure_remainder(particles, dt);
      relaxation_ = 1.0f;
    }
    const int left = parameters_.max_iterations - result.iterations;
    const SolveResult more = run(first ? min_iterations : 0, std::min(kRemainderRound, left));
    result.iterations += more.iterations;
    result.error = more.error;
    result.converged = more.converged;
    if (result.iterations >= parameters_.max_iterations) break;
    if (more.converged && (more.iterations == 0 || ++checks >= kRemainderChecks)) break;
  }
  return result;
}

void DfsphStep::measure_remainder(const ParticleSet& particles, float dt) {
  const std::size_t n = particles.size();
  for (auto* a : {&remainder_, &predicted_x_, &predicted_y_, &predicted_z_}) a->resize(n);
  const float* vx = particles.vx.data();
  const float* vy = particles.vy.data();
  const float* vz = particles.vz.data();
  float* ex = predicted_x_.data();
  float* ey = predicted_y_.data();
  float* ez = predicted_z_.data();
#pragma omp parallel for schedule(static) if (static_cast<Index>(n) > kParallelStreamingLoop)
  for (Index ii = 0; ii < static_cast<Index>(n); ++ii) {
    const std::size_t i = at(ii);
    ex[i] = particles.x[i] + dt * vx[i];
    ey[i] = particles.y[i] + dt * vy[i];
    ez[i] = particles.z[i] + dt * vz[i];
  }
  const float* qx = boundary_ != nullptr ? boundary_->x().data() : nullptr;
  const float* qy = boundary_ != nullptr ? boundary_->y().data() : nullptr;
  const float* qz = boundary_ != nullptr ? boundary_->z().data() : nullptr;
  const unsigned char* sheet = boundary_ != nullptr ? boundary_->sheet().data() : nullptr;
  const bool clearance = clearance_applies_;
  if (clearance) clearance_remainder_.resize(n);
  // V W(r) from r^2: the kernel the pair lists were built with.
  const auto cubic = [this](float r2) { return volume_ * kernels_.cubic(std::sqrt(r2)); };
#pragma omp parallel for schedule(static) if (static_cast<Index>(n) > kParallelNeighbourLoop)
  for (Index ii = 0; ii < static_cast<Index>(n); ++ii) {
    const std::size_t i = at(ii);
    const float xi = ex[i], yi = ey[i], zi = ez[i];
    float w = cubic(0.0f), s = 0.0f;
    for (std::uint32_t p = pairs_.offset[i]; p < pairs_.offset[i + 1]; ++p) {
      const std::uint32_t j = pairs_.neighbour[p];
      const float ax = xi - ex[j], ay = yi - ey[j], az = zi - ez[j];
      w += cubic(ax * ax + ay * ay + az * az);
      s += (vx[i] - vx[j]) * pairs_.grad_x[p] + (vy[i] - vy[j]) * pairs_.grad_y[p] + (vz[i] - vz[j]) * pairs_.grad_z[p];
    }
    float wall = 0.0f, lattice = 0.0f;
    for (std::uint32_t p = pairs_.wall_offset[i]; p < pairs_.wall_offset[i + 1]; ++p) {
      const std::uint32_t b = pairs_.wall_neighbour[p];
      const float ax = xi - qx[b], ay = yi - qy[b], az = zi - qz[b];
      const float w_b = pairs_.wall_scale[b] * cubic(ax * ax + ay * ay + az * az);
      wall += w_b;
      lattice += sheet[b] ? 0.0f : w_b;
      s += vx[i] * pairs_.wall_grad_x[p] + vy[i] * pairs_.wall_grad_y[p] + vz[i] * pairs_.wall_grad_z[p];
    }
    // The clearance's constraint, the wall lattice's share, likewise.
    if (clearance) {
      const float linear = pairs_.lattice_share[i] +
                           dt * (vx[i] * pairs_.lattice_gx[i] + vy[i] * pairs_.lattice_gy[i] + vz[i] * pairs_.lattice_gz[i]);
      clearance_remainder_[i] = std::max(lattice - linear, 0.0f);
    }
    // Only what the linear prediction misses of compression: where it over-predicts (a particle
    // whose predicted position passes a neighbour's kernel peak), it stays as it is.
    remainder_[i] = std::max(w + wall - (pairs_.density[i] + dt * s), 0.0f);
  }
  // The same for the wall particles' constraints: the fluid's share of a wall particle's density
  // at the fluid's predicted positions, less its share now (update_walls' density less the wall's
  // own) and the linear change.
  if (boundary_ == nullptr) return;
  wall_remainder_.resize(boundary_->size());
  const auto walls = static_cast<Index>(wall_active_.size());
#pragma omp parallel for schedule(static) if (walls > kParallelNeighbourLoop)
  for (Index a = 0; a < walls; ++a) {
    const std::uint32_t b = wall_active_[at(a)];
    float next = 0.0f, s = 0.0f;
    for (std::uint32_t p = wall_pair_start_[b]; p < wall_pair_start_[b + 1]; ++p) {
      const std::uint32_t i = wall_fluid_[p];
      const float cx = qx[b] - ex[i], cy = qy[b] - ey[i], cz = qz[b] - ez[i];
      next += cubic(cx * cx + cy * cy + cz * cz);
      s += vx[i] * wall_fluid_gx_[p] + vy[i] * wall_fluid_gy_[p] + vz[i] * wall_fluid_gz_[p];
    }
    const float now = wall_density_[b] - wall_self_density_[b];
    wall_remainder_[b] = std::max(next - now - dt * s, 0.0f);
  }
}

SolveResult DfsphStep::solve_density(ParticleSet& particles, float dt) {
  return solve(particles, particles.kappa_density, wall_kappa_density_, kDensityWarmStart,
               parameters_.max_density_error, parameters_.min_iterations, dt, false);
}

SolveResult DfsphStep::solve_divergence(ParticleSet& particles, float dt) {
  if (!parameters_.divergence_solve) return {};
  return solve(particles, particles.kappa_divergence, wall_kappa_divergence_, kDivergenceWarmStart,
               parameters_.max_divergence_error, 1, dt, true);
}

Repairs DfsphStep::advect(ParticleSet& particles, float dt) {
  const Box3f box = parameters_.domain;
  const float restitution = parameters_.restitution;
  const float keep_tangential = 1.0f - parameters_.friction;
  const Index n = static_cast<Index>(particles.size());
  std::uint64_t clamped = 0, non_finite = 0;
#pragma omp parallel for schedule(static) reduction(+ : clamped, non_finite) if (n > kParallelStreamingLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    float v[3] = {particles.vx[i], particles.vy[i], particles.vz[i]};
    // A lost velocity stops the particle rather than spreading through the solves.
    const bool lost = !(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]));
    if (lost) v[0] = v[1] = v[2] = 0.0f;
    float x[3] = {particles.x[i] + dt * v[0], particles.y[i] + dt * v[1], particles.z[i] + dt * v[2]};
    store_guarded(particles, i, x, v, box, restitution, keep_tangential, lost, non_finite, clamped);
  }
  return {0, non_finite, clamped};
}

void DfsphStep::reset() {
  error_step_limit_ = std::numeric_limits<double>::infinity();
  hydrostatic_pending_ = parameters_.hydrostatic_start && parameters_.warm_start;
  std::fill(wall_kappa_density_.begin(), wall_kappa_density_.end(), 0.0f);
  std::fill(wall_kappa_divergence_.begin(), wall_kappa_divergence_.end(), 0.0f);
  std::fill(wall_k_.begin(), wall_k_.end(), 0.0f);
}

std::size_t DfsphStep::bytes() const {
  std::size_t bytes = 0;
  for (const auto* a : {&wall_pair_start_, &wall_fluid_, &wall_cursor_, &wall_active_})
    bytes += a->capacity() * sizeof(std::uint32_t);
  for (const auto* a : {&alpha_, &k_, &wall_fluid_gx_, &wall_fluid_gy_, &wall_fluid_gz_, &wall_self_density_,
                        &wall_density_, &wall_alpha_, &wall_kappa_density_, &wall_kappa_divergence_, &wall_k_,
                        &clearance_k_, &clearance_total_, &remainder_, &wall_remainder_, &clearance_remainder_, &predicted_x_, &predicted_y_,
                        &predicted_z_})
    bytes += a->capacity() * sizeof(float);
  return bytes + pairs_.bytes() + forces_.bytes();
}

}  // namespace fluidcast::sph
