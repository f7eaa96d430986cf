#include "sph/neighbour_pairs.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sph/parallel_thresholds.hpp"

namespace fluidcast::sph {

namespace {

/// Squared distances from (xi, yi, zi) to the candidates of the grid ranges around it, compacted
/// to those inside the support (r^2 < h^2): their slots in `slot`, r^2 in `r2`; returns the count.
/// Candidates are visited in the grid's fixed range order.
template <class Grid>
std::size_t inside_candidates(const Grid& grid, const float* px, const float* py, const float* pz,
                              float xi, float yi, float zi, float h2, std::vector<float>& r2,
                              std::vector<std::uint32_t>& slot) {
  std::size_t count = 0;
  grid.for_each_candidate_range(xi, yi, zi, [&](std::uint32_t b, std::uint32_t e) {
    if (r2.size() < count + (e - b)) {
      r2.resize(2 * (count + (e - b)) + 64);
      slot.resize(r2.size());
    }
    float* out = r2.data() + count;
    std::uint32_t* index = slot.data() + count;
    std::size_t kept = 0;
    // Written unconditionally, advanced only when inside: no branch to mispredict.
    for (std::uint32_t j = b; j < e; ++j) {
      const float dx = xi - px[j], dy = yi - py[j], dz = zi - pz[j];
      const float d2 = dx * dx + dy * dy + dz * dz;
      out[kept] = d2;
      index[kept] = j;
      kept += d2 < h2 ? 1 : 0;
    }
    count += kept;
  });
  return count;
}

/// The cubic spline (times V) and its gradient factor (times V) for `count` squared distances,
/// without branches so that the loop vectorises; r = 0 gets a zero gradient factor.
void cubic_kernels(const float* r2, std::size_t count, float inv_h, float w_norm, float g_norm,
                   float* w, float* f) {
  const float inv_h2 = inv_h * inv_h;
  for (std::size_t c = 0; c < count; ++c) {
    const float r = std::sqrt(r2[c]);
    const float q = r * inv_h;
    const float d = 1.0f - q;
    const float inner_w = 6.0f * q * q * (q - 1.0f) + 1.0f;
    const float outer_w = 2.0f * d * d * d;
    const float inner_f = (3.0f * q - 2.0f) * inv_h2;
    const float outer_f = r > 0.0f ? -d * d * inv_h / r : 0.0f;
    const bool inner = q <= 0.5f;
    w[c] = w_norm * (inner ? inner_w : outer_w);
    f[c] = g_norm * (inner ? inner_f : outer_f);
  }
}

/// Copies the first `count` entries of `from` to `to` from index `at` on.
template <class T>
void copy_at(std::vector<T>& to, std::size_t at, const std::vector<T>& from, std::size_t count) {
  if (count > 0) std::memcpy(to.data() + at, from.data(), count * sizeof(T));
}

/// Makes room for `needed` entries in each per-pair array (doubling, so appends stay amortised).
template <class First, class... Rest>
void grow(std::size_t needed, First& first, Rest&... rest) {
  if (first.size() >= needed) return;
  const std::size_t capacity = 2 * needed + 1024;
  first.resize(capacity);
  (rest.resize(capacity), ...);
}

}  // namespace

NeighbourPairs::NeighbourPairs(float support_radius, float volume, float mass, const BoundaryParticles* boundary)
    : kernels_(support_radius), volume_(volume), boundary_(boundary) {
  if (boundary_ == nullptr) return;
  wall_scale.resize(boundary_->size());
  for (std::size_t b = 0; b < boundary_->size(); ++b) wall_scale[b] = boundary_->psis()[b] / mass;
}

void NeighbourPairs::build(const ParticleSet& particles, const NeighbourGrid& grid, bool lattice_sums) {
  const std::size_t n = particles.size();
  const float h2 = kernels_.support_radius_squared();
  const float inv_h = 1.0f / kernels_.support_radius();
  const float w_norm = kernels_.cubic_norm() * volume_;
  const float g_norm = kernels_.cubic_gradient_norm() * volume_;
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  for (auto* a : {&density, &grad_sum_x, &grad_sum_y, &grad_sum_z, &grad_square_sum, &lattice_share, &lattice_gx,
                  &lattice_gy, &lattice_gz})
    a->resize(n);
  neighbour_count.resize(n);
  offset.resize(n + 1);
  wall_offset.resize(n + 1);
  const bool parallel = static_cast<std::int64_t>(n) > kParallelNeighbourLoop;
  thread_lists_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));

