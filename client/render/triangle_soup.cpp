#include "render/triangle_soup.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <utility>
#include <cmath>

#include <omp.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {

namespace {

// n / d and n % d for one d and many n < 2^32, by multiplication: m = ceil(2^32 / d) gives a
// quotient estimate that is exact or one too big (the error n (m d - 2^32) / (d 2^32) < 1), and
// the remainder's sign tells which. A hardware division costs ~25-90 cycles; this costs ~6.
struct Divider {
  std::uint64_t d;
  std::uint64_t m;
  explicit Divider(std::uint32_t divisor) : d(divisor), m(((std::uint64_t{1} << 32) + divisor - 1) / divisor) {}
  void operator()(std::uint32_t n, std::uint32_t& quotient, std::uint32_t& remainder) const {
    std::uint64_t q = (n * m) >> 32;
    auto r = static_cast<std::int64_t>(n) - static_cast<std::int64_t>(q * d);
    if (r < 0) {
      --q;
      r += static_cast<std::int64_t>(d);
    }
    quotient = static_cast<std::uint32_t>(q);
    remainder = static_cast<std::uint32_t>(r);
  }
};

int case_at(const float* v, std::size_t at, std::size_t sy, std::size_t sz, float iso) {
  const std::size_t corner[8] = {at, at + 1, at + sy, at + sy + 1, at + sz, at + sz + 1, at + sz + sy, at + sz + sy + 1};
  int c = 0;
  for (int i = 0; i < 8; ++i) c |= (v[corner[i]] >= iso ? 1 : 0) << i;
  return c;
}

// Bit a set when the cell's own edge along axis a (from corner 0: edges 0, 4, 8) is crossed, per
// case: a table, as the write looks it up for every active cell of every plane.
constexpr std::array<std::uint8_t, 256> kOwnedEdges = [] {
  std::array<std::uint8_t, 256> table{};
  for (unsigned c = 0; c < 256; ++c) {
    table[c] = static_cast<std::uint8_t>(((c ^ (c >> 1)) & 1u) | (((c ^ (c >> 2)) & 1u) << 1) | (((c ^ (c >> 4)) & 1u) << 2));
  }
  return table;
}();
unsigned owned_edges(int cube_case) { return kOwnedEdges[static_cast<std::size_t>(cube_case)]; }

// surface::edge_vertex's expressions with the lattice's indexing written out, split in two: the
// position (and t) for every crossed edge in prepare(), the normal only for the vertices written.
// The results are bit-identical (tests/common/surface/test_triangle_soup.cpp).
struct EdgeMath {
  const FieldLattice* lattice;
  const float* v;
  std::size_t stride[3];
  std::uint32_t points[3];
  float origin[3];
  float spacing;
  float iso;

  // Where the level crosses the edge from point `point` along `axis`, from its lower end (0) to
  // its upper end (1).
  [[nodiscard]] float t(std::size_t point, int axis) const {
    const float fa = v[point];
    const float fb = v[point + stride[axis]];
    return (iso - fa) / (fb - fa);
  }

  // The coordinates of cell (i, j, k)'s lower and upper lattice planes, as FieldLattice::position
  // gives them.
  struct CellBox {
    float low[3];
    float high[3];
  };
  [[nodiscard]] CellBox box(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
    const std::uint32_t at[3] = {i, j, k};
    CellBox out{};
    for (std::size_t d = 0; d < 3; ++d) {
      out.low[d] = origin[d] + static_cast<float>(at[d]) * spacing;
      out.high[d] = origin[d] + static_cast<float>(at[d] + 1) * spacing;
    }
    return out;
  }

