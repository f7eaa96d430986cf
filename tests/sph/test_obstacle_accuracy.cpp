// The shipped bunny scene (label `accuracy`, release): no fluid particle inside the bunny at any
// frame of its first two seconds, and every solve within its target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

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

/// Particles over the bunny's footprint and above 0.1 m: fluid the bunny holds up.
std::size_t draped(const Solver& solver, const Box3f& bunny) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < solver.size(); ++i)
    count += solver.x()[i] > bunny.min.x && solver.x()[i] < bunny.max.x && solver.z()[i] > bunny.min.z &&
             solver.z()[i] < bunny.max.z && solver.y()[i] > 0.1f;
  return count;
}

TEST(Obstacles, TheShippedBunnyPourNeverPutsFluidInsideTheBunny) {
  const auto scene = scene::load_scene("bunny_pour");
  ASSERT_EQ(scene.obstacles.size(), 1u);
  std::vector<mesh::InsideTest> tests;
  for (const auto& o : scene.obstacles) tests.emplace_back(o.triangles);
  Solver solver(scene);
  EXPECT_GT(solver.boundary_size(), 0u);
  const Box3f bunny = scene.obstacles[0].triangles.bounds();
  std::size_t worst = 0, on_bunny = 0;
  for (int frame = 0; frame < 120; ++frame) {
    solver.advance_frame();
    const std::size_t inside = inside_obstacles(solver, tests);
    worst = std::max(worst, inside);
    EXPECT_EQ(inside, 0u) << "frame " << frame;
    EXPECT_EQ(solver.last_frame_stats().unconverged_solves, 0) << "frame " << frame;
    if (frame == 20) on_bunny = draped(solver, bunny);
  }
  // The same block with no bunny, at the same time.
  scene::Scene without = scene;
  without.obstacles.clear();
  Solver free_fall(without);
  for (int frame = 0; frame <= 20; ++frame) free_fall.advance_frame();
  const std::size_t on_nothing = draped(free_fall, bunny);
  std::printf("bunny_pour: %zu particles, %zu boundary particles, at most %zu inside the bunny, %zu draped over it "
              "at 0.35 s (%zu there without it), %llu steps, %llu wall clamps\n",
              solver.size(), solver.boundary_size(), worst, on_bunny, on_nothing,
              static_cast<unsigned long long>(solver.totals().substeps),
              static_cast<unsigned long long>(solver.totals().repairs.positions_clamped));
  // The bunny holds fluid up: far more of it over its footprint and above 0.1 m than when the
  // block falls onto the bare floor.
  EXPECT_GT(on_bunny, 3 * on_nothing + 50);
}

}  // namespace
}  // namespace fluidcast::sph
