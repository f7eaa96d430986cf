#include "sph/wcsph_step.hpp"

#include "sph/bouncing_box.hpp"
#include "sph/parallel_thresholds.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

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

namespace {

/// Accumulators with a fixed lane for every neighbour position (k mod kLanes), summed in a fixed
/// order at the end: the compiler may vectorise the lanes, and the result depends only on the
/// neighbour order, never on addresses, alignment or the thread count.
constexpr std::size_t kLanes = 8;

/// The lane loops below vectorise 8 wide with AVX2 and 4 wide with the baseline SSE; a clone per
/// instruction set, picked at load time, runs the same per-lane arithmetic (no FMA contraction:
/// "avx2" does not enable FMA), so results are bit-identical on every x86-64 machine. The ASan
/// build keeps the clones (sph/simd_clones.hpp); tests/sph/test_simd_dispatch.cpp asserts which ran.
#include "sph/simd_clones.hpp"  // FLUIDCAST_SIMD_CLONES (macros only)

/// Per-thread scratch: candidate distances and compacted neighbour indices.
struct NeighbourScratch {
  std::vector<float> r2;
  std::vector<std::uint32_t> index;
};

/// Squared distances from (xi, yi, zi) to every candidate in the grid ranges around it, padded
/// to a multiple of kLanes with `pad`; returns the count before padding.
template <class Grid>
std::size_t candidate_distances(const Grid& grid, const float* px, const float* py,
                                const float* pz, float xi, float yi, float zi, float pad,
                                NeighbourScratch& scratch) {
  std::size_t count = 0;
  grid.for_each_candidate_range(xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
    const std::size_t needed = count + (end - begin) + kLanes;
    if (scratch.r2.size() < needed) {
      scratch.r2.resize(2 * needed);
      scratch.index.resize(2 * needed);
    }
    float* out = scratch.r2.data() + count;
    const std::uint32_t length = end - begin;
    for (std::uint32_t k = 0; k < length; ++k) {
      const float dx = xi - px[begin + k], dy = yi - py[begin + k], dz = zi - pz[begin + k];
      out[k] = dx * dx + dy * dy + dz * dz;
    }
    count += length;
  });
  if (scratch.r2.size() < count + kLanes) scratch.r2.resize(count + kLanes);
  for (std::size_t k = count; k % kLanes != 0; ++k) scratch.r2[k] = pad;
  return count;
}

/// sum over candidates of (h^2 - r^2)^3 for r^2 < h^2 (the poly6 sum without its constant).
FLUIDCAST_SIMD_CLONES float poly6_sum(const float* r2, std::size_t count, float h2) {
  float lanes[kLanes] = {};
  const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
  for (std::size_t k = 0; k < padded; k += kLanes) {
    for (std::size_t l = 0; l < kLanes; ++l) {
      const float d = r2[k + l] < h2 ? h2 - r2[k + l] : 0.0f;
      lanes[l] += d * d * d;
    }
  }
  float sum = 0.0f;
  for (const float lane : lanes) sum += lane;
  return sum;
}

constexpr std::size_t kMaskBits = 64;

std::size_t mask_words(std::size_t candidates) { return (candidates + kMaskBits - 1) / kMaskBits; }

/// Bit k of the words = candidate k is a neighbour (0 < r^2 < h^2). `r2` is padded up to the
/// next multiple of kMaskBits with a value that is not inside.
void neighbour_mask(const float* r2, std::size_t count, float h2, std::uint64_t* words) {
  const std::size_t n = mask_words(count);
#if defined(__SSE2__)
  // Four compares and one movemask per four candidates (the portable loop below is not
  // vectorised by GCC and costs as much as the distances themselves).
  const __m128 limit = _mm_set1_ps(h2);
  const __m128 zero = _mm_setzero_ps();
  for (std::size_t w = 0; w < n; ++w) {
    const float* chunk = r2 + w * kMaskBits;
    std::uint64_t bits = 0;
    for (std::size_t b = 0; b < kMaskBits; b += 4) {
      const __m128 v = _mm_loadu_ps(chunk + b);
      const __m128 inside = _mm_and_ps(_mm_cmplt_ps(v, limit), _mm_cmpgt_ps(v, zero));
      bits |= static_cast<std::uint64_t>(_mm_movemask_ps(inside)) << b;
    }
    words[w] = bits;
  }
#else
  for (std::size_t w = 0; w < n; ++w) {
    const float* chunk = r2 + w * kMaskBits;
    std::uint64_t bits = 0;
    for (std::size_t b = 0; b < kMaskBits; ++b)
      bits |= static_cast<std::uint64_t>(chunk[b] < h2 && chunk[b] > 0.0f) << b;
    words[w] = bits;
  }
#endif
}