  // The position at t along the edge from the cell's corner `corner` (bit 0: upper in x, 1: y,
  // 2: z) along `axis`, the corner being the edge's lower end.
  [[nodiscard]] static std::array<float, 3> position(const CellBox& cell, unsigned corner, int axis, float at_t) {
    std::array<float, 3> out{};
    for (std::size_t d = 0; d < 3; ++d) {
      const float pa = ((corner >> d) & 1u) != 0 ? cell.high[d] : cell.low[d];
      const float pb = static_cast<int>(d) == axis ? cell.high[d] : pa;
      out[d] = pa + at_t * (pb - pa);
    }
    return out;
  }

#if defined(__SSE2__)
  // position() with the three coordinates in the lanes of one register, the same operations on
  // each: the cell's planes, and per edge the lanes where its lower corner is on the upper plane
  // and its axis (all bits set there).
  struct CellBox4 {
    __m128 low;
    __m128 high;
  };
  [[nodiscard]] CellBox4 box4(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
    const __m128 o = _mm_setr_ps(origin[0], origin[1], origin[2], 0.0f), h = _mm_set1_ps(spacing);
    const auto at = [](std::uint32_t n) { return static_cast<int>(n); };  // lattice indices < 2^31
    return CellBox4{_mm_add_ps(o, _mm_mul_ps(_mm_cvtepi32_ps(_mm_setr_epi32(at(i), at(j), at(k), 0)), h)),
                    _mm_add_ps(o, _mm_mul_ps(_mm_cvtepi32_ps(_mm_setr_epi32(at(i + 1), at(j + 1), at(k + 1), 0)), h))};
  }
  [[nodiscard]] static std::array<float, 3> position(const CellBox4& cell, __m128 upper_lanes, __m128 axis_lane, float at_t) {
    const __m128 pa = _mm_or_ps(_mm_and_ps(upper_lanes, cell.high), _mm_andnot_ps(upper_lanes, cell.low));
    const __m128 pb = _mm_or_ps(_mm_and_ps(axis_lane, cell.high), _mm_andnot_ps(axis_lane, pa));
    alignas(16) float out[4];
    _mm_store_ps(out, _mm_add_ps(pa, _mm_mul_ps(_mm_set1_ps(at_t), _mm_sub_ps(pb, pa))));
    return {out[0], out[1], out[2]};
  }
  static __m128 lanes(bool x, bool y, bool z) {
    const auto all = [](bool on) { return on ? ~0 : 0; };
    return _mm_castsi128_ps(_mm_setr_epi32(all(x), all(y), all(z), 0));
  }
#endif

  // Its unit outward normal, for the t position() gave: central differences at both ends when
  // both are interior points, else the reference's own code (one-sided differences on the faces).
  [[nodiscard]] std::array<float, 3> normal(std::uint32_t i, std::uint32_t j, std::uint32_t k, std::size_t point, int axis,
                                            float t) const {
    const bool inside = i >= 1 && j >= 1 && k >= 1 && i + 2 < points[0] && j + 2 < points[1] && k + 2 < points[2];
    if (!inside) {
      return edge_vertex(*lattice, iso, static_cast<int>(i), static_cast<int>(j), static_cast<int>(k), axis).normal;
    }
    const std::size_t b = point + stride[axis];
    const float two_h = 2.0f * spacing;
    float n[3];
    for (std::size_t d = 0; d < 3; ++d) {
      const float ga = (v[point + stride[d]] - v[point - stride[d]]) / two_h;
      const float gb = (v[b + stride[d]] - v[b - stride[d]]) / two_h;
      n[d] = -(ga + t * (gb - ga));
    }
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    std::array<float, 3> out{};
    for (std::size_t d = 0; d < 3; ++d) out[d] = len > 0 ? n[d] / len : 0.0f;
    return out;
  }
};

EdgeMath edge_math(const FieldLattice& lattice, float iso) {
  const auto p = lattice.points();
  const std::size_t sy = static_cast<std::size_t>(p[0]), sz = sy * static_cast<std::size_t>(p[1]);
  return EdgeMath{&lattice,
                  lattice.values().data(),
                  {1, sy, sz},
                  {static_cast<std::uint32_t>(p[0]), static_cast<std::uint32_t>(p[1]), static_cast<std::uint32_t>(p[2])},
                  {lattice.origin()[0], lattice.origin()[1], lattice.origin()[2]},
                  lattice.spacing(),
                  iso};
}

}  // namespace

