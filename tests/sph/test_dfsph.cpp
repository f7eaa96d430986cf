// The divergence-free solver: momentum conservation, thread determinism, the solves' own
// contracts (targets met, pressure never negative, walls hold), the scene keys, and agreement
// with WCSPH on a gentle case.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "scene/scene.hpp"
#include "sph/boundary_particles.hpp"
#include "sph/column_at_rest.hpp"
#include "sph/dfsph_step.hpp"
#include "sph/fluid_parameters.hpp"
#include "sph/solver.hpp"
#include "sph_test_scenes.hpp"

namespace fluidcast::sph {
namespace {

using testing::box_scene;

scene::Scene dfsph(scene::Scene s) {
  s.solver = scene::SolverKind::Dfsph;
  return s;
}


// Without gravity and walls, every pressure, viscosity and XSPH term is a pair term with
// opposite signs for i and j: total momentum stays. A lattice block at rest density with random
// velocities makes the solves work hard on every step (a one-sided term would drift). (A
// compressed start, as the WCSPH test uses, is no test here: DFSPH removes the compression within
// one step, which at 0.1 ms steps throws the particles apart at tens of m/s.)
TEST(Dfsph, MomentumConservedWithoutGravityAndWalls) {
  auto scene = dfsph(box_scene({{-1, -1, -1}, {1, 1, 1}}, 0.02f));
  scene.physics.gravity = {0, 0, 0};
  scene.physics.kinematic_viscosity = 1e-4f;
  scene.physics.xsph = 0.05f;
  testing::add_moving_block(scene, 0.02f);
  Solver solver(scene, 1);
  const auto p0 = testing::total_momentum(solver);
  const double norm = std::sqrt(p0[0] * p0[0] + p0[1] * p0[1] + p0[2] * p0[2]);
  ASSERT_GT(norm, 0.0);
  double max_pressure = 0;
  // How close any particle came to a wall (the box at +-1 m), over every step: the bouncing box
  // has no count here (its contacts are the wall model, Solver::substep), so the state says it.
  double nearest_wall = 1.0;
  for (int step = 0; step < 1000; ++step) {
    solver.advance_substep(1e-4);
    for (const float p : solver.pressures()) max_pressure = std::max<double>(max_pressure, p);
    for (std::size_t i = 0; i < solver.size(); ++i)
      for (const float c : {solver.x()[i], solver.y()[i], solver.z()[i]})
        nearest_wall = std::min(nearest_wall, 1.0 - std::abs(static_cast<double>(c)));
  }
  const auto p1 = testing::total_momentum(solver);
  const double drift = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                                 (p1[2] - p0[2]) * (p1[2] - p0[2]));
  EXPECT_LE(drift / norm, 1e-6) << "p0 (" << p0[0] << ", " << p0[1] << ", " << p0[2] << ") p1 (" << p1[0]
                                << ", " << p1[1] << ", " << p1[2] << ")";
  EXPECT_GT(nearest_wall, solver.parameters().support_radius) << "the fluid came within a support radius of a wall";
  EXPECT_GT(max_pressure, 100.0) << "the solves pushed";
  EXPECT_GE(solver.totals().divergence_iterations, 1000u);
}

// 10 x 20 x 6 = 1200 particles, above the size where the loops go parallel, with wall particles.
scene::Scene small_dam_break() {
  auto scene = dfsph(box_scene({{0, 0, 0}, {0.4f, 0.3f, 0.06f}}, 0.01f));
  scene.blocks.push_back({{{0, 0, 0}, {0.1f, 0.2f, 0.06f}}, {}});
  scene.boundary.model = scene::BoundaryModel::BoundaryParticles;
  scene.physics.kinematic_viscosity = 1e-4f;
  return scene;
}

TEST(Dfsph, BitIdenticalForOneAndTwoThreads) {
  const auto scene = small_dam_break();
  Solver one(scene, 1), two(scene, 2);
  ASSERT_GT(one.size(), 1024u);
  for (int frame = 0; frame < 12; ++frame) {
    one.advance_frame();
    two.advance_frame();
    ASSERT_EQ(one.last_frame_stats().density_iterations, two.last_frame_stats().density_iterations);
    ASSERT_EQ(one.last_frame_stats().divergence_iterations, two.last_frame_stats().divergence_iterations);
  }
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.x().data(), two.x().data(), one.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.y().data(), two.y().data(), one.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.vz().data(), two.vz().data(), one.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.pressures().data(), two.pressures().data(), one.size() * sizeof(float)));
  // It moved: the column collapsed along x.
  EXPECT_GT(*std::max_element(one.x().begin(), one.x().end()), 0.15f);
}

