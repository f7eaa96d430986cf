// Surface tension and adhesion (Akinci, Akinci & Teschner 2013; sph/forces/) under both solvers:
// a cube of fluid without gravity pulls itself into a sphere; adhesion holds fluid under an
// obstacle that it falls from without.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "mesh/triangle_mesh.hpp"
#include "sph/solver.hpp"
#include "surface/field_lattice.hpp"
#include "surface/marching_cubes.hpp"

namespace fluidcast::sph {
namespace {

/// Wadell's sphericity pi^(1/3) (6 V)^(2/3) / A of the fluid's surface: the metaball iso-surface
/// of the particles (radius one spacing, compact field, iso 0.25, as the shipped scenes draw),
/// extracted by the CPU reference marching cubes on a lattice of spacing / 4.
double sphericity(const Solver& solver, float spacing) {
  std::vector<surface::Metaball> balls;
  for (std::size_t i = 0; i < solver.size(); ++i) balls.push_back({solver.x()[i], solver.y()[i], solver.z()[i], spacing});
  const surface::FieldFunction field;
  const surface::Aabb domain{{0, 0, 0}, {1, 1, 1}};
  auto lattice = surface::FieldLattice::covering(balls, field, domain, static_cast<int>(4.0f / spacing));
  lattice.sample(balls, field);
  const auto mesh = surface::extract_isosurface(lattice, 0.25f);
  const double area = mesh.area(), volume = mesh.enclosed_volume();
  return std::cbrt(std::numbers::pi) * std::pow(6 * volume, 2.0 / 3.0) / area;
}

scene::Scene floating_cube(float gamma, scene::SolverKind solver) {
  scene::Scene s;
  s.name = "floating_cube";
  s.domain = {{0, 0, 0}, {1, 1, 1}};
  s.particle_spacing = 0.02f;
  s.blocks.push_back({{{0.4f, 0.4f, 0.4f}, {0.6f, 0.6f, 0.6f}}, {}});
  s.physics.gravity = {0, 0, 0};
  s.physics.surface_tension = gamma;
  s.physics.kinematic_viscosity = 1e-4f;
  s.solver = solver;
  return s;
}

/// Both solvers take the forces from the same units.
class BothSolvers : public ::testing::TestWithParam<scene::SolverKind> {};

std::string solver_name(const ::testing::TestParamInfo<scene::SolverKind>& info) {
  return info.param == scene::SolverKind::Dfsph ? "Dfsph" : "Wcsph";
}

TEST_P(BothSolvers, ACubeWithoutGravityPullsItselfIntoASphere) {
  const auto scene = floating_cube(1.0f, GetParam());
  Solver solver(scene);
  const double start = sphericity(solver, scene.particle_spacing);
  double end = start;
  for (int frame = 1; frame <= 120; ++frame) {
    solver.advance_frame();
    ASSERT_EQ(solver.last_frame_stats().unconverged_solves, 0) << frame;
    if (frame % 10 == 0) {
      end = sphericity(solver, scene.particle_spacing);
      std::printf("t %.2f s: sphericity %.4f, max speed %.3f m/s, %d steps\n", solver.time(), end,
                  solver.last_frame_stats().max_speed, solver.last_frame_stats().substeps);
    }
  }
  std::printf("sphericity %.4f at the start, %.4f after %.1f s\n", start, end, solver.time());
  // Cohesion and curvature forces are pairwise antisymmetric: the drop does not drift.
  double px = 0, py = 0, pz = 0, speed = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    px += solver.vx()[i];
    py += solver.vy()[i];
    pz += solver.vz()[i];
    speed += std::sqrt(double(solver.vx()[i]) * solver.vx()[i] + double(solver.vy()[i]) * solver.vy()[i] +
                       double(solver.vz()[i]) * solver.vz()[i]);
  }
  EXPECT_LT(std::sqrt(px * px + py * py + pz * pz), 1e-4 * speed);
  EXPECT_LT(start, 0.9);  // a cube: 0.806 for sharp edges, its metaball surface rounds them
  EXPECT_GE(end, 0.95);
  // Without surface tension the cube keeps its shape.
  Solver still(floating_cube(0.0f, GetParam()));
  for (int frame = 0; frame < 120; ++frame) still.advance_frame();
  EXPECT_LT(sphericity(still, scene.particle_spacing), 0.9);
}

/// A thin block of fluid under a slab obstacle near the top of a box, gravity pulling it down.
scene::Scene hanging_drop(float beta, scene::SolverKind solver) {
  scene::Scene s;
  s.name = "hanging_drop";
  s.domain = {{0, 0, 0}, {0.3f, 0.3f, 0.3f}};
  s.particle_spacing = 0.02f;
  s.blocks.push_back({{{0.09f, 0.2f, 0.09f}, {0.21f, 0.26f, 0.21f}}, {}});
  s.boundary.model = scene::BoundaryModel::BoundaryParticles;
  s.physics.surface_tension = 1.0f;
  s.physics.adhesion = beta;
  s.physics.kinematic_viscosity = 1e-4f;
  s.solver = solver;
  scene::Obstacle slab;
  slab.mesh = "slab";
  mesh::TriangleMesh box;
  const Vec3f lo{0.04f, 0.27f, 0.04f}, hi{0.26f, 0.295f, 0.26f};
  for (int c = 0; c < 8; ++c) box.vertices.push_back({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
  box.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  mesh::require_closed(box, "slab");
  slab.triangles = box;
  s.obstacles.push_back(slab);
  return s;
}

/// Particles within two spacings of the slab's underside after one second.
std::size_t still_hanging(float beta, scene::SolverKind solver_kind) {
  const auto scene = hanging_drop(beta, solver_kind);
  Solver solver(scene);
  for (int frame = 0; frame < 60; ++frame) {
    solver.advance_frame();
    EXPECT_EQ(solver.last_frame_stats().unconverged_solves, 0) << frame;
  }
  std::size_t count = 0;
  for (const float y : solver.y()) count += y > 0.27f - 2 * scene.particle_spacing;
  std::printf("adhesion %.1f: %zu of %zu particles still under the slab after 1 s\n", beta, count, solver.size());
  return count;
}

TEST_P(BothSolvers, AdhesionHoldsFluidUnderAnObstacleThatItFallsFromWithout) {
  // Measured under DFSPH: 2 of 108 particles still there after 1 s at beta 10, 47 at 30, 48 at
  // 50, 35 at 100 (the pull starts to tear the layer).
  const std::size_t without = still_hanging(0.0f, GetParam()), with = still_hanging(30.0f, GetParam());
  EXPECT_EQ(without, 0u);
  // Adhesion reaches one support radius (2 dx) from the sheet: it acts on the block's top layer
  // (6 x 6) directly. Under WCSPH it holds about that layer and no more (measured: 19 at beta 10,
  // 33 at 30, 36 at 50 and 100; its Tait pressure, clamped at zero, passes no pull to the layers
  // below, where DFSPH's solve keeps the block together): at least half of it must stay.
  EXPECT_GE(with, 18u);
  if (GetParam() == scene::SolverKind::Dfsph) {
    EXPECT_GT(with, 36u);  // more than the top layer
  }
}

INSTANTIATE_TEST_SUITE_P(Forces, BothSolvers, ::testing::Values(scene::SolverKind::Dfsph, scene::SolverKind::Wcsph),
                         solver_name);

}  // namespace
}  // namespace fluidcast::sph