std::size_t TriangleSoupBuilder::prepare(const FieldLattice& lattice, float iso_level,
                                         std::span<const std::uint32_t> cells, std::span<const std::uint8_t> cases) {
  const auto p = lattice.points();
  if (!start_prepare(lattice, iso_level, cells)) return 0;
  const auto n = static_cast<std::ptrdiff_t>(cells.size());
  const std::size_t cx = static_cast<std::size_t>(p[0] - 1), cy = static_cast<std::size_t>(p[1] - 1);
  const std::size_t cz = static_cast<std::size_t>(p[2] - 1);
  own_cases_.resize(cells.size());
  own_corner_points_.resize(cells.size());
  const float* v = lattice.values().data();
  const std::size_t sy = static_cast<std::size_t>(p[0]), sz = sy * static_cast<std::size_t>(p[1]);
  const auto sy32 = static_cast<std::uint32_t>(sy), sz32 = static_cast<std::uint32_t>(sz);
  const Divider by_cx(static_cast<std::uint32_t>(cx)), by_cy(static_cast<std::uint32_t>(cy));
  const bool known_cases = cases.size() == cells.size();
  // Per cell: its corner 0's lattice point and its case.
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    // No hardware divisions: they were half of this builder's time.
    const std::uint32_t cell = cells[static_cast<std::size_t>(a)];
    std::uint32_t row = 0, i = 0, k = 0, j = 0;
    by_cx(cell, row, i);
    by_cy(row, k, j);
    const std::uint32_t point = i + sy32 * j + sz32 * k;
    const auto at = static_cast<std::size_t>(a);
    own_cases_[at] = static_cast<std::uint8_t>(known_cases ? cases[at] : case_at(v, point, sy, sz, iso_level));
    own_corner_points_[at] = point;
  }
  // Where each row of points (j + p[1] k, the point index divided by p[0]) has its first cell,
  // and each plane its first vertex (plane k's cells start at row p[1] k).
  const std::size_t rows = plane_rows_ * static_cast<std::size_t>(p[2]);
  own_row_begin_.assign(rows + 1, static_cast<std::uint32_t>(cells.size()));
  plane_vertex_.assign(cz + 1, 0);
  const Divider by_row(sy32);
  std::size_t vertices = 0, next_row = 0;
  const auto start_row = [&](std::size_t first_cell) {
    own_row_begin_[next_row] = static_cast<std::uint32_t>(first_cell);
    if (next_row % plane_rows_ == 0 && next_row / plane_rows_ <= cz) plane_vertex_[next_row / plane_rows_] = vertices;
    ++next_row;
  };
  for (std::size_t a = 0; a < cells.size(); ++a) {
    std::uint32_t row = 0, column = 0;
    by_row(own_corner_points_[a], row, column);
    while (next_row <= row) start_row(a);
    vertices += 3u * kMarchingCubesTable.triangle_count[own_cases_[a]];
  }
  while (next_row <= rows) start_row(cells.size());
  cases_ = own_cases_;
  corner_points_ = own_corner_points_;
  row_begin_ = own_row_begin_;
  vertices_ = vertices;
  return vertices_;
}

std::size_t TriangleSoupBuilder::prepare(const FieldLattice& lattice, float iso_level, const ActiveCellFinder& finder) {
  if (!start_prepare(lattice, iso_level, finder.cells())) return 0;
  cases_ = finder.cases();
  corner_points_ = finder.corner_points();
  row_begin_ = finder.row_first();
  const auto triangles = finder.plane_triangles();
  plane_vertex_.resize(triangles.size());
  for (std::size_t k = 0; k < triangles.size(); ++k) plane_vertex_[k] = 3 * triangles[k];
  vertices_ = plane_vertex_.back();
  return vertices_;
}

bool TriangleSoupBuilder::start_prepare(const FieldLattice& lattice, float iso_level, std::span<const std::uint32_t> cells) {
  lattice_ = &lattice;
  cells_ = cells;
  iso_level_ = iso_level;
  vertices_ = 0;
  unique_count_ = 0;
  owned_edges_numbered_ = false;
  vertices_complete_ = false;
  const auto p = lattice.points();
  plane_rows_ = static_cast<std::size_t>(std::max(p[1], 0));
  if (cells.empty() || p[0] < 2 || p[1] < 2 || p[2] < 2) {
    cells_ = {};
    return false;
  }
  return true;
}

