// The renderer's CPU marching-cubes stage (TriangleSoupBuilder) against the reference
// (extract_isosurface): the same triangles in the same order, vertex for vertex, and, culled for
// an eye, exactly the triangles of that list that face the eye.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "surface/active_cells.hpp"
#include "surface/marching_cubes.hpp"
#include "surface/marching_cubes_table.hpp"
#include "render/triangle_soup.hpp"
#include "soup_triangle.hpp"

namespace fluidcast::surface {
namespace {

// The reference mesh expanded to one vertex per triangle corner.
std::vector<SoupVertex> reference_soup(const FieldLattice& lattice, float iso) {
  const TriangleMesh mesh = extract_isosurface(lattice, iso);
  std::vector<SoupVertex> out;
  for (const std::uint32_t i : mesh.indices) out.push_back({mesh.vertices[i], mesh.normals[i]});
  return out;
}

void expect_same_vertices(const SoupVertex* a, const SoupVertex* b, std::size_t count, const char* what) {
  std::size_t differing = 0;
  for (std::size_t v = 0; v < count; ++v) {
    for (int c = 0; c < 3; ++c) {
      if (a[v].position[c] != b[v].position[c] || a[v].normal[c] != b[v].normal[c]) ++differing;
    }
  }
  EXPECT_EQ(differing, 0u) << what;
}

FieldLattice random_noise_lattice(std::mt19937& rng, std::array<int, 3> points, bool closed) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  FieldLattice lattice({0.1f, -0.2f, 0.3f}, 0.07f, points);
  for (float& v : lattice.values()) v = value(rng);
  if (closed) {
    for (int k = 0; k < points[2]; ++k)
      for (int j = 0; j < points[1]; ++j)
        for (int i = 0; i < points[0]; ++i)
          if (i == 0 || j == 0 || k == 0 || i == points[0] - 1 || j == points[1] - 1 || k == points[2] - 1)
            lattice.at(i, j, k) = 0;
  }
  return lattice;
}

// Bit for bit: the builder computes each vertex once with the reference's expressions (and takes
// the reference's own code where an edge touches the lattice's faces, or lies on its far faces,
// which only an open lattice crosses).
TEST(TriangleSoup, EqualsTheReferenceOnNoiseFieldsClosedAndOpen) {
  std::mt19937 rng(5);
  TriangleSoupBuilder builder;  // one builder: its buffers are reused from lattice to lattice
  for (int trial = 0; trial < 12; ++trial) {
    const bool closed = trial % 2 == 0;
    const FieldLattice lattice = random_noise_lattice(rng, {9 + trial % 4, 8 + trial % 3, 7 + trial % 5}, closed);
    const float iso = 0.5f;
    const std::vector<SoupVertex> reference = reference_soup(lattice, iso);
    ASSERT_GT(reference.size(), 300u);
    const std::size_t vertices = builder.prepare(lattice, iso, active_cells(lattice, iso));
    ASSERT_EQ(vertices, reference.size()) << "trial " << trial;
    std::vector<SoupVertex> out(vertices);
    const auto& ranges = builder.write(out.data());
    ASSERT_EQ(ranges.size(), 1u);
    EXPECT_EQ(ranges[0].first, 0u);
    EXPECT_EQ(ranges[0].count, vertices);
    expect_same_vertices(out.data(), reference.data(), vertices, closed ? "closed" : "open");
    // One vertex per crossed edge, as the reference welds them, except on an open lattice's far
    // faces, whose edges have no owning cell and get their vertex computed in place.
    const std::size_t welded = extract_isosurface(lattice, iso).vertices.size();
    if (closed) {
      EXPECT_EQ(builder.unique_vertices(), welded);
    } else {
      EXPECT_LT(builder.unique_vertices(), welded);
    }
  }
}

TEST(TriangleSoup, EqualsTheReferenceOnMetaballFields) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> pos(0.1f, 0.9f);
  std::uniform_real_distribution<float> rad(0.02f, 0.06f);
  const FieldFunction field;
  TriangleSoupBuilder builder;
  for (const int grid : {24, 61}) {
    std::vector<Metaball> balls(200);
    for (auto& b : balls) b = {pos(rng), pos(rng), pos(rng), rad(rng)};
    FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{{0, 0, 0}, {1, 1, 1}}, grid);
    lattice.sample(balls, field);
    const std::vector<SoupVertex> reference = reference_soup(lattice, 0.25f);
    const std::size_t vertices = builder.prepare(lattice, 0.25f, active_cells(lattice, 0.25f));
    ASSERT_EQ(vertices, reference.size()) << "grid " << grid;
    std::vector<SoupVertex> out(vertices);
    (void)builder.write(out.data());
    expect_same_vertices(out.data(), reference.data(), vertices, "metaballs");
    // With the cases the renderer's cell pass found (not read from the corners again).
    ActiveCellFinder finder;
    finder.find(lattice, 0.25f);
    ASSERT_EQ(builder.prepare(lattice, 0.25f, finder.cells(), finder.cases()), reference.size());
    std::fill(out.begin(), out.end(), SoupVertex{});
    (void)builder.write(out.data());
    expect_same_vertices(out.data(), reference.data(), vertices, "metaballs, cases given");
    // Taking the finder's whole layout (corner points, rows, planes).
    ASSERT_EQ(builder.prepare(lattice, 0.25f, finder), reference.size());
    std::fill(out.begin(), out.end(), SoupVertex{});
    (void)builder.write(out.data());
    expect_same_vertices(out.data(), reference.data(), vertices, "metaballs, the finder's layout");
  }
}

