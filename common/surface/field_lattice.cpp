#include "surface/field_lattice.hpp"

#include <algorithm>
#include <cmath>

namespace fluidcast::surface {

FieldLattice::FieldLattice(std::array<float, 3> origin, float spacing, std::array<int, 3> points)
    : origin_(origin), spacing_(spacing), points_(points),
      values_(static_cast<std::size_t>(points[0]) * static_cast<std::size_t>(points[1]) *
                  static_cast<std::size_t>(points[2]),
              0.0f) {}

void FieldLattice::reset(const LatticeGeometry& geometry) {
  if (geometry.empty()) {  // an empty lattice, but the storage stays for the next frame
    origin_ = {0, 0, 0};
    spacing_ = 1.0f;
    points_ = {0, 0, 0};
    values_.clear();
    return;
  }
  origin_ = geometry.origin;
  spacing_ = geometry.spacing;
  points_ = geometry.points;
  const std::size_t plane = static_cast<std::size_t>(points_[0]) * static_cast<std::size_t>(points_[1]);
  values_.resize(plane * static_cast<std::size_t>(points_[2]));
  // Zeroed by the threads that will splat the planes (8 MB at 128^3: 1.4 ms on one core).
  float* const v = values_.data();
#pragma omp parallel for schedule(static)
  for (int k = 0; k < points_[2]; ++k) std::fill_n(v + static_cast<std::size_t>(k) * plane, plane, 0.0f);
}

FieldLattice FieldLattice::covering(std::span<const Metaball> balls, const FieldFunction& field,
                                    const Aabb& domain, int cells_per_axis) {
  const LatticeGeometry g = covering_geometry(balls, field, domain, cells_per_axis);
  if (g.empty()) return {};
  return FieldLattice(g.origin, g.spacing, g.points);
}

LatticeGeometry FieldLattice::covering_geometry(std::span<const Metaball> balls, const FieldFunction& field,
                                                const Aabb& domain, int cells_per_axis) {
  if (balls.empty() || cells_per_axis < 1) return {};
  float longest = 0;
  for (int a = 0; a < 3; ++a) longest = std::max(longest, domain.max[static_cast<std::size_t>(a)] - domain.min[static_cast<std::size_t>(a)]);
  const float h = longest / static_cast<float>(cells_per_axis);
  std::array<float, 3> lo{domain.max}, hi{domain.min};
  for (const Metaball& b : balls) {
    const float r = field.support_radius(b.radius);
    const std::array<float, 3> c{b.x, b.y, b.z};
    for (std::size_t a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c[a] - r);
      hi[a] = std::max(hi[a], c[a] + r);
    }
  }
  std::array<float, 3> origin{};
  std::array<int, 3> points{};
  for (std::size_t a = 0; a < 3; ++a) {
    const int domain_cells = std::max(1, static_cast<int>(std::ceil((domain.max[a] - domain.min[a]) / h - 1e-4f)));
    int i0 = static_cast<int>(std::floor((lo[a] - domain.min[a]) / h)) - 1;
    int i1 = static_cast<int>(std::ceil((hi[a] - domain.min[a]) / h)) + 1;
    i0 = std::clamp(i0, 0, domain_cells);
    i1 = std::clamp(i1, 0, domain_cells);
    if (i1 - i0 < 1) {  // every ball outside the domain along this axis
      return {};
    }
    origin[a] = domain.min[a] + static_cast<float>(i0) * h;
    points[a] = i1 - i0 + 1;
  }
  return LatticeGeometry{origin, h, points};
}