void TriangleSoupBuilder::number_owned_edges() {
  if (owned_edges_numbered_) return;
  owned_edges_numbered_ = true;
  first_unique_.resize(cells_.size());
  std::uint32_t unique = 0;
  for (std::size_t a = 0; a < cells_.size(); ++a) {
    first_unique_[a] = unique;
    unique += static_cast<std::uint32_t>(std::popcount(owned_edges(cases_[a])));
  }
  unique_count_ = unique;
}

void TriangleSoupBuilder::complete_vertices() {
  if (vertices_complete_) return;
  vertices_complete_ = true;
  number_owned_edges();
  if (unique_.size() < unique_count_) unique_.resize(unique_count_);  // grow only: every slot used is written
  const EdgeMath edges = edge_math(*lattice_, iso_level_);
  const auto p = lattice_->points();
  const Divider by_px(static_cast<std::uint32_t>(p[0])), by_py(static_cast<std::uint32_t>(p[1]));
  const auto n = static_cast<std::ptrdiff_t>(cells_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    const auto at = static_cast<std::size_t>(a);
    const std::uint32_t point = corner_points_[at];
    std::uint32_t row = 0, i = 0, k = 0, j = 0;
    by_px(point, row, i);
    by_py(row, k, j);
    const unsigned owned = owned_edges(cases_[at]);
    const EdgeMath::CellBox box = edges.box(i, j, k);
    SoupVertex* vertex = unique_.data() + first_unique_[at];
    for (int axis = 0; axis < 3; ++axis) {
      if (((owned >> axis) & 1u) == 0) continue;
      const float t = edges.t(point, axis);
      *vertex++ = SoupVertex{EdgeMath::position(box, 0, axis, t), edges.normal(i, j, k, point, axis, t)};
    }
  }
}