// The solves' contracts on a collapsing column: every solve reaches its target within the
// iteration limit, the pressure grows with depth (the solve projects it onto p >= 0, so "never
// negative" would test nothing; a column that held its weight by anything but its pressure, or
// a solve that pushed the wrong particles, would fail), the walls hold the fluid (no particle
// needs the bouncing box, which counts behind wall particles), and the density stays within the
// target's order.
TEST(Dfsph, SolvesMeetTheirTargetsAndTheWallsHold) {
  auto scene = small_dam_break();
  Solver solver(scene, 0);
  double worst_compression = 0;
  for (int frame = 0; frame < 20; ++frame) {
    solver.advance_frame();
    const auto& s = solver.last_frame_stats();
    EXPECT_EQ(s.unconverged_solves, 0) << "frame " << frame;
    EXPECT_LE(s.density_error, 1e-4) << "frame " << frame;
    EXPECT_GE(s.density_iterations, 2 * s.substeps) << "at least two iterations per solve";
    worst_compression = std::max(worst_compression, s.mean_compression);
    // The bottom layer (y below 2 spacings) against the rest: the fluid's weight rests on it, so
    // its mean pressure is above the mean of the fluid above it (hydrostatic pressure, linear in
    // depth, would give it about twice that; the collapsing column measures 1.4-4.3 x).
    double bottom = 0, above = 0;
    std::size_t n_bottom = 0, n_above = 0;
    for (std::size_t i = 0; i < solver.size(); ++i) {
      const double p = solver.pressures()[i];
      if (solver.y()[i] < 2 * scene.particle_spacing) {
        bottom += p;
        ++n_bottom;
      } else {
        above += p;
        ++n_above;
      }
    }
    ASSERT_GT(n_bottom, 0u);
    ASSERT_GT(n_above, 0u);
    EXPECT_GT(bottom / static_cast<double>(n_bottom), above / static_cast<double>(n_above))
        << "frame " << frame << ": the bottom layer carries no more pressure than the fluid above it";
    std::printf("frame %d: mean pressure bottom %.1f, above %.1f\n", frame, bottom / static_cast<double>(n_bottom),
                  above / static_cast<double>(n_above));
  }
  EXPECT_EQ(solver.totals().repairs.positions_clamped, 0u);
  EXPECT_LT(worst_compression, 1e-3);
}

// The explicit viscosity has its own stability limit, dt <= 0.125 h^2 / nu: a very viscous
// fluid takes smaller steps than the CFL step, and with them stays bounded.
TEST(Dfsph, ViscousFluidStepsWithinTheViscousLimit) {
  auto scene = small_dam_break();
  scene.physics.kinematic_viscosity = 0.05f;
  Solver solver(scene, 0);
  const double h = solver.parameters().smoothing_length;
  const double limit = 0.125 * h * h / 0.05;
  ASSERT_LT(limit, scene.dfsph.max_time_step) << "the case must be limited by viscosity";
  for (int frame = 0; frame < 4; ++frame) {
    solver.advance_frame();
    const auto& s = solver.last_frame_stats();
    EXPECT_LE(s.max_dt, limit * (1 + 1e-6)) << "frame " << frame;
    EXPECT_FALSE(s.eventful()) << "frame " << frame;
    // Bounded by the dam break's own scale, Ritter's front speed 2 sqrt(g H) (without the limit it
    // steps 0.005 s, 20 x the limit, and reaches 8 m/s in the first frame).
    EXPECT_LT(s.max_speed, 2 * std::sqrt(9.81 * 0.2)) << "frame " << frame;
  }
}

