// Mesh obstacles in both solvers: a block of fluid dropped on a sphere obstacle never enters it,
// and without the obstacle the same fluid falls through where it stood (the test can tell).
#include <gtest/gtest.h>

#include <cmath>

#include "mesh/triangle_mesh.hpp"
#include "sph/solver.hpp"
#include "test_meshes.hpp"

namespace fluidcast::sph {
namespace {

scene::Scene sphere_drop(scene::SolverKind solver) {
  scene::Scene s;
  s.name = "sphere_drop";
  s.domain = {{0, 0, 0}, {0.4f, 0.4f, 0.4f}};
  s.particle_spacing = 0.02f;
  s.blocks.push_back({{{0.14f, 0.22f, 0.14f}, {0.26f, 0.3f, 0.26f}}, {}});
  s.boundary.model = scene::BoundaryModel::BoundaryParticles;
  s.solver = solver;
  s.physics.viscosity = 0.05f;
  scene::Obstacle o;
  o.mesh = "sphere";
  o.triangles = testing::icosphere(0.08f, 3, {0.2f, 0.1f, 0.2f});
  mesh::require_closed(o.triangles, "sphere");
  s.obstacles.push_back(o);
  return s;
}

/// The most particles inside the sphere's mesh over `frames` frames.
std::size_t most_inside(const scene::Scene& scene, const mesh::TriangleMesh& sphere, int frames) {
  Solver solver(scene);
  const mesh::InsideTest inside(sphere);
  std::size_t worst = 0;
  for (int f = 0; f < frames; ++f) {
    solver.advance_frame();
    std::size_t count = 0;
    for (std::size_t i = 0; i < solver.size(); ++i) count += inside.contains({solver.x()[i], solver.y()[i], solver.z()[i]});
    worst = std::max(worst, count);
  }
  return worst;
}

TEST(Obstacles, ASphereObstacleKeepsTheFluidOutInBothSolvers) {
  for (const auto kind : {scene::SolverKind::Dfsph, scene::SolverKind::Wcsph}) {
    SCOPED_TRACE(kind == scene::SolverKind::Dfsph ? "dfsph" : "wcsph");
    const auto scene = sphere_drop(kind);
    const auto sphere = scene.obstacles[0].triangles;
    {
      Solver solver(scene);
      // The sphere's sheet joins the walls' boundary particles: about its area / spacing^2 more.
      scene::Scene walls_only = scene;
      walls_only.obstacles.clear();
      const double added = static_cast<double>(solver.boundary_size() - Solver(walls_only).boundary_size());
      EXPECT_NEAR(added * 0.02 * 0.02 / sphere.area(), 1.0, 0.05);
    }
    EXPECT_EQ(most_inside(scene, sphere, 20), 0u);
    scene::Scene without = scene;
    without.obstacles.clear();
    EXPECT_GT(most_inside(without, sphere, 20), 10u);
  }
}

}  // namespace
}  // namespace fluidcast::sph