// Culled for an eye: the ranges hold exactly the triangles of the whole list that are
// counter-clockwise seen from the eye, nearer cell planes first, and nothing is written outside them.
TEST(TriangleSoup, CullingKeepsExactlyTheTrianglesFacingTheEyeNearFirst) {
  std::mt19937 rng(23);
  const FieldLattice lattice = random_noise_lattice(rng, {20, 18, 16}, true);
  TriangleSoupBuilder builder;
  const std::size_t vertices = builder.prepare(lattice, 0.5f, active_cells(lattice, 0.5f));
  std::vector<SoupVertex> whole(vertices);
  (void)builder.write(whole.data());
  // Each triangle's cell (k, j), from the whole list's order: the active cells ascending, each
  // with its case's triangle count.
  std::map<SoupTriangle, std::pair<int, int>> cell_of;
  {
    const auto p = lattice.points();
    std::size_t t = 0;
    for (const std::uint32_t cell : active_cells(lattice, 0.5f)) {
      const int i = static_cast<int>(cell % static_cast<std::uint32_t>(p[0] - 1));
      const int j = static_cast<int>((cell / static_cast<std::uint32_t>(p[0] - 1)) % static_cast<std::uint32_t>(p[1] - 1));
      const int k = static_cast<int>(cell / static_cast<std::uint32_t>((p[0] - 1) * (p[1] - 1)));
      const int count = kMarchingCubesTable.triangle_count[static_cast<std::size_t>(cell_case(lattice, i, j, k, 0.5f))];
      for (int n = 0; n < count; ++n, t += 3) cell_of[soup_triangle_at(whole, t)] = {k, j};
    }
    ASSERT_EQ(t, vertices);
  }
  // The lattice's middle is z = 0.3 + 7.5 * 0.07 = 0.825 and y = -0.2 + 8.5 * 0.07 = 0.395.
  for (const std::array<float, 3> eye : {std::array<float, 3>{3.0f, 2.0f, -4.0f}, std::array<float, 3>{0.7f, 0.5f, 0.9f},
                                         std::array<float, 3>{-2.0f, -1.0f, 5.0f}, std::array<float, 3>{1.0f, -3.0f, -4.0f}}) {
    std::vector<SoupTriangle> expected;
    for (std::size_t t = 0; t + 2 < vertices; t += 3) {
      const auto& a = whole[t].position;
      const auto& b = whole[t + 1].position;
      const auto& c = whole[t + 2].position;
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      const double facing = n[0] * (eye[0] - a[0]) + n[1] * (eye[1] - a[1]) + n[2] * (eye[2] - a[2]);
      if (facing > 0) expected.push_back(soup_triangle_at(whole, t));
    }
    ASSERT_GT(expected.size(), vertices / 15);
    ASSERT_LT(3 * expected.size(), vertices);
    const SoupVertex sentinel{{-7, -7, -7}, {0, 0, 0}};
    std::vector<SoupVertex> culled(vertices, sentinel);
    const auto& ranges = builder.write(culled.data(), eye.data());
    std::vector<SoupTriangle> kept;
    std::vector<std::size_t> used(vertices, 0);
    // The cell (plane, row) of each kept triangle, in drawing order.
    std::vector<std::pair<int, int>> cells;
    for (const auto& r : ranges) {
      ASSERT_EQ(r.count % 3, 0u);
      ASSERT_LE(r.first + r.count, vertices);
      for (std::size_t t = r.first; t < r.first + r.count; t += 3) {
        for (std::size_t v = t; v < t + 3; ++v) ++used[v];
        kept.push_back(soup_triangle_at(culled, t));
        const auto found = cell_of.find(kept.back());
        ASSERT_NE(found, cell_of.end()) << "a triangle of the whole list";
        cells.push_back(found->second);
      }
    }
    EXPECT_EQ(std::count_if(used.begin(), used.end(), [](std::size_t u) { return u > 1; }), 0) << "ranges overlap";
    // The single-precision test of the builder may disagree with this double one on a triangle
    // seen exactly edge-on; the eyes here have none.
    ASSERT_EQ(kept.size(), expected.size());
    std::vector<SoupTriangle> kept_sorted = kept, expected_sorted = expected;
    std::sort(kept_sorted.begin(), kept_sorted.end());
    std::sort(expected_sorted.begin(), expected_sorted.end());
    EXPECT_TRUE(kept_sorted == expected_sorted) << "the same triangles, bit for bit";
    // Nearer planes first, and nearer rows first within a plane.
    const int dz = eye[2] > 0.825f ? -1 : 1, dy = eye[1] > 0.395f ? -1 : 1;
    const bool down = dz < 0;
    std::size_t out_of_order = 0;
    for (std::size_t n = 1; n < cells.size(); ++n) {
      const int step_k = (cells[n].first - cells[n - 1].first) * dz;
      const int step_j = (cells[n].second - cells[n - 1].second) * dy;
      if (step_k < 0 || (step_k == 0 && step_j < 0)) ++out_of_order;
    }
    EXPECT_EQ(out_of_order, 0u) << "near cells first";
    if (!down && eye[1] <= 0.395f) {
      EXPECT_TRUE(kept == expected) << "eye below the middle in z and y: the list's own order";
    }
    std::size_t untouched = 0;
    for (const auto& v : culled) untouched += v.position[0] == -7.0f ? 1 : 0;
    EXPECT_EQ(untouched, vertices - 3 * kept.size()) << "written only inside the ranges";
  }
}

TEST(TriangleSoup, EmptyInputsGiveNothing) {
  TriangleSoupBuilder builder;
  const FieldLattice zero({0, 0, 0}, 0.1f, {6, 6, 6});
  EXPECT_EQ(builder.prepare(zero, 0.25f, active_cells(zero, 0.25f)), 0u);
  EXPECT_TRUE(builder.write(nullptr).empty());
  const FieldLattice empty;
  EXPECT_EQ(builder.prepare(empty, 0.25f, std::span<const std::uint32_t>{}), 0u);
  EXPECT_TRUE(builder.write(nullptr, std::array<float, 3>{1, 1, 1}.data()).empty());
  ActiveCellFinder finder;
  for (const FieldLattice* lattice : {&zero, &empty}) {
    finder.find(*lattice, 0.25f);
    EXPECT_EQ(builder.prepare(*lattice, 0.25f, finder), 0u);
    EXPECT_TRUE(builder.write(nullptr).empty());
    EXPECT_EQ(builder.unique_vertices(), 0u);
  }
}

}  // namespace
}  // namespace fluidcast::surface
