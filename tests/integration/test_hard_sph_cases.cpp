// Hard cases for both solvers that no issue named: over-packed fluid, a domain a few particles
// wide, a very viscous fluid, a block dropped from high above. Every frame of every case must
// stay finite, with bounded speed and density (not "inside the domain": the bouncing box puts
// every particle back into it, whatever the physics did), and the guards' repairs (speed limit,
// NaN, bouncing box behind wall particles) are asserted from the solver's own counters: zero
// where the case must be stable, counted and reported where it is violent; the speed limit's
// counts are checked against the cuts the particles' speeds show. Each
// must-be-stable case is also run with its pressure switched off, and the same checks must then
// fail: they see the physics, not what a guard put back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../sph/sph_test_scenes.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sph {
namespace {

constexpr float kGravity = 9.81f;

/// The worst of one frame.
struct FrameExtremes {
  bool finite = true;
  double max_speed = 0;
  double max_density_ratio = 0;
  double mean_speed = 0;
  float max_x = 0;
};

FrameExtremes extremes_of(const Solver& solver) {
  FrameExtremes e;
  const double rho0 = solver.parameters().rest_density;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const float x = solver.x()[i], y = solver.y()[i], z = solver.z()[i];
    const float vx = solver.vx()[i], vy = solver.vy()[i], vz = solver.vz()[i];
    const float rho = solver.densities()[i];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(vx) || !std::isfinite(vy) ||
        !std::isfinite(vz) || !std::isfinite(rho) || !std::isfinite(solver.pressures()[i]))
      e.finite = false;
    const double speed = std::sqrt(double(vx) * vx + double(vy) * vy + double(vz) * vz);
    e.max_speed = std::max(e.max_speed, speed);
    e.mean_speed += speed;
    e.max_density_ratio = std::max(e.max_density_ratio, rho / rho0);
    e.max_x = std::max(e.max_x, x);
  }
  if (solver.size() > 0) e.mean_speed /= static_cast<double>(solver.size());
  return e;
}

/// Bounds one case must hold on every frame after `settle_frames` (density) or always (the rest).
struct Bounds {
  double max_speed = 0;
  double max_density_ratio = 0;
  int settle_frames = 0;
  /// A case that must be stable: no guard may act on any frame.
  bool no_repairs = true;
};

/// What one run did: its last frame and the repairs summed over its frames' stats.
struct RunResult {
  FrameExtremes last;
  Repairs repairs;
  std::uint64_t unconverged = 0;
  /// Frames whose stats carried an event (what the wire marks).
  int eventful_frames = 0;
  /// WCSPH: frames after which particles sat at the speed limit (cut in the frame's last step, as
  /// the state shows it, whatever the counters say).
  int frames_seen_cut = 0;
  /// The first bound a frame broke ("" when none did).
  std::string violation;
};

/// Runs `frames` frames and checks the bounds on each; stops at the first violation.
RunResult run_checked(Solver& solver, const scene::Scene& s, int frames, const Bounds& bounds) {
  RunResult run;
  for (int f = 0; f < frames && run.violation.empty(); ++f) {
    solver.advance_frame();
    run.last = extremes_of(solver);
    const auto& stats = solver.last_frame_stats();
    if (solver.solver_kind() == scene::SolverKind::Wcsph) {
      const std::size_t at_limit = testing::particles_at_speed_limit(solver);
      // Every cut the state shows is in the frame's count, and makes the frame eventful.
      EXPECT_GE(stats.repairs.speed_limited, at_limit) << s.name << " frame " << f + 1;
      if (at_limit > 0) {
        ++run.frames_seen_cut;
        EXPECT_TRUE(stats.eventful()) << s.name << " frame " << f + 1 << ": speeds cut, frame not marked";
      }
    }
    run.repairs += stats.repairs;
    run.unconverged += static_cast<std::uint64_t>(stats.unconverged_solves);
    run.eventful_frames += stats.eventful() ? 1 : 0;
    const std::string where = s.name + " frame " + std::to_string(f + 1) + " t=" + std::to_string(solver.time());
    if (!run.last.finite)
      run.violation = where + ": NaN or Inf in the state";
    else if (run.last.max_speed > bounds.max_speed)
      run.violation = where + ": speed " + std::to_string(run.last.max_speed) + " above " +
                      std::to_string(bounds.max_speed);
    else if (f >= bounds.settle_frames && run.last.max_density_ratio > bounds.max_density_ratio)
      run.violation = where + ": rho / rho0 " + std::to_string(run.last.max_density_ratio) + " above " +
                      std::to_string(bounds.max_density_ratio);
    else if (bounds.no_repairs && (stats.eventful()))
      run.violation = where + ": the guards acted (" + std::to_string(stats.repairs.speed_limited) + " speed cuts, " +
                      std::to_string(stats.repairs.non_finite) + " NaN, " +
                      std::to_string(stats.repairs.positions_clamped) + " wall clamps, " +
                      std::to_string(stats.unconverged_solves) + " unconverged solves)";
  }
  return run;
}

