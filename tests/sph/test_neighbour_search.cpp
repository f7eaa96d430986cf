// The grid neighbour search must return exactly the brute-force sets, whatever the positions:
// random, on cell faces, on the grid bounds, outside them, coincident.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "sph/brute_force_search.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbour_grid.hpp"

namespace fluidcast::sph {
namespace {

struct Positions {
  std::vector<float> x, y, z;
  void add(float px, float py, float pz) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
  }
};

// Builds the grid, permutes the positions like the solver does, and compares every particle's
// neighbour set (mapped back to input indices) with brute force on the original positions.
void expect_grid_equals_brute_force(const Box3f& bounds, float radius, const Positions& input) {
  NeighbourGrid grid(bounds, radius);
  grid.build(input.x, input.y, input.z);
  const auto order = grid.order();
  ASSERT_EQ(order.size(), input.x.size());
  std::vector<std::uint32_t> sorted_order(order.begin(), order.end());
  std::sort(sorted_order.begin(), sorted_order.end());
  for (std::size_t k = 0; k < sorted_order.size(); ++k) ASSERT_EQ(sorted_order[k], k);  // a permutation

  Positions sorted;
  for (const std::uint32_t i : order) sorted.add(input.x[i], input.y[i], input.z[i]);
  // Sorted by cell: cell indices never decrease along the order.
  for (std::size_t k = 1; k < order.size(); ++k)
    ASSERT_LE(grid.cell_of(sorted.x[k - 1], sorted.y[k - 1], sorted.z[k - 1]),
              grid.cell_of(sorted.x[k], sorted.y[k], sorted.z[k]));

  const BruteForceSearch brute(input.x, input.y, input.z);
  std::vector<std::uint32_t> from_grid, from_brute;
  std::size_t total = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::uint32_t i = order[k];
    grid.neighbours(sorted.x, sorted.y, sorted.z, sorted.x[k], sorted.y[k], sorted.z[k], radius,
                    from_grid);
    for (auto& j : from_grid) j = order[j];
    std::sort(from_grid.begin(), from_grid.end());
    brute.neighbours(input.x[i], input.y[i], input.z[i], radius, from_brute);
    ASSERT_EQ(from_grid, from_brute) << "particle " << i << " at (" << input.x[i] << ", "
                                     << input.y[i] << ", " << input.z[i] << ")";
    total += from_brute.size();
  }
  // The configurations must actually have neighbours, or the comparison proves nothing.
  EXPECT_GT(total, 2 * input.x.size());
}

TEST(NeighbourGrid, RandomConfigurationsEqualBruteForce) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 5; ++trial) {
    const Box3f bounds{{-0.5f, 0.0f, 1.0f}, {0.5f, 0.7f, 1.3f}};
    const float radius = 0.05f + 0.02f * static_cast<float>(trial);
    std::uniform_real_distribution<float> ux(bounds.min.x, bounds.max.x), uy(bounds.min.y, bounds.max.y),
        uz(bounds.min.z, bounds.max.z);
    Positions p;
    for (int i = 0; i < 3000; ++i) p.add(ux(rng), uy(rng), uz(rng));
    expect_grid_equals_brute_force(bounds, radius, p);
  }
}

TEST(NeighbourGrid, ParticlesOnCellFacesWallsAndOutside) {
  const float cell = 0.1f;
  const Box3f bounds{{0, 0, 0}, {1, 1, 1}};
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> face(0, 10);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Positions p;
  // Points with one, two or three coordinates exactly on cell faces (0, 0.1, ..., 1.0 = walls).
  for (int i = 0; i < 1500; ++i) {
    const float fx = static_cast<float>(face(rng)) * cell;
    const float fy = static_cast<float>(face(rng)) * cell;
    const float fz = static_cast<float>(face(rng)) * cell;
    switch (i % 4) {
      case 0: p.add(fx, u(rng), u(rng)); break;
      case 1: p.add(fx, fy, u(rng)); break;
      case 2: p.add(fx, fy, fz); break;
      default: p.add(u(rng), u(rng), fz); break;
    }
  }
  // Corners, coincident points, and points outside the grid (clamped into border cells).
  for (int i = 0; i < 5; ++i) p.add(0, 0, 0);
  for (int i = 0; i < 5; ++i) p.add(1, 1, 1);
  p.add(-0.05f, 0.5f, 0.5f);
  p.add(1.03f, 0.5f, 0.5f);
  p.add(-3.0f, -3.0f, -3.0f);
  p.add(0.5f, 1.0f + cell, 0.5f);
  p.add(0.5f, 1.0f + 0.5f * cell, 0.52f);
  expect_grid_equals_brute_force(bounds, cell, p);
}

TEST(NeighbourGrid, EmptyAndSingleParticle) {
  NeighbourGrid grid({{0, 0, 0}, {1, 1, 1}}, 0.25f);
  std::vector<float> none;
  grid.build(none, none, none);
  EXPECT_TRUE(grid.order().empty());
  std::vector<float> x{0.5f}, y{0.5f}, z{0.5f};
  grid.build(x, y, z);
  std::vector<std::uint32_t> found;
  grid.neighbours(x, y, z, 0.5f, 0.5f, 0.5f, 0.25f, found);
  EXPECT_EQ(found, std::vector<std::uint32_t>{0});
  grid.neighbours(x, y, z, 0.9f, 0.9f, 0.9f, 0.25f, found);
  EXPECT_TRUE(found.empty());
}

TEST(NeighbourGrid, RejectsBadCellSize) {
  EXPECT_THROW(NeighbourGrid({{0, 0, 0}, {1, 1, 1}}, 0.0f), std::invalid_argument);
  EXPECT_THROW(NeighbourGrid({{0, 0, 0}, {1, 1, 1}}, 1e-5f), std::invalid_argument);
}

TEST(BruteForceSearch, DensityMatchesNeighbourSum) {
  std::vector<float> x{0.0f, 0.01f, 0.5f}, y{0.0f, 0.0f, 0.0f}, z{0.0f, 0.0f, 0.0f};
  const BruteForceSearch brute(x, y, z);
  std::vector<float> density(3);
  brute.poly6_density(0.02f, 2.0f, density);
  const Kernels k(0.02f);
  EXPECT_FLOAT_EQ(density[0], 2.0f * (k.poly6(0.0f) + k.poly6(0.0001f)));
  EXPECT_FLOAT_EQ(density[2], 2.0f * k.poly6(0.0f));
}

}  // namespace
}  // namespace fluidcast::sph