/// The sorted slots of particle i's neighbours, ascending in candidate order (the order the
/// density pass saw them), from its mask words; returns their count. `out` has room for every
/// candidate plus kLanes.
template <class Grid>
std::size_t neighbours_from_mask(const Grid& grid, float xi, float yi, float zi,
                                 const std::uint64_t* words, std::uint32_t* out) {
  std::uint32_t range_begin[9];
  std::uint32_t range_first[10];  // candidate index of each range's first slot
  std::size_t ranges = 0;
  std::uint32_t total = 0;
  grid.for_each_candidate_range(xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
    range_begin[ranges] = begin;
    range_first[ranges] = total;
    total += end - begin;
    ++ranges;
  });
  range_first[ranges] = total;
  std::size_t count = 0;
  std::size_t r = 0;
  const std::size_t n = mask_words(total);
  for (std::size_t w = 0; w < n; ++w) {
    for (std::uint64_t bits = words[w]; bits != 0; bits &= bits - 1) {
      const auto k = static_cast<std::uint32_t>(w * kMaskBits) + static_cast<std::uint32_t>(std::countr_zero(bits));
      while (k >= range_first[r + 1]) ++r;
      out[count++] = range_begin[r] + (k - range_first[r]);
    }
  }
  return count;
}

}  // namespace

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
  particles.pressure_term.resize(particles.size());
  // Where each particle's neighbour mask goes: a prefix sum of its mask words.
  auto& offsets = particles.neighbour_word_offset;
  offsets.resize(particles.size() + 1);
#pragma omp parallel for schedule(static) if(n > kParallelNeighbourLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    std::uint32_t candidates = 0;
    grid.for_each_candidate_range(px[i], py[i], pz[i],
                                  [&](std::uint32_t begin, std::uint32_t end) { candidates += end - begin; });
    offsets[i + 1] = static_cast<std::uint32_t>(mask_words(candidates));
  }
  offsets[0] = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) offsets[i + 1] += offsets[i];
  particles.neighbour_words.resize(offsets.back());
  std::uint64_t* words = particles.neighbour_words.data();
#pragma omp parallel if(n > kParallelNeighbourLoop)
  {
    NeighbourScratch scratch;
#pragma omp for schedule(static)
    for (Index ii = 0; ii < n; ++ii) {
      const std::size_t i = at(ii);
      const float xi = px[i], yi = py[i], zi = pz[i];
      std::size_t count = candidate_distances(grid, px, py, pz, xi, yi, zi, h2, scratch);
      float density = fluid_factor * poly6_sum(scratch.r2.data(), count, h2);
      const std::size_t masked = mask_words(count) * kMaskBits;
      if (scratch.r2.size() < masked) scratch.r2.resize(masked);
      std::fill(scratch.r2.begin() + static_cast<std::ptrdiff_t>(count),
                scratch.r2.begin() + static_cast<std::ptrdiff_t>(masked), h2);
      neighbour_mask(scratch.r2.data(), count, h2, words + offsets[i]);
      if (boundary_ != nullptr && boundary_->sheet_size() == 0) {
        count = candidate_distances(boundary_->grid(), boundary_->x().data(), boundary_->y().data(),
                                    boundary_->z().data(), xi, yi, zi, h2, scratch);
        density += boundary_factor * poly6_sum(scratch.r2.data(), count, h2);
      } else if (boundary_ != nullptr) {
        // Obstacle sheets carry their own psi_b: the weighted sum, candidate by candidate.
        const float* bx = boundary_->x().data();
        const float* by = boundary_->y().data();
        const float* bz = boundary_->z().data();
        const float* psi = boundary_->psis().data();
        float sum = 0.0f;
        boundary_->grid().for_each_candidate_range(xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
          for (std::uint32_t b = begin; b < end; ++b) {
            const float dx = xi - bx[b], dy = yi - by[b], dz = zi - bz[b];
            const float d = h2 - (dx * dx + dy * dy + dz * dz);
            if (d > 0.0f) sum += psi[b] * d * d * d;
          }
        });
        density += kernels_.poly6_norm() * sum;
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
      pressure = pressure > 0.0f ? pressure : 0.0f;
      particles.pressure[i] = pressure;
      particles.pressure_term[i] = density > 0.0f ? pressure / (density * density) : 0.0f;
    }
  }
}

