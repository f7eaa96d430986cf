// The renderer's word-parallel cell pass (ActiveCellFinder) against the reference
// (surface::active_cells and cell_case): the same cells in the same order, the same cases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "surface/active_cells.hpp"
#include "surface/marching_cubes.hpp"
#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {
namespace {

void expect_reference(const ActiveCellFinder& finder, const FieldLattice& lattice, float iso, const char* what) {
  const std::vector<std::uint32_t> reference = active_cells(lattice, iso);
  ASSERT_EQ(finder.cells().size(), reference.size()) << what;
  ASSERT_EQ(finder.cases().size(), reference.size()) << what;
  const auto p = lattice.points();
  const std::uint32_t cx = static_cast<std::uint32_t>(p[0] - 1), cy = static_cast<std::uint32_t>(p[1] - 1);
  std::size_t wrong_cells = 0, wrong_cases = 0, triangles = 0;
  for (std::size_t a = 0; a < reference.size(); ++a) {
    if (finder.cells()[a] != reference[a]) ++wrong_cells;
    const std::uint32_t cell = reference[a];
    const int expected = cell_case(lattice, static_cast<int>(cell % cx), static_cast<int>(cell / cx % cy),
                                   static_cast<int>(cell / cx / cy), iso);
    if (finder.cases()[a] != expected) ++wrong_cases;
    triangles += kMarchingCubesTable.triangle_count[static_cast<std::size_t>(expected)];
  }
  EXPECT_EQ(wrong_cells, 0u) << what;
  EXPECT_EQ(wrong_cases, 0u) << what;
  EXPECT_EQ(finder.triangles(), triangles) << what;
  // The layout a mesher takes as it is: each cell's corner point, each row of points' first
  // cell, each plane's triangles before it.
  const auto p0 = static_cast<std::uint32_t>(p[0]), p1 = static_cast<std::uint32_t>(p[1]);
  const std::size_t rows = static_cast<std::size_t>(p[1]) * static_cast<std::size_t>(p[2]);
  ASSERT_EQ(finder.corner_points().size(), reference.size()) << what;
  ASSERT_EQ(finder.row_first().size(), rows + 1) << what;
  ASSERT_EQ(finder.plane_triangles().size(), static_cast<std::size_t>(p[2])) << what;  // cz + 1
  std::size_t wrong_points = 0, wrong_rows = 0, wrong_planes = 0, before = 0;
  std::size_t a = 0;
  for (std::size_t r = 0; r <= rows; ++r) {
    // Row r starts at the first cell whose corner point lies on row r or after it.
    while (a < reference.size() && (reference[a] % cx + p0 * (reference[a] / cx % cy + p1 * (reference[a] / cx / cy))) / p0 < r) {
      ++a;
    }
    if (finder.row_first()[r] != a) ++wrong_rows;
  }
  for (std::size_t c = 0; c < reference.size(); ++c) {
    const std::uint32_t cell = reference[c];
    const std::uint32_t i = cell % cx, j = cell / cx % cy, k = cell / cx / cy;
    if (finder.corner_points()[c] != i + p0 * (j + p1 * k)) ++wrong_points;
  }
  for (std::size_t k = 0; k < finder.plane_triangles().size(); ++k) {
    if (finder.plane_triangles()[k] != before) ++wrong_planes;
    for (std::size_t c = 0; c < reference.size(); ++c) {
      if (reference[c] / cx / cy == k) before += kMarchingCubesTable.triangle_count[finder.cases()[c]];
    }
  }
  EXPECT_EQ(wrong_points, 0u) << what;
  EXPECT_EQ(wrong_rows, 0u) << what;
  EXPECT_EQ(wrong_planes, 0u) << what;
  EXPECT_EQ(finder.plane_triangles().back(), triangles) << what;
}

// Rows of points across the 64-bit words' boundaries (63, 64, 65 points and more), values on
// the level itself (which count as inside) and NaNs (outside, as in cell_case).
TEST(ActiveCellFinder, EqualsTheReferenceAcrossWordBoundaries) {
  std::mt19937 rng(11);
  ActiveCellFinder finder;  // one finder: its buffers are reused from lattice to lattice
  const int widths[] = {2, 3, 63, 64, 65, 66, 127, 128, 129, 130, 200};
  for (const int width : widths) {
    for (int trial = 0; trial < 2; ++trial) {
      const std::array<int, 3> points{width, 3 + trial * 4, 2 + trial * 5};
      FieldLattice lattice({0.0f, 0.0f, 0.0f}, 0.1f, points);
      std::uniform_real_distribution<float> value(0.0f, 1.0f);
      std::uniform_int_distribution<int> special(0, 30);
      for (float& v : lattice.values()) {
        const int s = special(rng);
        v = s == 0 ? 0.5f : s == 1 ? std::numeric_limits<float>::quiet_NaN() : value(rng);
      }
      finder.find(lattice, 0.5f);
      expect_reference(finder, lattice, 0.5f, ("width " + std::to_string(width)).c_str());
      EXPECT_GT(finder.cells().size(), 0u);
    }
  }
}

// A smooth field (one ball) leaves most cells inactive, inside and outside, so that whole words
// of cells are skipped; and a lattice with no crossing at all gives no cells.
TEST(ActiveCellFinder, EqualsTheReferenceOnASphereAndFindsNothingInAFlatField) {
  FieldLattice lattice({-1.0f, -1.0f, -1.0f}, 2.0f / 99.0f, {100, 100, 100});
  for (int k = 0; k < 100; ++k)
    for (int j = 0; j < 100; ++j)
      for (int i = 0; i < 100; ++i) {
        const float x = -1.0f + 0.02f * static_cast<float>(i), y = -1.0f + 0.02f * static_cast<float>(j),
                    z = -1.0f + 0.02f * static_cast<float>(k);
        lattice.at(i, j, k) = 1.0f - std::sqrt(x * x + y * y + z * z);
      }
  ActiveCellFinder finder;
  finder.find(lattice, 0.3f);
  expect_reference(finder, lattice, 0.3f, "sphere");
  EXPECT_GT(finder.cells().size(), 1000u);
  finder.find(lattice, 2.0f);  // above every value
  EXPECT_EQ(finder.cells().size(), 0u);
  EXPECT_EQ(finder.triangles(), 0u);
  finder.find(FieldLattice(), 0.3f);
  EXPECT_EQ(finder.cells().size(), 0u);
}

}  // namespace
}  // namespace fluidcast::surface