// A layer at rest (8 layers, 0.08 m, dx 0.01, walls of boundary particles): each solver holds it
// at the height its pressure model gives, on every frame after the column tests' settling time
// of 0.5 s. The height is 2 x the particles' mean y (exactly the block's 0.08 m on the initial lattice): the
// top 5 % that this test used to average are free-surface particles that jump by a third of a
// spacing as the surface settles, more than the 1 % compared. DFSPH is incompressible to its
// density target: within the column gate's 1 % of 0.08 m. WCSPH's Tait fluid is compressed by
// its own weight: delta rho / rho0 = gamma g d / c^2 at depth d to first order, so the layer
// is shorter by gamma g H / (2 c^2) (1.76 % at c = 10 sqrt(2 g H)): within 1 % of that height.
TEST(Dfsph, BothSolversHoldARestingLayerAtTheHeightTheirPressureGives) {
  auto scene = box_scene({{0, 0, 0}, {0.2f, 0.2f, 0.06f}}, 0.01f);
  const double rest_height = 0.08;
  scene.blocks.push_back({{{0, 0, 0}, {0.2f, static_cast<float>(rest_height), 0.06f}}, {}});
  scene.boundary.model = scene::BoundaryModel::BoundaryParticles;
  // Water, with each solver's own artificial viscosity (scene::Physics::viscosity unset).
  scene.physics.kinematic_viscosity = 1e-6f;
  const auto height = [](const Solver& s) {
    double sum = 0;
    for (const float y : s.y()) sum += y;
    return 2 * sum / static_cast<double>(s.size());
  };
  Solver wcsph(scene, 0), dfsph_solver(dfsph(scene), 0);
  EXPECT_NEAR(height(wcsph), rest_height, 1e-6);
  const auto& p = wcsph.parameters();
  const double c2 = double(p.speed_of_sound) * p.speed_of_sound;
  const double tait_height = rest_height * (1 - p.tait_exponent * 9.81 * rest_height / (2 * c2));
  double hw_worst = 0, hd_worst = 0;
  for (int frame = 1; frame <= 60; ++frame) {
    wcsph.advance_frame();
    dfsph_solver.advance_frame();
    if (frame < 30) continue;
    const double hw = height(wcsph) / tait_height - 1, hd = height(dfsph_solver) / rest_height - 1;
    EXPECT_LE(std::abs(hd), 0.01) << "DFSPH, frame " << frame;
    EXPECT_LE(std::abs(hw), 0.01) << "WCSPH, frame " << frame;
    hw_worst = std::max(hw_worst, std::abs(hw));
    hd_worst = std::max(hd_worst, std::abs(hd));
  }
  std::printf("layer height after 0.5 s: DFSPH within %.3f %% of 0.08 m; WCSPH within %.3f %% of its Tait height "
              "%.5f m (c %.2f m/s)\n",
              100 * hd_worst, 100 * hw_worst, tait_height, p.speed_of_sound);
}