std::string solver_name(scene::SolverKind kind) { return kind == scene::SolverKind::Dfsph ? "dfsph" : "wcsph"; }

/// The built-in dam break made small: spacing 0.02 m, the given domain and one block, wall
/// particles, with `solver`. WCSPH runs with Monaghan alpha 0.5, the value the hydrostatic
/// accuracy test validates with wall particles (at the dam break's old 0.05 a resting column
/// leaks through them, docs/STABILITY.md); DFSPH as the dam break had it before 2026-12-23: no
/// viscosity, compression alone in the stopping error at 0.01 %, 100 iterations. (With the
/// shipped dam break's settings the high drop's splash puts 28 particles through the floor's wall
/// particles, and with the old ones at a 0.02 % target 38, which the bouncing box catches and
/// counts: docs/performance/scene.md, "2026-12-23, evening".)
scene::Scene small_scene(const std::string& name, Box3f domain, Box3f block, scene::SolverKind solver) {
  scene::Scene s = scene::load_scene("dam_break");
  s.solver = solver;
  s.name = name + "/" + solver_name(solver);
  s.particle_spacing = 0.02f;
  s.domain = domain;
  s.blocks = {scene::FluidBlock{block, {}}};
  s.frame_rate = 30.0f;
  // The settings these cases were written for (the walls issue moves them to the shipped ones):
  // WCSPH's artificial viscosity 0.5, none in DFSPH (which ignored alpha then).
  s.physics.viscosity = solver == scene::SolverKind::Wcsph ? 0.5f : 0.0f;
  s.physics.kinematic_viscosity = 0.0f;
  s.dfsph.over_pressure_weight = 0.0f;
  s.dfsph.max_density_error = 0.01f;
  s.dfsph.max_iterations = 100;
  return s;
}

/// The shipped dam break's physics, DFSPH solver block and walls, unchanged, in another domain
/// with one block (spacing 0.02 m, 30 frames/s).
scene::Scene shipped_small_scene(const std::string& name, Box3f domain, Box3f block) {
  scene::Scene s = scene::load_scene("dam_break");
  s.name = name + "/dfsph-shipped";
  s.particle_spacing = 0.02f;
  s.domain = domain;
  s.blocks = {scene::FluidBlock{block, {}}};
  s.frame_rate = 30.0f;
  return s;
}

/// The same scene with no pressure at all: the breakage each must-be-stable case has to catch.
scene::Scene without_pressure(scene::Scene s) {
  s.name += "/no-pressure";
  s.physics.speed_of_sound = 1e-3f;     // WCSPH: stiffness c^2, 1e-6 of the derived one...
  s.time_stepping.speed_limit = 1e3f;   // ...with a limit that does not hide the result
  s.time_stepping.max_time_step = 1e-3f;
  s.dfsph.min_iterations = 0;           // DFSPH: no solve at all
  s.dfsph.max_iterations = 0;
  s.dfsph.warm_start = false;
  s.dfsph.divergence_solve = false;
  return s;
}

double free_fall_speed(double height) { return std::sqrt(2.0 * kGravity * height); }

void print(const RunResult& run, const std::string& name) {
  if (!run.violation.empty()) std::printf("%s: %s\n", name.c_str(), run.violation.c_str());
  std::printf("%s: mean speed %.3f m/s, max %.3f m/s, max rho/rho0 %.3f; %llu speed cuts, %llu NaN, %llu wall "
              "clamps, %llu unconverged solves over %d eventful frames\n",
              name.c_str(), run.last.mean_speed, run.last.max_speed, run.last.max_density_ratio,
              static_cast<unsigned long long>(run.repairs.speed_limited),
              static_cast<unsigned long long>(run.repairs.non_finite),
              static_cast<unsigned long long>(run.repairs.positions_clamped),
              static_cast<unsigned long long>(run.unconverged), run.eventful_frames);
}