namespace {

// True when triangle (a, b, c) is counter-clockwise seen from `eye`: (b - a) x (c - a) points
// to the eye's side of its plane.
bool faces(const SoupVertex& a, const SoupVertex& b, const SoupVertex& c, const float* eye) {
  const float u[3] = {b.position[0] - a.position[0], b.position[1] - a.position[1], b.position[2] - a.position[2]};
  const float w[3] = {c.position[0] - a.position[0], c.position[1] - a.position[1], c.position[2] - a.position[2]};
  const float e[3] = {eye[0] - a.position[0], eye[1] - a.position[1], eye[2] - a.position[2]};
  return (u[1] * w[2] - u[2] * w[1]) * e[0] + (u[2] * w[0] - u[0] * w[2]) * e[1] + (u[0] * w[1] - u[1] * w[0]) * e[2] > 0;
}

// Per cube edge: its owner's entry in the plane tables from the cell's own (3 per point, then
// the axis), which of the two planes holds it, its lower corner and its axis.
struct EdgeLookup {
  std::size_t entry;
  unsigned plane;
  unsigned corner;
  int axis;
#if defined(__SSE2__)
  __m128 upper_lanes;  // for EdgeMath::position on a CellBox4
  __m128 axis_lane;
#endif
};

// The 12 edges' lookups for a lattice whose rows have `p0` points.
std::array<EdgeLookup, 12> edge_lookups(std::size_t p0) {
  std::array<EdgeLookup, 12> lookup{};
  for (std::size_t edge = 0; edge < 12; ++edge) {
    const auto corner = static_cast<unsigned>(kEdgeCorners[edge][0]);
    const auto axis = static_cast<std::size_t>(edge >> 2);  // edges 0..3 along x, 4..7 y, 8..11 z
    EdgeLookup& look = lookup[edge];
    look.entry = 3 * ((corner & 1u) + p0 * ((corner >> 1) & 1u)) + axis;
    look.plane = (corner >> 2) & 1u;
    look.corner = corner;
    look.axis = static_cast<int>(axis);
#if defined(__SSE2__)
    look.upper_lanes = EdgeMath::lanes((corner & 1u) != 0, (corner & 2u) != 0, (corner & 4u) != 0);
    look.axis_lane = EdgeMath::lanes(axis == 0, axis == 1, axis == 2);
#endif
  }
  return lookup;
}

// The order write() visits the cells in, near first as seen from the eye.
struct WriteOrder {
  bool down = false;          // planes (and chunks) from high z to low
  bool back_rows = false;     // rows from high y
  bool back_columns = false;  // the cells of a row from high x
  std::size_t slab_axis = 2;  // the cells go in slabs across this axis (2: plane by plane in z)
  std::size_t slabs = 1;
  bool slabs_down = false;    // the eye on the slab axis's high side: high slabs first
};

WriteOrder write_order(const FieldLattice& lattice, const float* eye, bool culling, std::size_t slab_count) {
  WriteOrder order;
  // With an eye, near cells first (front to back along z, then y), so that llvmpipe's early
  // depth test rejects the fragments of what lies behind before they are shaded.
  const auto p = lattice.points();
  const auto o = lattice.origin();
  const float centre_y = o[1] + 0.5f * static_cast<float>(p[1] - 1) * lattice.spacing();
  const float centre_z = o[2] + 0.5f * static_cast<float>(p[2] - 1) * lattice.spacing();
  const float centre_x = o[0] + 0.5f * static_cast<float>(p[0] - 1) * lattice.spacing();
  order.down = eye != nullptr && eye[2] > centre_z;
  order.back_rows = eye != nullptr && eye[1] > centre_y;
  // Along each row: without culling the plane's whole list is reversed with its rows (the order
  // the culled-for-an-eye test pins down); with culling each axis follows the eye.
  order.back_columns = culling ? eye[0] > centre_x : order.back_rows;
  // Culling keeps less when what lies in front comes first. Planes in z are near-first only when
  // the camera looks mostly along z; looking mostly along x or y, the cells are written in slabs
  // across that axis instead, nearest slab first, each slab plane by plane.
  float toward[3] = {0, 0, 0};
  if (culling) {
    toward[0] = eye[0] - centre_x;
    toward[1] = eye[1] - centre_y;
    toward[2] = eye[2] - centre_z;
    if (std::abs(toward[0]) > std::abs(toward[order.slab_axis])) order.slab_axis = 0;
    if (std::abs(toward[1]) > std::abs(toward[order.slab_axis])) order.slab_axis = 1;
  }
  order.slabs = order.slab_axis == 2 ? 1 : slab_count;
  order.slabs_down = toward[order.slab_axis] > 0;
  return order;
}

// Writes the triangles of active cells, each kept one at the next place of its chunk.
struct CellWriter {
  const FieldLattice& lattice;
  float iso_level;
  const EdgeMath& edges;
  const std::array<EdgeLookup, 12>& lookup;
  const SoupVertex* unique;        // per unique vertex, when the tables hold their numbers
  const std::uint32_t* corner_points;
  const float* eye;                // null: every triangle is kept
  OcclusionCuller* occlusion;      // null: no occlusion test
  bool by_t;                       // the tables hold each crossed edge's t (not its unique vertex)
  std::size_t p0, plane_points;
  std::uint32_t cx, cy;            // cells per row, rows per plane