#pragma omp parallel if (parallel)
  {
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t begin = n * t / team, end = n * (t + 1) / team;
    ThreadLists& lists = thread_lists_[t];
    std::size_t length = 0, wall_length = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const float xi = px[i], yi = py[i], zi = pz[i];
      const std::size_t inside = inside_candidates(grid, px, py, pz, xi, yi, zi, h2, lists.r2, lists.candidate);
      if (lists.w.size() < inside) {
        lists.w.resize(2 * inside);
        lists.f.resize(2 * inside);
      }
      cubic_kernels(lists.r2.data(), inside, inv_h, w_norm, g_norm, lists.w.data(), lists.f.data());
      grow(length + inside, lists.neighbour, lists.gx, lists.gy, lists.gz);
      float w_sum = 0.0f, sx = 0.0f, sy = 0.0f, sz = 0.0f, s2 = 0.0f;
      std::uint32_t* out_j = lists.neighbour.data() + length;
      float* out_x = lists.gx.data() + length;
      float* out_y = lists.gy.data() + length;
      float* out_z = lists.gz.data() + length;
      std::uint32_t count = 0;
      for (std::size_t c = 0; c < inside; ++c) {
        w_sum += lists.w[c];
        const std::uint32_t j = lists.candidate[c];
        const float f = lists.f[c];
        const float gx = f * (xi - px[j]), gy = f * (yi - py[j]), gz = f * (zi - pz[j]);
        out_j[count] = j;
        out_x[count] = gx;
        out_y[count] = gy;
        out_z[count] = gz;
        // Itself (and a particle at the same point) carries no gradient and is not a neighbour.
        const bool is_neighbour = j != i && lists.r2[c] > 0.0f;
        count += is_neighbour ? 1 : 0;
        sx += gx;
        sy += gy;
        sz += gz;
        s2 += gx * gx + gy * gy + gz * gz;
      }
      length += count;
      float bw = 0.0f, share = 0.0f, lx = 0.0f, ly = 0.0f, lz = 0.0f;
      std::uint32_t near = 0;
      if (boundary_ != nullptr) {
        const float* scale = wall_scale.data();
        const unsigned char* sheet = boundary_->sheet().data();
        const float* qx = boundary_->x().data();
        const float* qy = boundary_->y().data();
        const float* qz = boundary_->z().data();
        near = static_cast<std::uint32_t>(inside_candidates(boundary_->grid(), qx, qy, qz, xi, yi, zi, h2,
                                                            lists.r2, lists.candidate));
        if (lists.w.size() < near) {
          lists.w.resize(2 * near);
          lists.f.resize(2 * near);
        }
        cubic_kernels(lists.r2.data(), near, inv_h, w_norm, g_norm, lists.w.data(), lists.f.data());
        grow(wall_length + near, lists.wall, lists.wall_gx, lists.wall_gy, lists.wall_gz, lists.wall_w);
        for (std::size_t c = 0; c < near; ++c) {
          const std::uint32_t b = lists.candidate[c];
          // psi_b / m: the boundary particle's share of density and pressure force, as seen by i.
          const float volume = scale[b];
          const float f = volume * lists.f[c];
          const float gx = f * (xi - qx[b]), gy = f * (yi - qy[b]), gz = f * (zi - qz[b]);
          const float w = volume * lists.w[c];
          bw += w;
          if (lattice_sums && !sheet[b]) {
            share += w;
            lx += gx;
            ly += gy;
            lz += gz;
          }
          lists.wall[wall_length + c] = b;
          lists.wall_gx[wall_length + c] = gx;
          lists.wall_gy[wall_length + c] = gy;
          lists.wall_gz[wall_length + c] = gz;
          lists.wall_w[wall_length + c] = w;
          sx += gx;
          sy += gy;
          sz += gz;
        }
        wall_length += near;
      }
      density[i] = w_sum + bw;
      lattice_share[i] = share;
      lattice_gx[i] = lx;
      lattice_gy[i] = ly;
      lattice_gz[i] = lz;
      neighbour_count[i] = count + near;
      grad_sum_x[i] = sx;
      grad_sum_y[i] = sy;
      grad_sum_z[i] = sz;
      grad_square_sum[i] = s2;
      offset[i + 1] = count;
      wall_offset[i + 1] = near;
    }