// A warm start that pushes harder than the column's weight (three times hydrostatic, as the step
// that stopped a falling column leaves it): counting compression alone, the first solve stops as
// soon as the floor's layer is no longer compressed, the pushed-apart column above shows no error,
// and the column is thrown up. Counting half the over-pressure (dam_break's weight), the solve
// lowers the pressure before it stops and the column stays at its height. (Here the first solve
// spends its 1000 iterations, counted as unconverged: the Jacobi step lowers a pressure a quarter
// step at a time, and three times hydrostatic is far from the answer.)
TEST(Dfsph, OverPressureWeightLowersAWarmStartThatPushesTheFluidApart) {
  auto scene = dfsph(box_scene({{0, 0, 0}, {0.1f, 0.3f, 0.06f}}, 0.01f));
  const float height = 0.2f;
  scene.blocks.push_back({{{0, 0, 0}, {0.1f, height, 0.06f}}, {}});
  scene.boundary.model = scene::BoundaryModel::BoundaryParticles;
  scene.dfsph.max_iterations = 1000;
  struct Outcome {
    int first_iterations;
    double mean_kappa, top;
  };
  const auto run = [&](float weight) {
    scene.dfsph.over_pressure_weight = weight;
    Solver solver(scene, 1);
    auto& p = solver.particles();
    for (std::size_t i = 0; i < p.size(); ++i) p.kappa_density[i] = 3.0f * 9.81f * (height - p.y[i]);
    solver.advance_substep(0.004);
    Outcome out{static_cast<int>(solver.totals().density_iterations), 0.0, 0.0};
    for (const float k : solver.particles().kappa_density) out.mean_kappa += k;
    out.mean_kappa /= static_cast<double>(solver.size());
    for (int frame = 0; frame < 6; ++frame) solver.advance_frame();
    for (const float y : solver.y()) out.top = std::max<double>(out.top, y + 0.005);
    return out;
  };
  const Outcome compression_only = run(0.0f), weighted = run(0.5f);
  std::printf("first solve: %d / %d iterations, mean kappa %.3f / %.3f (hydrostatic %.3f); top after 0.1 s "
              "%.4f / %.4f m (H = %.2f)\n",
              compression_only.first_iterations, weighted.first_iterations, compression_only.mean_kappa,
              weighted.mean_kappa, 9.81 * height / 2, compression_only.top, weighted.top, height);
  EXPECT_GT(weighted.first_iterations, compression_only.first_iterations);
  EXPECT_LT(weighted.mean_kappa, compression_only.mean_kappa);
  EXPECT_GT(compression_only.top, 1.05 * height) << "the warm start no longer throws the column up";
  EXPECT_NEAR(weighted.top, height, 0.01 * height);
}

// The density solve's target is a bound on its prediction; what a user sees is the density the
// fluid has after the step. On the shipped dam break the linear prediction leaves frames whose
// mean compression is three times the 0.02 % target (0.0635 % over the first second): a particle
// moving half a spacing in a step is compressed by more than its kernel gradient says. With the
// nonlinear prediction every frame ends within the target, and nothing is repaired.
TEST(Dfsph, TheNonlinearPredictionEndsEveryFrameOfTheDamBreakWithinTheTarget) {
  auto scene = scene::load_scene("dam_break");
  ASSERT_FALSE(scene.dfsph.nonlinear_prediction) << "the shipped scene now predicts nonlinearly: test it as shipped";
  // The predictions alone, at the CFL step (the step controller would shorten the linear one's).
  scene.dfsph.step_error_control = false;
  const auto worst = [&](bool nonlinear) {
    scene.dfsph.nonlinear_prediction = nonlinear;
    Solver solver(scene, 1);
    double worst_frame = 0;
    while (solver.time() < 0.5) {
      solver.advance_frame();
      worst_frame = std::max(worst_frame, solver.last_frame_stats().mean_compression);
    }
    const auto& r = solver.totals().repairs;
    EXPECT_EQ(r.speed_limited + r.non_finite + r.positions_clamped, 0u) << (nonlinear ? "nonlinear" : "linear");
    EXPECT_EQ(solver.totals().unconverged_solves, 0u);
    return worst_frame;
  };
  const double linear = worst(false), nonlinear = worst(true);
  const double target = 0.01 * scene.dfsph.max_density_error;
  std::printf("worst frame's mean compression over 0.5 s: linear %.4f %%, nonlinear %.4f %% (target %.3f %%)\n",
              100 * linear, 100 * nonlinear, 100 * target);
  EXPECT_LE(nonlinear, target);
  EXPECT_LT(nonlinear, 0.5 * linear);
}