  // The triangles of active cell a (case `cell_case`, corner 0 at (i, j, k), `point` in its
  // plane), its edges' entries in `tables` (planes k and k + 1); returns where the next goes.
  SoupVertex* write_cell(std::size_t a, std::uint8_t cell_case, std::uint32_t i, std::uint32_t j, std::size_t k,
                         std::size_t point, unsigned last_plane, const std::uint32_t* const tables[2],
                         SoupVertex* packed) const {
    const unsigned far = (i + 1 == cx ? 1u : 0u) | (j + 1 == cy ? 2u : 0u);  // bit 0: last in x, 1: y
    const auto& row = kMarchingCubesTable.triangle_edges[cell_case];
#if defined(__SSE2__)
    const EdgeMath::CellBox4 box = by_t ? edges.box4(i, j, static_cast<std::uint32_t>(k)) : EdgeMath::CellBox4{};
#else
    const EdgeMath::CellBox box = by_t ? edges.box(i, j, static_cast<std::uint32_t>(k)) : EdgeMath::CellBox{};
#endif
    SoupVertex triangle[3];
    std::uint32_t source[3];  // per corner: its table entry
    bool whole[3];            // per corner: computed whole here (on the lattice's far faces)
    unsigned corner_of[3];    // per corner: its edge
    std::size_t at = 0;       // the corner of the triangle being made
    const std::size_t cell_entry = 3 * point;
    for (std::size_t e = 0; row[e] >= 0; ++e) {
      const auto edge = static_cast<unsigned>(row[e]);
      const EdgeLookup& look = lookup[edge];
      corner_of[at] = edge;
      // The edge's owner (the cell at its lower end) is active, as its own edge is crossed,
      // and exists unless the edge lies on the lattice's far faces, which a closed lattice
      // never crosses: there the vertex is computed here.
      if (((look.corner & 3u & far) | (look.plane & last_plane)) == 0) {
        source[at] = tables[look.plane][cell_entry + look.entry];
        whole[at] = false;
        if (by_t) {
#if defined(__SSE2__)
          triangle[at].position = EdgeMath::position(box, look.upper_lanes, look.axis_lane, std::bit_cast<float>(source[at]));
#else
          triangle[at].position = EdgeMath::position(box, look.corner, look.axis, std::bit_cast<float>(source[at]));
#endif
        } else {
          triangle[at] = unique[source[at]];
        }
      } else {
        whole[at] = true;
        triangle[at] = edge_vertex(lattice, iso_level, static_cast<int>(i + (look.corner & 1u)),
                                  static_cast<int>(j + ((look.corner >> 1) & 1u)), static_cast<int>(k + look.plane),
                                  look.axis);
      }
      if (++at != 3) continue;
      at = 0;
      if (eye != nullptr && (!faces(triangle[0], triangle[1], triangle[2], eye) ||
                             (occlusion != nullptr && !occlusion->keep(triangle[0], triangle[1], triangle[2])))) {
        continue;
      }
      if (by_t) complete_normals(triangle, source, whole, corner_of, a, i, j, k);
      packed[0] = triangle[0];
      packed[1] = triangle[1];
      packed[2] = triangle[2];
      packed += 3;
    }
    return packed;
  }

  // The normals of a culled list's kept triangle at its written corners (the others came whole).
  void complete_normals(SoupVertex (&triangle)[3], const std::uint32_t (&source)[3], const bool (&whole)[3],
                        const unsigned (&corner_of)[3], std::size_t a, std::uint32_t i, std::uint32_t j,
                        std::size_t k) const {
    for (std::size_t d = 0; d < 3; ++d) {
      if (whole[d]) continue;
      const EdgeLookup& of = lookup[corner_of[d]];
      const unsigned di = of.corner & 1u, dj = (of.corner >> 1) & 1u, dz = of.plane;
      triangle[d].normal = edges.normal(i + di, j + dj, static_cast<std::uint32_t>(k) + dz,
                                        corner_points[a] + di + p0 * dj + plane_points * dz, of.axis,
                                        std::bit_cast<float>(source[d]));
    }
  }
};

// Records, in `table`, the crossed edges that active cells [first, last) of one plane own (on the
// plane's points, the first at `base_point`): their t's bits when `by_t`, else their unique vertex
// (numbered from first_unique[a] on).
void fill_plane_edges(std::vector<std::uint32_t>& table, std::size_t first, std::size_t last, std::size_t base_point,
                      std::span<const std::uint32_t> corner_points, std::span<const std::uint8_t> cases,
                      const std::uint32_t* first_unique, bool by_t, const EdgeMath& edges) {
  for (std::size_t a = first; a < last; ++a) {
    const std::size_t point = corner_points[a] - base_point;
    const unsigned owned = owned_edges(cases[a]);
    if (by_t) {
      for (unsigned axis = 0; axis < 3; ++axis) {
        if (((owned >> axis) & 1u) != 0) {
          table[3 * point + axis] = std::bit_cast<std::uint32_t>(edges.t(corner_points[a], static_cast<int>(axis)));
        }
      }
      continue;
    }
    std::uint32_t u = first_unique[a];
    for (unsigned axis = 0; axis < 3; ++axis) {
      if (((owned >> axis) & 1u) != 0) table[3 * point + axis] = u++;
    }
  }
}

}  // namespace