class HardSphCase : public ::testing::TestWithParam<scene::SolverKind> {};

TEST_P(HardSphCase, FluidPackedTwiceAsDenseAsRestSpreadsWithoutBlowingUp) {
  // Violent by construction: a cube of 6^3 particles at spacing dx / 2^(1/3), twice the rest
  // density inside, released at once.
  scene::Scene s = small_scene("packed_twice", {{0, 0, 0}, {0.3f, 0.3f, 0.3f}}, {{0, 0, 0}, {0, 0, 0}}, GetParam());
  s.blocks.clear();
  const float packed = s.particle_spacing / std::cbrt(2.0f);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i)
        s.particles.push_back({{0.1f + (static_cast<float>(i) + 0.5f) * packed, (static_cast<float>(j) + 0.5f) * packed,
                                0.1f + (static_cast<float>(k) + 0.5f) * packed},
                               {}});
  Solver solver(s, 1);
  // The set-up really is over-packed: the interior starts near 2 rho0.
  EXPECT_GT(extremes_of(solver).max_density_ratio, 1.7);
  const double c = GetParam() == scene::SolverKind::Wcsph ? solver.parameters().speed_of_sound : 10.0;
  Bounds bounds{c, 1.25, 5};
  bounds.no_repairs = false;
  const RunResult run = run_checked(solver, s, 15, bounds);
  print(run, s.name);
  EXPECT_EQ(run.violation, "");
  // What the solver did about it is counted, never hidden: no particle was lost, and WCSPH's
  // release at twice rho0 (a pressure of 2^7 - 1 Tait units) is cut to the speed of sound in the
  // first frame, where the stats say so; DFSPH's first solve may stop at its iteration limit.
  EXPECT_EQ(run.repairs.non_finite, 0u);
  if (GetParam() == scene::SolverKind::Wcsph) {
    // The cut is seen in the particles' speeds, not only in the counter: the cuts fall within the
    // first frame's steps, so a second run watches them step by step, and every cut it sees is
    // counted. (run_checked checks the same at the end of each frame, and that such a frame is
    // marked eventful.)
    Solver probe(s, 1);
    std::size_t seen = 0;
    for (int step = 0; step < 200 && seen == 0; ++step) {
      const std::uint64_t before = probe.totals().repairs.speed_limited;
      probe.advance_substep(1.0 / s.frame_rate);
      seen = testing::particles_at_speed_limit(probe);
      EXPECT_GE(probe.totals().repairs.speed_limited - before, seen) << "step " << step;
    }
    EXPECT_GT(seen, 0u) << "no particle was seen at the speed of sound";
    EXPECT_GT(run.repairs.speed_limited, 0u);
    EXPECT_GE(run.eventful_frames, run.frames_seen_cut);
    EXPECT_GT(run.eventful_frames, 0);
  } else {
    EXPECT_EQ(run.repairs.speed_limited, 0u) << "DFSPH has no speed limit";
  }
  // It expanded: after 0.5 s nothing is packed any more.
  EXPECT_LT(run.last.max_density_ratio, 1.25);
}

class HardSphNarrowShaft
    : public ::testing::TestWithParam<std::tuple<scene::SolverKind, scene::BoundaryModel>> {};