#pragma omp barrier
#pragma omp single
    {
      offset[0] = 0;
      wall_offset[0] = 0;
      for (std::size_t i = 0; i < n; ++i) {
        offset[i + 1] += offset[i];
        wall_offset[i + 1] += wall_offset[i];
      }
      for (auto* a : {&grad_x, &grad_y, &grad_z}) a->resize(offset[n]);
      neighbour.resize(offset[n]);
      for (auto* a : {&wall_grad_x, &wall_grad_y, &wall_grad_z, &wall_w}) a->resize(wall_offset[n]);
      wall_neighbour.resize(wall_offset[n]);
    }
    const std::size_t first = offset[begin], wall_first = wall_offset[begin];
    copy_at(neighbour, first, lists.neighbour, length);
    copy_at(grad_x, first, lists.gx, length);
    copy_at(grad_y, first, lists.gy, length);
    copy_at(grad_z, first, lists.gz, length);
    copy_at(wall_neighbour, wall_first, lists.wall, wall_length);
    copy_at(wall_grad_x, wall_first, lists.wall_gx, wall_length);
    copy_at(wall_grad_y, wall_first, lists.wall_gy, wall_length);
    copy_at(wall_grad_z, wall_first, lists.wall_gz, wall_length);
    copy_at(wall_w, wall_first, lists.wall_w, wall_length);
  }
}

forces::PairView NeighbourPairs::view() const {
  forces::PairView view;
  view.count = density.size();
  view.offset = offset.data();
  view.neighbour = neighbour.data();
  view.grad_x = grad_x.data();
  view.grad_y = grad_y.data();
  view.grad_z = grad_z.data();
  view.density = density.data();
  if (boundary_ != nullptr) {
    view.boundary = boundary_;
    view.wall_offset = wall_offset.data();
    view.wall_neighbour = wall_neighbour.data();
  }
  return view;
}

std::size_t NeighbourPairs::bytes() const {
  std::size_t bytes = 0;
  for (const auto* a : {&offset, &neighbour, &neighbour_count, &wall_offset, &wall_neighbour})
    bytes += a->capacity() * sizeof(std::uint32_t);
  for (const auto* a : {&grad_x, &grad_y, &grad_z, &density, &grad_sum_x, &grad_sum_y, &grad_sum_z, &grad_square_sum,
                        &wall_grad_x, &wall_grad_y, &wall_grad_z, &wall_w, &lattice_share, &lattice_gx, &lattice_gy,
                        &lattice_gz, &wall_scale})
    bytes += a->capacity() * sizeof(float);
  for (const auto& lists : thread_lists_) {
    for (const auto* a : {&lists.neighbour, &lists.wall, &lists.candidate}) bytes += a->capacity() * sizeof(std::uint32_t);
    for (const auto* a : {&lists.gx, &lists.gy, &lists.gz, &lists.wall_gx, &lists.wall_gy, &lists.wall_gz,
                          &lists.wall_w, &lists.r2, &lists.w, &lists.f})
      bytes += a->capacity() * sizeof(float);
  }
  return bytes;
}

}  // namespace fluidcast::sph