std::pair<std::size_t, std::size_t> TriangleSoupBuilder::row_cells(std::uint32_t j, std::size_t k, std::size_t slab_axis,
                                                                   std::uint32_t slab_lo, std::uint32_t slab_hi) const {
  const auto p0 = static_cast<std::size_t>(lattice_->points()[0]);
  std::size_t a_begin = row_begin_[j + plane_rows_ * k], a_end = row_begin_[j + 1 + plane_rows_ * k];
  if (slab_axis == 0 && a_begin != a_end) {  // the row's cells with i in the slab (corner points ascend with i)
    const std::size_t row_point = (static_cast<std::size_t>(j) + plane_rows_ * k) * p0;
    const std::uint32_t* const points = corner_points_.data();
    a_begin = static_cast<std::size_t>(std::lower_bound(points + a_begin, points + a_end, row_point + slab_lo) - points);
    a_end = static_cast<std::size_t>(std::lower_bound(points + a_begin, points + a_end, row_point + slab_hi) - points);
  }
  return {a_begin, a_end};
}

void TriangleSoupBuilder::order_ranges(bool down, std::size_t slabs) {
  // Drawing order: slabs near first, and in each the chunks near first.
  if (down) {
    const std::size_t chunks = ranges_.size() / slabs;
    for (std::size_t slab = 0; slab < slabs; ++slab) {
      std::reverse(ranges_.begin() + static_cast<std::ptrdiff_t>(slab * chunks),
                   ranges_.begin() + static_cast<std::ptrdiff_t>((slab + 1) * chunks));
    }
  }
  std::erase_if(ranges_, [](const Range& r) { return r.count == 0; });
}