TEST_P(HardSphNarrowShaft, DomainThreeParticlesWideKeepsAColumnBounded) {
  // A column 3 x 10 x 3 particles in a shaft exactly 3 particles wide: must be stable. (DFSPH's
  // Jacobi solve diverged here, to NaN in the first frame, until it learnt to halve its step.)
  const auto [solver_kind, wall] = GetParam();
  scene::Scene s =
      small_scene("narrow_shaft", {{0, 0, 0}, {0.06f, 0.3f, 0.06f}}, {{0, 0, 0}, {0.06f, 0.2f, 0.06f}}, solver_kind);
  s.boundary.model = wall;
  const double limit = 0.5 * std::sqrt(2 * kGravity * 0.2) * 10;  // half the derived speed of sound
  for (const bool broken : {false, true}) {
    const scene::Scene run_scene = broken ? without_pressure(s) : s;
    Solver solver(run_scene, 1);
    ASSERT_EQ(solver.size(), 90u);
    const RunResult run = run_checked(solver, run_scene, 15, {limit, 1.3, 0});
    print(run, run_scene.name);
    if (broken) {
      EXPECT_NE(run.violation, "") << "without pressure the column must break a bound";
    } else {
      EXPECT_EQ(run.violation, "");
    }
  }
  // With a viscosity and the over-pressure weight (the values dam_break ships with since
  // 2026-12-23): DFSPH's Jacobi then diverges slowly, about 1.4x per iteration and never 1.5x in
  // one (NaN in the first frame at a 0.01 % target, 7.9 rho0 at 0.02 %), until the solve also
  // compared its error with the smallest one it had reached.
  scene::Scene viscous = s;
  viscous.physics.kinematic_viscosity = 0.003f;
  viscous.dfsph.over_pressure_weight = 0.5f;
  viscous.dfsph.max_density_error = 0.02f;
  viscous.dfsph.max_iterations = 1000;
  Solver solver(viscous, 1);
  const RunResult run = run_checked(solver, viscous, 15, {limit, 1.3, 0});
  print(run, viscous.name + "/viscous");
  EXPECT_EQ(run.violation, "");
}

INSTANTIATE_TEST_SUITE_P(BothSolversBothWalls, HardSphNarrowShaft,
                         ::testing::Combine(::testing::Values(scene::SolverKind::Wcsph, scene::SolverKind::Dfsph),
                                            ::testing::Values(scene::BoundaryModel::BouncingBox,
                                                              scene::BoundaryModel::BoundaryParticles)),
                         [](const auto& p) {
                           return solver_name(std::get<0>(p.param)) +
                                  (std::get<1>(p.param) == scene::BoundaryModel::BouncingBox ? "_bouncing_box"
                                                                                            : "_boundary_particles");
                         });

TEST_P(HardSphCase, VeryViscousFluidStaysBoundedAndFlowsSlowerThanWater) {
  // Must be stable, both fluids: the dam break next to a very viscous one (WCSPH: Monaghan
  // alpha 5, 10 x; DFSPH: nu = 0.05 m^2/s, about 50 000 x water's).
  const Box3f domain{{0, 0, 0}, {0.6f, 0.3f, 0.08f}};
  const Box3f column{{0, 0, 0}, {0.1f, 0.2f, 0.08f}};
  scene::Scene water = small_scene("dam_water", domain, column, GetParam());
  scene::Scene honey = water;
  honey.name = "dam_viscous/" + solver_name(GetParam());
  honey.physics.viscosity = 5.0f;
  honey.physics.kinematic_viscosity = 0.05f;
  const double v_fall = free_fall_speed(0.2);
  for (const bool broken : {false, true}) {
    const scene::Scene w_scene = broken ? without_pressure(water) : water;
    const scene::Scene h_scene = broken ? without_pressure(honey) : honey;
    Solver water_solver(w_scene, 1), honey_solver(h_scene, 1);
    const RunResult w = run_checked(water_solver, w_scene, 8, {2.0 * v_fall, 1.2, 0});
    const RunResult h = run_checked(honey_solver, h_scene, 8, {2.0 * v_fall, 1.2, 0});
    print(w, w_scene.name);
    print(h, h_scene.name);
    if (broken) {
      EXPECT_NE(w.violation, "") << "without pressure the water must break a bound";
      continue;
    }
    EXPECT_EQ(w.violation, "");
    EXPECT_EQ(h.violation, "");
    // After 0.27 s the viscous front is behind the water front, and it moves slower.
    EXPECT_LT(h.last.max_x, w.last.max_x);
    EXPECT_LT(h.last.mean_speed, w.last.mean_speed);
  }
}