// The controller's law on densities set by hand (no solve ran, so the prediction it compares
// with is zero), with a CFL step of 2 ms (the maximum step, at rest): a step of 2 ms that left the
// fluid compressed by 1.5x the target limits the next to 0.9 sqrt(1/1.5) = 0.73 of its length;
// one just under the target lifts the limit past the CFL step; one far over is cut to half the
// CFL step and no further. Off, or with the bouncing box as the walls, nothing limits the step.
TEST(Dfsph, TheStepControllerScalesTheNextStepByTheSquareRootOfTargetOverRemainder) {
  FluidParameters p;
  p.max_density_error = 1.0e-4f;
  p.dfsph_max_time_step = 0.002f;
  p.step_error_control = true;
  const BoundaryParticles walls({{0, 0, 0}, {0.1f, 0.1f, 0.1f}}, 0.02f, 1, 1.0f, 0.04f);
  DfsphStep step(p, &walls);
  ParticleSet particles;
  particles.resize(4, false);
  // Two particles at rest density, two compressed by 3e-4: a mean compression of 1.5e-4.
  particles.density = {1000.0f, 1000.0f, 1000.3f, 1000.3f};
  EXPECT_NEAR(step.limit_next_step(particles, 0.002f), 1.5e-4, 1e-6);
  bool limited = false;
  EXPECT_NEAR(step.time_step(particles, &limited), 0.9 * std::sqrt(1 / 1.5) * 0.002, 1e-6);
  EXPECT_TRUE(limited);
  particles.density = {1000.0f, 1000.0f, 1000.18f, 1000.18f};  // 0.9e-4: under the target
  step.limit_next_step(particles, 0.002f);
  EXPECT_NEAR(step.time_step(particles, &limited), 0.002, 1e-9);
  EXPECT_FALSE(limited);
  particles.density.assign(4, 1010.0f);  // 100x the target: 0.09, cut to the floor
  step.limit_next_step(particles, 0.002f);
  EXPECT_NEAR(step.time_step(particles, &limited), 0.001, 1e-9);
  EXPECT_TRUE(limited);
  step.reset();
  EXPECT_NEAR(step.time_step(particles, &limited), 0.002, 1e-9);
  EXPECT_FALSE(limited);
  DfsphStep bouncing_box(p, nullptr);
  EXPECT_EQ(bouncing_box.limit_next_step(particles, 0.002f), 0.0);
  EXPECT_NEAR(bouncing_box.time_step(particles, &limited), 0.002, 1e-9);
  p.step_error_control = false;
  DfsphStep uncontrolled(p, &walls);
  EXPECT_EQ(uncontrolled.limit_next_step(particles, 0.002f), 0.0);
  EXPECT_NEAR(uncontrolled.time_step(particles, &limited), 0.002, 1e-9);
  EXPECT_FALSE(limited);
}