namespace {

/// Everything the fluid-fluid force loop reads, gathered once per call.
struct ForceInputs {
  const float *px, *py, *pz, *vx, *vy, *vz, *rho, *pressure_term;
  float h, h2, gradient_norm, mass, eta2, viscosity_coefficient, laminar_coefficient, xsph_factor;
};

struct ForceSums {
  float ax = 0, ay = 0, az = 0, cx = 0, cy = 0, cz = 0;
};

/// Pressure, viscosity and XSPH sums over the compacted neighbours of particle i (padded with i
/// itself, which contributes nothing since r = 0).
template <bool kViscous, bool kXsph>
FLUIDCAST_SIMD_CLONES ForceSums fluid_forces(const ForceInputs& in, std::size_t i, const std::uint32_t* neighbours,
                       std::size_t count) {
  float ax[kLanes] = {}, ay[kLanes] = {}, az[kLanes] = {};
  float cx[kLanes] = {}, cy[kLanes] = {}, cz[kLanes] = {};
  const float xi = in.px[i], yi = in.py[i], zi = in.pz[i];
  const float vxi = in.vx[i], vyi = in.vy[i], vzi = in.vz[i];
  const float rhoi = in.rho[i];
  const float pti = in.pressure_term[i];
  const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
  for (std::size_t k = 0; k < padded; k += kLanes) {
    for (std::size_t l = 0; l < kLanes; ++l) {
      const std::uint32_t j = neighbours[k + l];
      const float dx = xi - in.px[j], dy = yi - in.py[j], dz = zi - in.pz[j];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const bool inside = r2 > 0.0f && r2 < in.h2;
      const float r = std::sqrt(r2);
      const float q = inside ? in.h - r : 0.0f;
      const float inv_r = inside ? 1.0f / r : 0.0f;
      float s = pti + in.pressure_term[j];
      const float dvx = vxi - in.vx[j], dvy = vyi - in.vy[j], dvz = vzi - in.vz[j];
      const float rho_sum = rhoi + in.rho[j];
      if constexpr (kViscous) {
        const float v_dot_x = dvx * dx + dvy * dy + dvz * dz;
        const float approaching = v_dot_x < 0.0f ? v_dot_x : 0.0f;
        // Monaghan: Pi_ij = -alpha c h (v_ij . x_ij) / ((r^2 + eta^2) (rho_i + rho_j) / 2), on
        // approaching pairs; the fluid's own viscosity nu in Morris et al. 1997's form, which is
        // the same pair term with 2 (d + 2) nu = 10 nu in place of alpha c h, on every pair.
        s -= (in.viscosity_coefficient * approaching + in.laminar_coefficient * v_dot_x) * 2.0f /
             ((r2 + in.eta2) * rho_sum);
      }
      const float f = in.mass * s * in.gradient_norm * q * q * inv_r;
      ax[l] -= f * dx;
      ay[l] -= f * dy;
      az[l] -= f * dz;
      if constexpr (kXsph) {
        const float d = inside ? in.h2 - r2 : 0.0f;
        const float w = in.xsph_factor * d * d * d * 2.0f / rho_sum;
        cx[l] -= w * dvx;
        cy[l] -= w * dvy;
        cz[l] -= w * dvz;
      }
    }
  }
  ForceSums sums;
  for (std::size_t l = 0; l < kLanes; ++l) {
    sums.ax += ax[l];
    sums.ay += ay[l];
    sums.az += az[l];
    sums.cx += cx[l];
    sums.cy += cy[l];
    sums.cz += cz[l];
  }
  return sums;
}

}  // namespace