TEST_P(HardSphCase, BlockDroppedFromHighAboveSurvivesTheImpact) {
  // A 0.1 m cube released 1 m above the floor: impact at about 4.6 m/s, then a layer thinner
  // than one particle spreads over the floor. DFSPH at the dam break's shipped settings.
  const Box3f domain{{0, 0, 0}, {0.4f, 1.2f, 0.4f}}, cube{{0.15f, 1.0f, 0.15f}, {0.25f, 1.1f, 0.25f}};
  const scene::Scene s = GetParam() == scene::SolverKind::Dfsph ? shipped_small_scene("high_drop", domain, cube)
                                                                : small_scene("high_drop", domain, cube, GetParam());
  const double v_impact = free_fall_speed(1.1);
  const bool wcsph = GetParam() == scene::SolverKind::Wcsph;
  for (const bool broken : {false, true}) {
    const scene::Scene run_scene = broken ? without_pressure(s) : s;
    Solver solver(run_scene, 1);
    const double c = 10 * free_fall_speed(1.1);  // the speed of sound WCSPH derives
    // 0.8 s: the fall takes 0.45 s, then the impact and the splash. Splash jets may outrun the
    // impact, but stay far from the speed of sound.
    Bounds bounds{0.5 * c, 1.3, 0};
    // WCSPH's wall particles push with the fluid's pressure, which is zero in a layer below rest
    // density: after the impact the bouncing box holds that layer on the floor (~1,560 clamps per
    // frame, measured), a defect of the WCSPH wall model that is counted here, not hidden.
    bounds.no_repairs = !wcsph;
    const RunResult run = run_checked(solver, run_scene, 24, bounds);
    print(run, run_scene.name);
    if (broken) {
      EXPECT_NE(run.violation, "") << "without pressure the impact must break a bound";
      continue;
    }
    EXPECT_EQ(run.violation, "");
    EXPECT_EQ(run.repairs.non_finite, 0u);
    EXPECT_EQ(run.repairs.speed_limited, 0u);
    if (wcsph) {
      EXPECT_GT(run.repairs.positions_clamped, 0u) << "the WCSPH wall defect is gone: make this case strict";
      EXPECT_GT(run.eventful_frames, 0);
    }
    // The splash spends its energy: on average the fluid is slower than at impact.
    EXPECT_LT(run.last.mean_speed, 0.5 * v_impact);
  }
}

/// The walls as they were before the clearance: the wall particles alone, at the CFL step. (The
/// step controller, dfsph.step_error_control, shortens the impact's steps; under it the wall
/// particles alone held the 1 m splashes and the corner jet too, 0 positions put back on
/// 2026-12-25, but not the sliding sheet.)
void without_the_clearance(scene::Scene& s) {
  s.boundary.clearance = 0.0f;
  s.dfsph.step_error_control = false;
  s.name += "/no-clearance";
}

// The walls' clearance (scene::Boundary::clearance, DFSPH): the splash of the 1 m drop at the
// shipped settings, for four values of the solver's Chebyshev rho, and a drop from 5 m (a 10 m/s
// impact). With the wall particles alone, a density constraint lets sparse fluid (a spreading
// layer, spray) reach a wall's face, and the last guard puts positions back: 92 / 3 / 10 / 3 for
// the four rho (measured 2026-12-25; the count is chaotic in the settings, but it is not zero for
// all of them). With the clearance, nothing crosses in any of them and nothing else is repaired.
TEST(HardSphWalls, TheClearanceHoldsSplashesThatWallParticlesAloneLetThrough) {
  const Box3f domain{{0, 0, 0}, {0.4f, 1.2f, 0.4f}}, cube{{0.15f, 1.0f, 0.15f}, {0.25f, 1.1f, 0.25f}};
  std::uint64_t leaked_without = 0;
  for (const float rho : {0.85f, 0.9f, 0.93f, 0.95f}) {
    for (const bool with_clearance : {true, false}) {
      scene::Scene s = shipped_small_scene("high_drop_rho" + std::to_string(rho).substr(0, 4), domain, cube);
      ASSERT_GT(s.boundary.clearance, 0.0f) << "the shipped walls have a clearance";
      s.dfsph.chebyshev_rho = rho;
      if (!with_clearance) without_the_clearance(s);
      Solver solver(s, 1);
      Bounds bounds{0.5 * 10 * free_fall_speed(1.1), 1.3, 0};
      bounds.no_repairs = with_clearance;
      const RunResult run = run_checked(solver, s, 24, bounds);
      print(run, s.name);
      if (with_clearance) {
        EXPECT_EQ(run.violation, "") << s.name;
        EXPECT_EQ(run.repairs.positions_clamped, 0u) << s.name;
      } else {
        leaked_without += run.repairs.positions_clamped;
      }
      EXPECT_EQ(run.repairs.speed_limited + run.repairs.non_finite + run.unconverged, 0u) << s.name;
    }
  }
  EXPECT_GT(leaked_without, 0u) << "the wall particles alone no longer leak: this case shows nothing";
  // From 5 m: 10 m/s at the floor, then the same spreading layer.
  const scene::Scene high = shipped_small_scene("drop_5m", {{0, 0, 0}, {0.4f, 5.2f, 0.4f}},
                                                {{0.15f, 5.0f, 0.15f}, {0.25f, 5.1f, 0.25f}});
  Solver solver(high, 1);
  Bounds bounds{0.5 * 10 * free_fall_speed(5.1), 1.3, 0};
  const RunResult run = run_checked(solver, high, 42, bounds);
  print(run, high.name);
  EXPECT_EQ(run.violation, "");
  EXPECT_LT(run.last.mean_speed, 0.5 * free_fall_speed(5.1)) << "the impact has not happened";
}