// The step controller (dfsph.step_error_control, on in the shipped dam break): the linear density
// prediction the solve meets its target on leaves the fluid more compressed than the target after
// fast steps (the floor impact). Shortening the step after each one that missed by more than the
// target holds the mean of the dam break's first second's frames at 0.011 %, the density gate of
// the validated-accuracy issue (SPlisHSPlasH 2.16 DFSPH on this scene at its 0.01 % target:
// 0.0103 %), which the CFL step alone misses, and takes the worst frame to within 1.1x the target
// (measured 2026-12-25: 0.0107 % and 0.0211 %, against 0.0130 % and 0.0635 %).
TEST(Dfsph, TheStepControllerHoldsTheDamBreaksFramesAtTheDensityGate) {
  auto scene = scene::load_scene("dam_break");
  ASSERT_TRUE(scene.dfsph.step_error_control) << "the shipped dam break no longer controls its step: test it as shipped";
  struct Run {
    double worst = 0, mean = 0;
    std::uint64_t limited = 0;
  };
  const auto run = [&](bool controlled) {
    scene.dfsph.step_error_control = controlled;
    Solver solver(scene, 1);
    Run r;
    int frames = 0;
    while (solver.time() < 1.0) {
      solver.advance_frame();
      r.worst = std::max(r.worst, solver.last_frame_stats().mean_compression);
      r.mean += solver.last_frame_stats().mean_compression;
      ++frames;
    }
    r.mean /= frames;
    r.limited = solver.totals().error_limited_steps;
    const auto& t = solver.totals();
    EXPECT_EQ(t.repairs.speed_limited + t.repairs.non_finite + t.repairs.positions_clamped, 0u);
    EXPECT_EQ(t.unconverged_solves, 0u);
    std::printf("dam break, 1 s, step control %s: frames' mean compression %.4f %%, worst %.4f %%, %llu of %llu "
                "steps shortened by it\n",
                controlled ? "on " : "off", 100 * r.mean, 100 * r.worst, static_cast<unsigned long long>(r.limited),
                static_cast<unsigned long long>(t.substeps));
    return r;
  };
  const Run controlled = run(true), uncontrolled = run(false);
  const double target = 0.01 * scene.dfsph.max_density_error;
  EXPECT_LE(controlled.mean, 0.00011);
  EXPECT_LE(controlled.worst, 1.1 * target);
  EXPECT_GT(controlled.limited, 0u);
  EXPECT_GT(uncontrolled.mean, 0.00011) << "the CFL step alone now meets the gate: the controller is not needed";
  EXPECT_GT(uncontrolled.worst, 2 * target);
  EXPECT_EQ(uncontrolled.limited, 0u);
}

TEST(Dfsph, SceneKeysChooseTheSolverAndItsSettings) {
  const auto scene = scene::parse_scene(R"({
    "domain": { "min": [0,0,0], "max": [1,1,1] },
    "solver": "dfsph",
    "dfsph": { "cfl_number": 0.3, "min_time_step": 1e-5, "max_time_step": 0.002, "max_density_error": 0.05,
               "max_divergence_error": 0.5, "min_iterations": 3, "max_iterations": 50,
               "divergence_solve": false, "warm_start": false, "over_pressure_weight": 0.25,
               "chebyshev_rho": 0.5, "hydrostatic_start": false, "nonlinear_prediction": true,
               "step_error_control": true },
    "physics": { "kinematic_viscosity": 1e-5 } })", "keys.json");
  EXPECT_EQ(scene.solver, scene::SolverKind::Dfsph);
  EXPECT_FLOAT_EQ(scene.dfsph.cfl_number, 0.3f);
  EXPECT_EQ(scene.dfsph.min_iterations, 3u);
  EXPECT_EQ(scene.dfsph.max_iterations, 50u);
  EXPECT_FALSE(scene.dfsph.divergence_solve);
  EXPECT_FALSE(scene.dfsph.warm_start);
  const auto p = FluidParameters::from_scene(scene, {}, {});
  EXPECT_FLOAT_EQ(p.max_density_error, 0.0005f);  // percent -> fraction
  EXPECT_FLOAT_EQ(p.max_divergence_error, 0.005f);
  EXPECT_FLOAT_EQ(p.dfsph_max_time_step, 0.002f);
  EXPECT_FLOAT_EQ(p.kinematic_viscosity, 1e-5f);
  EXPECT_FLOAT_EQ(p.over_pressure_weight, 0.25f);
  EXPECT_FLOAT_EQ(p.chebyshev_rho, 0.5f);
  EXPECT_FLOAT_EQ(scene::DfsphSettings{}.chebyshev_rho, 0.95f);  // the default: accelerated
  EXPECT_FALSE(p.hydrostatic_start);
  EXPECT_TRUE(scene::DfsphSettings{}.hydrostatic_start);  // the default: from hydrostatics
  EXPECT_TRUE(p.nonlinear_prediction);
  EXPECT_FALSE(scene::DfsphSettings{}.nonlinear_prediction);  // the default: linear
  EXPECT_TRUE(p.step_error_control);
  EXPECT_FALSE(scene::DfsphSettings{}.step_error_control);  // the default: the CFL step alone
  // DFSPH's mass comes from the cubic spline, so a lattice has rho0 under its kernel.
  EXPECT_FLOAT_EQ(p.particle_mass, FluidParameters::lattice_particle_mass_cubic(1000, 0.02f, 0.04f));
  for (const char* bad : {R"("solver": "sph")", R"("dfsph": { "cfl_number": 0 })",
                          R"("dfsph": { "min_iterations": 5, "max_iterations": 4 })",
                          R"("dfsph": { "warm_start": 1 })", R"("dfsph": { "max_time_step": 1e-6, "min_time_step": 1e-4 })",
                          R"("dfsph": { "over_pressure_weight": 1.5 })", R"("dfsph": { "over_pressure_weight": -0.1 })",
                          R"("dfsph": { "chebyshev_rho": 0.999 })", R"("dfsph": { "chebyshev_rho": -0.5 })",
                          R"("dfsph": { "typo": 1 })"}) {
    const std::string text = std::string(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, )") + bad + "}";
    EXPECT_THROW((void)scene::parse_scene(text, "bad.json"), scene::SceneError) << bad;
  }
}