void WcsphStep::compute_forces(ParticleSet& particles, const NeighbourGrid& grid) const {
  const float h = kernels_.support_radius();
  const float h2 = kernels_.support_radius_squared();
  const float gradient_norm = kernels_.spiky_gradient_norm() * parameters_.pressure_gradient_correction;
  const float mass = parameters_.particle_mass;
  const float smoothing = parameters_.smoothing_length;
  const float eta2 = 0.01f * smoothing * smoothing;
  const float viscosity_coefficient = parameters_.viscosity_alpha * parameters_.speed_of_sound * smoothing;
  const float laminar_coefficient = 10.0f * parameters_.kinematic_viscosity;
  const bool viscous = viscosity_coefficient > 0.0f || laminar_coefficient > 0.0f;
  const bool xsph = parameters_.xsph_epsilon > 0.0f;
  const ForceInputs in{particles.x.data(),  particles.y.data(),  particles.z.data(),
                       particles.vx.data(), particles.vy.data(), particles.vz.data(),
                       particles.density.data(), particles.pressure_term.data(),
                       h, h2, gradient_norm, mass, eta2, viscosity_coefficient, laminar_coefficient,
                       parameters_.xsph_epsilon * mass * kernels_.poly6_norm()};
  const auto sums_for = viscous ? (xsph ? &fluid_forces<true, true> : &fluid_forces<true, false>)
                                : (xsph ? &fluid_forces<false, true> : &fluid_forces<false, false>);
  const Vec3f g = parameters_.gravity;
  const Index n = static_cast<Index>(particles.size());
  const std::uint32_t* words_begin = particles.neighbour_word_offset.data();
  const std::uint64_t* words = particles.neighbour_words.data();
#pragma omp parallel if(n > kParallelNeighbourLoop)
  {
    NeighbourScratch scratch;
#pragma omp for schedule(static)
    for (Index ii = 0; ii < n; ++ii) {
      const std::size_t i = at(ii);
      const float xi = in.px[i], yi = in.py[i], zi = in.pz[i];
      // The neighbours inside the support, in the density pass's candidate order, from its masks.
      const std::size_t capacity = (words_begin[i + 1] - words_begin[i]) * kMaskBits + kLanes;
      if (scratch.index.size() < capacity) scratch.index.resize(2 * capacity);
      const std::size_t count =
          neighbours_from_mask(grid, xi, yi, zi, words + words_begin[i], scratch.index.data());
      for (std::size_t k = count; k % kLanes != 0; ++k) scratch.index[k] = static_cast<std::uint32_t>(i);
      const ForceSums sums = sums_for(in, i, scratch.index.data(), count);
      float ax = sums.ax, ay = sums.ay, az = sums.az;
      if (boundary_ != nullptr) {
        const float* bx = boundary_->x().data();
        const float* by = boundary_->y().data();
        const float* bz = boundary_->z().data();
        const float* psi = boundary_->psis().data();
        const float vxi = in.vx[i], vyi = in.vy[i], vzi = in.vz[i];
        const float rhoi = in.rho[i];
        const float s_pressure = 2.0f * in.pressure_term[i];
        const float inv_rhoi = rhoi > 0.0f ? 1.0f / rhoi : 0.0f;
        boundary_->grid().for_each_candidate_range(
            xi, yi, zi, [&](std::uint32_t begin, std::uint32_t end) {
              for (std::uint32_t j = begin; j < end; ++j) {
                const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
                const float r2 = dx * dx + dy * dy + dz * dz;
                if (!(r2 < h2) || !(r2 > 0.0f)) continue;
                const float r = std::sqrt(r2);
                // Wall pressure extrapolated hydrostatically from the fluid particle (Adami, Hu &
                // Adams 2012), p_b = max(0, p_i + rho_i g . (x_b - x_i)), instead of Akinci's mirror
                // p_b = p_i, which leaves wall-adjacent particles short of support and stirs a
                // resting column; s = (p_i + p_b) / rho_i^2.
                const float hydrostatic = -(g.x * dx + g.y * dy + g.z * dz) * inv_rhoi;
                float s = s_pressure + std::max(hydrostatic, -in.pressure_term[i]);
                if (viscous) {
                  // The wall is at rest: v_ib = v_i; its density is taken as the fluid's.
                  const float v_dot_x = vxi * dx + vyi * dy + vzi * dz;
                  if (v_dot_x < 0.0f) s -= viscosity_coefficient * v_dot_x / ((r2 + eta2) * rhoi);
                }
                const float q = h - r;
                const float f = psi[j] * s * gradient_norm * q * q / r;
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
        particles.xsph_x[i] = sums.cx;
        particles.xsph_y[i] = sums.cy;
        particles.xsph_z[i] = sums.cz;
      }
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

double WcsphStep::time_step(const MotionExtremes& e) const {
  const double length = parameters_.smoothing_length;
  const double c = parameters_.speed_of_sound;
  const double cfl = parameters_.cfl_number;
  double dt = std::min<double>(parameters_.max_time_step, cfl * length / (c + e.max_speed));
  if (e.max_acceleration > 0.0f)
    dt = std::min(dt, parameters_.force_factor * std::sqrt(length / e.max_acceleration));
  const double floor = cfl * length / (c + parameters_.speed_limit);
  dt = std::max(dt, std::min<double>(floor, parameters_.max_time_step));
  if (!(dt > 0.0) || !std::isfinite(dt)) dt = std::min<double>(floor, parameters_.max_time_step);
  // The laminar viscosity's own limit, dt <= 0.125 h^2 / nu (Morris et al. 1997).
  if (parameters_.kinematic_viscosity > 0.0f)
    dt = std::min(dt, 0.125 * length * length / parameters_.kinematic_viscosity);
  return dt;
}

Repairs WcsphStep::integrate(ParticleSet& particles, float dt) const {
  const bool xsph = parameters_.xsph_epsilon > 0.0f;
  const float limit = parameters_.speed_limit;
  const float limit2 = limit * limit;
  const float restitution = parameters_.restitution;
  const float keep_tangential = 1.0f - parameters_.friction;
  const Box3f box = parameters_.domain;
  const Index n = static_cast<Index>(particles.size());
  std::uint64_t limited = 0, non_finite = 0, clamped = 0;
#pragma omp parallel for schedule(static) reduction(+ : limited, non_finite, clamped) if(n > kParallelStreamingLoop)
  for (Index ii = 0; ii < n; ++ii) {
    const std::size_t i = at(ii);
    float v[3] = {particles.vx[i] + dt * particles.ax[i], particles.vy[i] + dt * particles.ay[i],
                  particles.vz[i] + dt * particles.az[i]};
    const float v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    bool lost = false;
    if (!(v2 <= limit2)) {
      // Also catches NaN: a particle that lost its velocity is stopped rather than spread.
      lost = !std::isfinite(v2);
      const float scale = v2 > 0.0f && !lost ? limit / std::sqrt(v2) : 0.0f;
      for (float& c : v) c *= scale;
      if (!lost) ++limited;
    }
    float x[3] = {particles.x[i] + dt * (v[0] + (xsph ? particles.xsph_x[i] : 0.0f)),
                  particles.y[i] + dt * (v[1] + (xsph ? particles.xsph_y[i] : 0.0f)),
                  particles.z[i] + dt * (v[2] + (xsph ? particles.xsph_z[i] : 0.0f))};
    store_guarded(particles, i, x, v, box, restitution, keep_tangential, lost, non_finite, clamped);
  }
  return {limited, non_finite, clamped};
}

}  // namespace fluidcast::sph