const std::vector<TriangleSoupBuilder::Range>& TriangleSoupBuilder::write(SoupVertex* out, const float* eye,
                                                                          OcclusionCuller* occlusion) {
  ranges_.clear();
  if (vertices_ == 0) return ranges_;
  if (eye == nullptr) occlusion = nullptr;
  const FieldLattice& lattice = *lattice_;
  const auto p = lattice.points();
  const std::size_t cz = static_cast<std::size_t>(p[2] - 1);
  const std::size_t plane_points = static_cast<std::size_t>(p[0]) * static_cast<std::size_t>(p[1]);
  const std::size_t n = cells_.size();
  // Culled by occlusion, most vertices are never written: the tables hold each crossed edge's t,
  // from which a written corner's position and normal follow. Else each vertex is computed whole
  // once, first, and the tables hold where.
  const bool by_t = occlusion != nullptr;
  if (!by_t) complete_vertices();
  const EdgeMath edges = edge_math(lattice, iso_level_);
  const WriteOrder order = write_order(lattice, eye, occlusion != nullptr, kSlabs);
  const auto slab_cells = static_cast<std::uint32_t>(p[order.slab_axis] - 1);
  const auto p0 = static_cast<std::size_t>(p[0]);
  // Chunks of consecutive planes, balanced by active cells, taken by the threads as they come
  // free: culling leaves the near chunks most of the writing, so a fixed share per thread would
  // leave one thread idle. Small ones (two planes or so): a chunk's cells are culled against what
  // the chunks in front have kept so far, and the threads work on neighbouring chunks at once, so
  // the deeper the chunks the more a thread keeps that the other's nearer planes will hide (at
  // 10k balls/128^3 on two threads: 69.3k triangles kept with 16 chunks, 64.6k with 64, 64.4k on
  // one thread).
  const auto plane_of = [&](std::size_t a) { return a >= n ? cz : corner_points_[a] / plane_points; };
  const auto lookup = edge_lookups(p0);
  const auto fill = [&](std::vector<std::uint32_t>& table, std::size_t k) {
    fill_plane_edges(table, plane_begin(k), plane_begin(k + 1), k * plane_points, corner_points_, cases_,
                     first_unique_.data(), by_t, edges);
  };
  const CellWriter writer{lattice, iso_level_, edges, lookup, unique_.data(), corner_points_.data(), eye, occlusion,
                          by_t, p0, plane_points, static_cast<std::uint32_t>(p[0] - 1),
                          static_cast<std::uint32_t>(p[1] - 1)};
#pragma omp parallel
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t chunks = eye == nullptr ? threads : std::min<std::size_t>(32 * threads, cz);
#pragma omp single
    {
      plane_edges_.resize(2 * threads);
      ranges_.assign(order.slabs * chunks, Range{0, 0});
      chunk_end_.assign(chunks, 0);
    }
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    std::vector<std::uint32_t>* here = &plane_edges_[2 * t];
    std::vector<std::uint32_t>* above = &plane_edges_[2 * t + 1];
    here->resize(3 * plane_points);
    above->resize(3 * plane_points);
    // The occlusion tests of a row's cells, made for the whole row before its first cell's turn.
    std::vector<std::uint32_t> row_points;
    std::vector<OcclusionCuller::CellTest> row_tests;
    for (std::size_t slab = 0; slab < order.slabs; ++slab) {
      // The cells of this slab: coordinate along slab_axis in [slab_lo, slab_hi) (all of them in z).
      const std::size_t s = order.slabs_down ? order.slabs - 1 - slab : slab;
      const auto slab_lo = static_cast<std::uint32_t>(s * slab_cells / order.slabs);
      const auto slab_hi = static_cast<std::uint32_t>((s + 1) * slab_cells / order.slabs);
#pragma omp for schedule(dynamic, 1)
      for (std::size_t taken = 0; taken < chunks; ++taken) {
        const std::size_t q = order.down ? chunks - 1 - taken : taken;  // near chunks first
        const std::size_t k_begin = q == 0 ? 0 : plane_of(q * n / chunks);
        const std::size_t k_end = q + 1 == chunks ? cz : plane_of((q + 1) * n / chunks);
        if (k_begin >= k_end) continue;
        if (!order.down) fill(*above, k_begin);
        if (order.down && k_end < cz) fill(*here, k_end);
        // A chunk's slabs follow one another in the room the whole list gives its planes.
        const std::size_t start = slab == 0 ? plane_vertex_[k_begin] : chunk_end_[q];
        SoupVertex* packed = out + start;  // where this chunk's next kept triangle goes
        for (std::size_t step = 0; step < k_end - k_begin; ++step) {
          const std::size_t k = order.down ? k_end - 1 - step : k_begin + step;
          std::swap(here, above);
          if (order.down) {
            fill(*here, k);
          } else if (k + 1 < cz) {
            fill(*above, k + 1);
          }
          const std::uint32_t* tables[2] = {here->data(), above->data()};
          const unsigned last_plane = k + 1 == cz ? 1u : 0u;  // its cells' upper edges lie on the far face
          // Row by row (near rows first), each row's cells in [a_begin, a_end), near columns first.
          for (std::uint32_t row_step = 0; row_step < writer.cy; ++row_step) {
            const std::uint32_t j = order.back_rows ? writer.cy - 1 - row_step : row_step;
            if (order.slab_axis == 1 && (j < slab_lo || j >= slab_hi)) continue;
            const auto [a_begin, a_end] = row_cells(j, k, order.slab_axis, slab_lo, slab_hi);
            if (a_begin == a_end) continue;
            const std::size_t row_point = (static_cast<std::size_t>(j) + plane_rows_ * k) * p0;
            if (occlusion != nullptr) {
              row_points.resize(a_end - a_begin);
              row_tests.resize(a_end - a_begin);
              for (std::size_t c = a_begin; c < a_end; ++c) {
                row_points[c - a_begin] = static_cast<std::uint32_t>(corner_points_[c] - row_point);
              }
              occlusion->cell_tests(row_points.data(), row_points.size(), j, static_cast<std::uint32_t>(k),
                                    row_tests.data());
            }
            for (std::size_t c = a_begin; c < a_end; ++c) {
              const std::size_t a = order.back_columns ? a_end - 1 - (c - a_begin) : c;
              if (occlusion != nullptr && occlusion->hides(row_tests[a - a_begin])) continue;
              packed = writer.write_cell(a, cases_[a], static_cast<std::uint32_t>(corner_points_[a] - row_point), j, k,
                                         corner_points_[a] - k * plane_points, last_plane, tables, packed);
            }
          }
        }
        ranges_[slab * chunks + q] = Range{start, static_cast<std::size_t>(packed - (out + start))};
        chunk_end_[q] = start + ranges_[slab * chunks + q].count;
      }  // the barrier at the loop's end: a chunk's next slab starts where this one ended
    }
  }
  if (eye == nullptr) ranges_.assign(1, Range{0, vertices_});  // the chunks abut
  order_ranges(order.down, order.slabs);
  return ranges_;
}

}  // namespace fluidcast::surface