// The built-in dam break is the DFSPH scene; a scene without the key stays WCSPH.
TEST(Dfsph, ShippedDamBreakUsesIt) {
  EXPECT_EQ(scene::load_scene("dam_break").solver, scene::SolverKind::Dfsph);
  EXPECT_EQ(box_scene({{0, 0, 0}, {1, 1, 1}}, 0.02f).solver, scene::SolverKind::Wcsph);
}


// The dam break's column at rest (20 layers, walls all round): started from hydrostatics
// (DfsphSettings::hydrostatic_start, shipped), the first frame's density solves only correct the
// start, where from zero they build the whole hydrostatic pressure a layer an iteration. Measured
// 2026-12-25: 10 iterations in the first frame against 93 (at a/20: 68 against 358; at a/40, 80
// layers, the solve from zero spent its 1,000-iteration limit and the column threw itself up).
TEST(Dfsph, AHydrostaticStartSparesADeepColumnsFirstSolve) {
  const auto shipped = scene::load_scene("dam_break");
  ASSERT_TRUE(shipped.dfsph.hydrostatic_start);
  std::uint64_t first_frame[2] = {0, 0};
  double speed[2] = {0, 0};
  for (const bool hydrostatic : {false, true}) {
    auto dam_break = shipped;
    dam_break.dfsph.hydrostatic_start = hydrostatic;
    Solver solver(column_at_rest(dam_break, 10));
    solver.advance_frame();
    EXPECT_EQ(solver.last_frame_stats().unconverged_solves, 0) << hydrostatic;
    first_frame[hydrostatic] = solver.totals().density_iterations;
    speed[hydrostatic] = solver.last_frame_stats().max_speed;
  }
  std::printf("first frame: density iterations from zero %llu, from hydrostatics %llu; fastest particle %.4f and "
              "%.4f m/s\n",
              static_cast<unsigned long long>(first_frame[0]), static_cast<unsigned long long>(first_frame[1]), speed[0],
              speed[1]);
  EXPECT_LE(3 * first_frame[1], first_frame[0]);
  // The start does not throw the column: it moves no particle faster than a hundredth of the
  // free-fall speed over the column's height (0.4 m), which the start from zero does (measured
  // 0.038 m/s: the column sags until its pressure is built).
  EXPECT_LT(speed[1], 0.01 * std::sqrt(2 * 9.81 * 0.4));
}

}  // namespace
}  // namespace fluidcast::sph