/// Runs `shipped` for `frames` with the walls' clearance and again with the wall particles alone
/// (clearance 0): with it, no violation, nothing put back and every solve converged; in both, no
/// speed cut and no NaN. Returns the positions the last guard put back without the clearance.
std::uint64_t leaks_without_the_clearance(const scene::Scene& shipped, int frames, double max_speed) {
  std::uint64_t leaked_without = 0;
  for (const bool with_clearance : {true, false}) {
    scene::Scene s = shipped;
    if (!with_clearance) without_the_clearance(s);
    Solver solver(s, 1);
    Bounds bounds{max_speed, 1.3, 0};
    bounds.no_repairs = with_clearance;
    const RunResult run = run_checked(solver, s, frames, bounds);
    print(run, s.name);
    if (with_clearance) {
      EXPECT_EQ(run.violation, "") << s.name;
      EXPECT_EQ(run.repairs.positions_clamped, 0u) << s.name;
      EXPECT_EQ(run.unconverged, 0u) << s.name;
    } else {
      leaked_without += run.repairs.positions_clamped;
    }
    EXPECT_EQ(run.repairs.speed_limited + run.repairs.non_finite, 0u) << s.name;
  }
  return leaked_without;
}

// A 10 m/s jet into a corner of three walls (DFSPH at the shipped settings): a 6 x 6 x 6 block
// 0.1 m from each wall, every particle at 10 m/s along the corner's diagonal, hits the corner
// in about 17 ms and splashes back along the three walls and edges. Nothing may cross a wall and
// nothing be repaired; with the wall particles alone (no clearance) the last guard must act,
// or the case shows nothing.
TEST(HardSphWalls, ATenMetrePerSecondJetIntoACornerStaysInside) {
  const float c = 10.0f / std::sqrt(3.0f);
  scene::Scene s = shipped_small_scene("corner_jet", {{0, 0, 0}, {0.4f, 0.4f, 0.4f}},
                                       {{0.1f, 0.1f, 0.1f}, {0.22f, 0.22f, 0.22f}});
  s.blocks[0].velocity = {-c, -c, -c};
  EXPECT_GT(leaks_without_the_clearance(s, 12, 3 * 10.0), 0u)
      << "the wall particles alone no longer leak: this case shows nothing";
}

// A sheet one particle thick sliding down a wall (DFSPH at the shipped settings): 1 x 15 x 10
// particles against the x = 0 wall, released from rest, fall 0.3 m along it onto the floor and
// spread. Sparse fluid at a wall is what a density constraint cannot hold off it. Nothing may
// cross a wall and nothing be repaired; without the clearance the case must show a leak.
TEST(HardSphWalls, AOneParticleSheetSlidingDownAWallStaysInside) {
  const scene::Scene s = shipped_small_scene("wall_sheet", {{0, 0, 0}, {0.4f, 0.7f, 0.2f}},
                                             {{0.0f, 0.3f, 0.0f}, {0.02f, 0.6f, 0.2f}});
  ASSERT_EQ(scene::generate_particles(s).positions.size(), 150u) << "one layer thick";
  EXPECT_GT(leaks_without_the_clearance(s, 24, 3 * free_fall_speed(0.6)), 0u)
      << "the wall particles alone no longer leak: this case shows nothing";
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, HardSphCase,
                         ::testing::Values(scene::SolverKind::Wcsph, scene::SolverKind::Dfsph),
                         [](const auto& p) { return solver_name(p.param); });

}  // namespace
}  // namespace fluidcast::sph