namespace {

template <FieldKind Kind>
void splat_plane(FieldLattice& lattice, std::span<const Metaball> balls,
                 const std::vector<std::uint32_t>& plane_balls, const FieldFunction& field, int k) {
  const auto pts = lattice.points();
  const float h = lattice.spacing();
  const auto org = lattice.origin();
  const float z = org[2] + static_cast<float>(k) * h;
  std::span<float> values = lattice.values();
  for (std::uint32_t bi : plane_balls) {
    const Metaball& b = balls[bi];
    const float r = field.support_radius(b.radius);
    const float r2 = r * r;
    const float dz = z - b.z;
    if (dz * dz >= r2) continue;
    const int j0 = std::max(0, static_cast<int>(std::ceil((b.y - r - org[1]) / h)));
    const int j1 = std::min(pts[1] - 1, static_cast<int>(std::floor((b.y + r - org[1]) / h)));
    const int i0 = std::max(0, static_cast<int>(std::ceil((b.x - r - org[0]) / h)));
    const int i1 = std::min(pts[0] - 1, static_cast<int>(std::floor((b.x + r - org[0]) / h)));
    for (int j = j0; j <= j1; ++j) {
      const float dy = org[1] + static_cast<float>(j) * h - b.y;
      const float dyz2 = dy * dy + dz * dz;
      if (dyz2 >= r2) continue;
      float* row = values.data() + lattice.index(0, j, k);
      for (int i = i0; i <= i1; ++i) {
        const float dx = org[0] + static_cast<float>(i) * h - b.x;
        const float d2 = dx * dx + dyz2;
        if constexpr (Kind == FieldKind::compact) {
          const float q = 1.0f - d2 / r2;
          row[i] += d2 < r2 ? q * q : 0.0f;
        } else {
          row[i] += field.value(d2, b.radius);
        }
      }
    }
  }
}

}  // namespace

void FieldLattice::sample(std::span<const Metaball> balls, const FieldFunction& field,
                          bool close_boundary) {
  if (values_.empty()) return;
  const int nz = points_[2];
  // Bucket the balls by the z planes their support reaches, so each plane is one thread's.
  std::vector<std::vector<std::uint32_t>> plane_balls(static_cast<std::size_t>(nz));
  for (std::size_t bi = 0; bi < balls.size(); ++bi) {
    const float r = field.support_radius(balls[bi].radius);
    const int k0 = std::max(0, static_cast<int>(std::ceil((balls[bi].z - r - origin_[2]) / spacing_)));
    const int k1 = std::min(nz - 1, static_cast<int>(std::floor((balls[bi].z + r - origin_[2]) / spacing_)));
    for (int k = k0; k <= k1; ++k) plane_balls[static_cast<std::size_t>(k)].push_back(static_cast<std::uint32_t>(bi));
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < nz; ++k) {
    const auto& list = plane_balls[static_cast<std::size_t>(k)];
    switch (field.kind) {
      case FieldKind::compact: splat_plane<FieldKind::compact>(*this, balls, list, field, k); break;
      case FieldKind::inverse_square: splat_plane<FieldKind::inverse_square>(*this, balls, list, field, k); break;
      case FieldKind::inverse_linear: splat_plane<FieldKind::inverse_linear>(*this, balls, list, field, k); break;
    }
    if (close_boundary) close_plane(k);
  }
}

void FieldLattice::close_plane(int k) {
  const auto nx = static_cast<std::size_t>(points_[0]), ny = static_cast<std::size_t>(points_[1]);
  float* const plane = values_.data() + nx * ny * static_cast<std::size_t>(k);
  if (k == 0 || k == points_[2] - 1) {  // a face of the lattice: all of it
    std::fill_n(plane, nx * ny, 0.0f);
    return;
  }
  std::fill_n(plane, nx, 0.0f);                  // row j = 0
  std::fill_n(plane + nx * (ny - 1), nx, 0.0f);  // row j = ny - 1
  for (std::size_t j = 1; j + 1 < ny; ++j) {
    plane[nx * j] = 0.0f;           // i = 0
    plane[nx * j + nx - 1] = 0.0f;  // i = nx - 1
  }
}

std::array<float, 3> FieldLattice::gradient(int i, int j, int k) const {
  const std::array<int, 3> p{i, j, k};
  std::array<float, 3> g{};
  for (std::size_t a = 0; a < 3; ++a) {
    std::array<int, 3> lo = p, hi = p;
    lo[a] = std::max(0, p[a] - 1);
    hi[a] = std::min(points_[a] - 1, p[a] + 1);
    const int steps = hi[a] - lo[a];
    g[a] = steps == 0 ? 0.0f
                      : (at(hi[0], hi[1], hi[2]) - at(lo[0], lo[1], lo[2])) /
                            (static_cast<float>(steps) * spacing_);
  }
  return g;
}

}  // namespace fluidcast::surface
