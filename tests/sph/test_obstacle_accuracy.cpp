// The shipped bunny scene (label `accuracy`, release): no fluid particle inside the bunny at any
// frame of its first two seconds, and every solve within its target.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "mesh/triangle_mesh.hpp"
#include "sph/mesh_sampling.hpp"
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

/// Distance from p to triangle abc (Ericson 2005, "Real-Time Collision Detection", 5.1.5: the
/// closest point by the Voronoi regions of the vertices, edges and face).
double triangle_distance(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const auto sub = [](const Vec3f& u, const Vec3f& v) { return std::array<double, 3>{u.x - v.x, u.y - v.y, u.z - v.z}; };
  const auto dot = [](const std::array<double, 3>& u, const std::array<double, 3>& v) {
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  };
  const auto ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const auto at = [&](double v, double w) {  // |p - (a + v ab + w ac)|
    std::array<double, 3> d{};
    for (int k = 0; k < 3; ++k) d[static_cast<std::size_t>(k)] = ap[static_cast<std::size_t>(k)] - v * ab[static_cast<std::size_t>(k)] - w * ac[static_cast<std::size_t>(k)];
    return std::sqrt(dot(d, d));
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return at(0, 0);
  const auto bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return at(1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(d1 / (d1 - d3), 0);
  const auto cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return at(0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(0, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(1 - w, w);
  }
  const double denominator = 1 / (va + vb + vc);
  return at(vb * denominator, vc * denominator);
}

/// How far inside `mesh` a point that its inside test contains lies: the distance to its nearest triangle.
double depth_inside(const mesh::TriangleMesh& mesh, const Vec3f& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles)
    best = std::min(best, triangle_distance(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]));
  return best;
}

/// Particles over the bunny's footprint and above 0.1 m: fluid the bunny holds up.
std::size_t draped(const Solver& solver, const Box3f& bunny) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < solver.size(); ++i)
    count += solver.x()[i] > bunny.min.x && solver.x()[i] < bunny.max.x && solver.z()[i] > bunny.min.z &&
             solver.z()[i] < bunny.max.z && solver.y()[i] > 0.1f;
  return count;
}

/// The one repair these scenes are expected to need, and why: the pour's impact presses particles
/// through the wall particles, which push only with the fluid's extrapolated pressure (zero in the
/// thin splash), and the bouncing box puts them back; counted and printed, never hidden (the walls
/// issue replaces that wall model and makes these zero). No speed is ever cut and nothing is NaN.
void expect_only_wall_clamps(const Solver& solver, const std::string& what) {
  const auto& r = solver.totals().repairs;
  EXPECT_EQ(r.speed_limited, 0u) << what << ": speeds cut to the limit";
  EXPECT_EQ(r.non_finite, 0u) << what << ": NaN repaired";
  EXPECT_EQ(solver.totals().unconverged_solves, 0u) << what;
  std::printf("%s: %llu positions put back by the bouncing box (the expected wall-model repair)\n", what.c_str(),
              static_cast<unsigned long long>(r.positions_clamped));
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
  expect_only_wall_clamps(solver, "bunny_pour");
}

/// Share of the fluid on the bunny: within 1.5 spacings of its surface samples and over 3 spacings
/// above the floor (the pool around its feet touches it too).
double share_on(const Solver& solver, const std::vector<Vec3f>& samples, float spacing) {
  std::size_t on = 0;
  const float reach2 = 2.25f * spacing * spacing;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (solver.y()[i] < 3 * spacing) continue;
    for (const auto& s : samples) {
      const float dx = solver.x()[i] - s.x, dy = solver.y()[i] - s.y, dz = solver.z()[i] - s.z;
      if (dx * dx + dy * dy + dz * dz < reach2) {
        ++on;
        break;
      }
    }
  }
  return static_cast<double>(on) / static_cast<double>(solver.size());
}

// The three material scenes (the seed report's slime, mucus and milk): two seconds after the pour,
// the share of fluid left on the bunny follows the materials' adhesion and viscosity.
TEST(Materials, WhatStaysOnTheBunnyFollowsTheMaterial) {
  double share[3] = {};
  const char* names[3] = {"slime_bunny", "mucus_bunny", "milk_bunny"};
  for (int m = 0; m < 3; ++m) {
    const auto scene = scene::load_scene(names[m]);
    ASSERT_EQ(scene.obstacles.size(), 1u);
    const auto samples = sample_surface(scene.obstacles[0].triangles, scene.particle_spacing);
    const mesh::InsideTest inside(scene.obstacles[0].triangles);
    Solver solver(scene);
    // A centre inside the mesh is counted, and how deep it lies: a one-layer sheet sampled at dx
    // places the surface only to within half a spacing between its samples, so a particle resting
    // on the sheet can sit that far inside the triangles (an adhering one pressed into a hollow
    // does); fluid that got through falls into the empty bunny, far deeper. Entered: deeper than dx / 2.
    const double sheet_resolution = 0.5 * scene.particle_spacing;
    std::size_t unconverged = 0, touching = 0, entered = 0;
    double deepest = 0;
    for (int frame = 0; frame < 120; ++frame) {
      solver.advance_frame();
      unconverged += static_cast<std::size_t>(solver.last_frame_stats().unconverged_solves);
      for (std::size_t i = 0; i < solver.size(); ++i) {
        const Vec3f p{solver.x()[i], solver.y()[i], solver.z()[i]};
        if (!inside.contains(p)) continue;
        const double depth = depth_inside(scene.obstacles[0].triangles, p);
        deepest = std::max(deepest, depth);
        ++touching;
        entered += depth > sheet_resolution ? 1 : 0;
      }
    }
    share[m] = share_on(solver, samples, scene.particle_spacing);
    std::printf("%s: %.1f %% of the fluid on the bunny after 2 s; %zu particle-frames with the centre inside the "
                "triangles (deepest %.2f dx), %zu deeper than dx / 2, %zu unconverged solves, %llu wall clamps, "
                "%llu steps\n",
                names[m], 100 * share[m], touching, deepest / scene.particle_spacing, entered, unconverged,
                static_cast<unsigned long long>(solver.totals().repairs.positions_clamped),
                static_cast<unsigned long long>(solver.totals().substeps));
    EXPECT_EQ(entered, 0u) << names[m] << ": fluid through the bunny's sheet";
    EXPECT_EQ(unconverged, 0u) << names[m];
    expect_only_wall_clamps(solver, names[m]);
  }
  EXPECT_GT(share[0], share[1]);  // slime holds more than mucus (both adhere; slime is viscous)
  EXPECT_GT(share[1], share[2]);  // mucus more than milk (which does not adhere)
  EXPECT_LT(share[2], 0.01);      // milk leaves almost nothing
}

}  // namespace
}  // namespace fluidcast::sph
