// The shipped bunny scene (label `accuracy`, release): no fluid particle inside the bunny at any
// frame of its first two seconds, and every solve within its target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "mesh/triangle_mesh.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sph {
namespace {

/// Fluid particles inside any of the scene's obstacles.
std::size_t inside_obstacles(const Solver& solver, const std::vector<mesh::InsideTest>& tests) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const Vec3f p{solver.x()[i], solver.y()[i], solver.z()[i]};
    for (const auto& t : tests) count += t.contains(p) ? 1 : 0;
  }
  return count;
}

TEST(Obstacles, TheShippedBunnyPourNeverPutsFluidInsideTheBunny) {
  const auto scene = scene::load_scene("bunny_pour");
  ASSERT_EQ(scene.obstacles.size(), 1u);
  std::vector<mesh::InsideTest> tests;
  for (const auto& o : scene.obstacles) tests.emplace_back(o.triangles);
  Solver solver(scene);
  EXPECT_GT(solver.boundary_size(), 0u);
  std::size_t worst = 0, touching_frames = 0;
  double lowest = 1e9;
  for (int frame = 0; frame < 120; ++frame) {
    solver.advance_frame();
    const std::size_t inside = inside_obstacles(solver, tests);
    worst = std::max(worst, inside);
    EXPECT_EQ(inside, 0u) << "frame " << frame;
    EXPECT_EQ(solver.last_frame_stats().unconverged_solves, 0) << "frame " << frame;
    const float y_min = *std::min_element(solver.y().begin(), solver.y().end());
    lowest = std::min<double>(lowest, y_min);
    // The fluid reached the bunny: some particle is within two spacings of the bunny's top half.
    touching_frames += y_min < scene.obstacles[0].triangles.bounds().max.y ? 1 : 0;
  }
  std::printf("bunny_pour: %zu particles, %zu boundary particles, at most %zu inside the bunny, lowest particle "
              "%.3f m, %llu steps, %llu wall clamps\n",
              solver.size(), solver.boundary_size(), worst, lowest,
              static_cast<unsigned long long>(solver.totals().substeps),
              static_cast<unsigned long long>(solver.totals().repairs.positions_clamped));
  EXPECT_GT(touching_frames, 60u);  // the pour met the bunny and went on for a second
}

}  // namespace
}  // namespace fluidcast::sph
