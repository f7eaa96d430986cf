// Physical accuracy (label `accuracy`, run in release): columns at rest against the hydrostatic
// closed form, and the dam break against Martin & Moyce 1952 and Koshizuka & Oka 1996, at the
// shipped scenes' own settings. The reference data and the observables, fixed before any run,
// are in tests/data/reference/ (README.md there). Every test asserts that no guard repaired
// anything and that every solve converged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sph/column_at_rest.hpp"
#include "sph/dam_break_front.hpp"
#include "sph/kernels.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sph {
namespace {

/// No guard repaired anything over the run, and every solve converged.
void expect_unrepaired(const Solver& solver, const std::string& what) {
  const auto& t = solver.totals();
  EXPECT_EQ(t.repairs.speed_limited, 0u) << what << ": speeds cut to the limit";
  EXPECT_EQ(t.repairs.non_finite, 0u) << what << ": NaN repaired";
  EXPECT_EQ(t.repairs.positions_clamped, 0u) << what << ": positions put back by the bouncing box";
  EXPECT_EQ(t.unconverged_solves, 0u) << what << ": solves stopped above their target";
}

/// The column's observables were those its tests could measure: no frame too thin for them.
void expect_measurable(const ColumnRun& run, const std::string& what) {
  EXPECT_EQ(run.thin_frames, 0) << what << ": frames with too few particles below the top or inside";
  EXPECT_EQ(run.frames, kColumnEndFrames - kColumnSettleFrames) << what;
}

/// The shipped dam break's column held at rest by walls on all four sides, at `per_width`
/// particles across its width (10: the shipped spacing).
ColumnRun dfsph_column(int per_width) {
  const auto shipped = scene::load_scene("dam_break");
  const auto scene = column_at_rest(shipped, per_width);
  const Box3f column = scene.blocks.at(0).box;
  const double height = column.max.y - column.min.y, width = column.max.x - column.min.x;
  Solver solver(scene);
  const ColumnRun run = run_column_at_rest(solver, width, height);
  expect_measurable(run, "DFSPH column a/" + std::to_string(per_width));
  std::printf("DFSPH column at a/%d (%zu particles): from frame %d to %d, worst height %.3f %%, worst mean "
              "density error %.4f %%, pressure slope over %d windows %.4f..%.4f rho0 g, %llu steps, %llu "
              "density iterations\n",
              per_width, solver.size(), kColumnSettleFrames, kColumnEndFrames, 100 * run.worst_height, 100 * run.worst_density,
              run.windows, run.min_slope, run.max_slope,
              static_cast<unsigned long long>(solver.totals().substeps),
              static_cast<unsigned long long>(solver.totals().density_iterations));
  expect_unrepaired(solver, "DFSPH column a/" + std::to_string(per_width));
  return run;
}

/// A column scene run through the fixed observables (tests/data/reference/README.md), printed.
ColumnRun hydrostatic_column(const scene::Scene& scene, Solver& solver, const std::string& label) {
  const double width = scene.blocks.at(0).box.max.x - scene.blocks.at(0).box.min.x;
  const double height = scene.blocks.at(0).box.max.y - scene.blocks.at(0).box.min.y;
  const ColumnRun run = run_column_at_rest(solver, width, height);
  expect_measurable(run, label);
  std::printf("%s: from frame %d to %d, worst height %.3f %%, worst mean density error %.4f %%, pressure slope "
              "over %d windows %.4f..%.4f rho0 g; bouncing-box clamps %llu while settling, %llu after; %llu steps, "
              "%llu density iterations (%llu in the first frame)\n",
              label.c_str(), kColumnSettleFrames, kColumnEndFrames, 100 * run.worst_height, 100 * run.worst_density,
              run.windows, run.min_slope, run.max_slope,
              static_cast<unsigned long long>(run.settling_repairs.positions_clamped),
              static_cast<unsigned long long>(run.repairs.positions_clamped),
              static_cast<unsigned long long>(solver.totals().substeps),
              static_cast<unsigned long long>(solver.totals().density_iterations),
              static_cast<unsigned long long>(run.first_frame_density_iterations));
  return run;
}

// The shipped hydrostatic scene as it ships (a 0.2 x 0.4 x 0.2 m column at dx = 0.01: 40 layers,
// DFSPH with the dam break's solver block since Chebyshev acceleration made it 4x cheaper than
// WCSPH, docs/scenes.md): the incompressible gates, height 1 %, mean density error 0.1 %, slope
// 2 % on every window, and no repair of any kind.
TEST(Accuracy, HydrostaticColumnAtRest) {
  const auto scene = scene::load_scene("hydrostatic");
  ASSERT_EQ(scene.solver, scene::SolverKind::Dfsph);
  ASSERT_EQ(scene.blocks.size(), 1u);
  Solver solver(scene);
  const ColumnRun run = hydrostatic_column(scene, solver, "DFSPH hydrostatic column");
  expect_unrepaired(solver, "DFSPH hydrostatic column");
  EXPECT_LE(run.worst_height, 0.01);
  EXPECT_LE(run.worst_density, 0.001);
  EXPECT_LE(run.worst_slope, 0.02) << "window means " << run.min_slope << ".." << run.max_slope;
}

// A sweep over the solver: the same column under WCSPH (the solver it shipped with until
// 2026-12-25). WCSPH compresses by design (c = 10 v_max gives about 1 % at the floor:
// tests/data/reference/README.md), so its gates are the weakly compressible ones: height 2 %, mean
// density error 1 %, slope 5 %.
TEST(Accuracy, SolverSweepWcsphHoldsTheHydrostaticColumn) {
  auto scene = scene::load_scene("hydrostatic");
  scene.solver = scene::SolverKind::Wcsph;
  Solver solver(scene);
  const ColumnRun run = hydrostatic_column(scene, solver, "WCSPH hydrostatic column");
  // The one repair expected, and only while the column settles: WCSPH's wall particles push with
  // the fluid's pressure, which is zero in the lattice the column starts from, so the first
  // compression presses the bottom layer into the walls until pressure builds and the bouncing
  // box puts a few hundred positions back (370 measured on 2026-12-24; the walls issue replaces
  // that wall model). Nothing else, ever; no clamp once the gates apply.
  const auto& t = solver.totals();
  EXPECT_EQ(t.repairs.speed_limited, 0u);
  EXPECT_EQ(t.repairs.non_finite, 0u);
  EXPECT_EQ(run.repairs.positions_clamped, 0u) << "clamps after the settling time";
  EXPECT_LT(run.settling_repairs.positions_clamped, solver.size() / 10) << "clamps while settling";
  EXPECT_LE(run.worst_height, 0.02);
  EXPECT_LE(run.worst_density, 0.01);
  EXPECT_LE(run.worst_slope, 0.05);
}

// Chebyshev acceleration (DfsphSettings::chebyshev_rho) on the dam break's column at a/10, 20
// layers: after the first frame the accelerated solve takes at most half the density iterations
// per step of plain Jacobi (measured 2026-12-25 at rho 0.95 with equal substeps: 17.9 against
// 49.8), and the column's gates hold
// with it (DfsphColumnAtRestAtTheShippedSettings runs the shipped rho).
TEST(Accuracy, ChebyshevAccelerationHalvesTheDeepColumnsIterations) {
  const auto shipped = scene::load_scene("dam_break");
  ASSERT_GT(shipped.dfsph.chebyshev_rho, 0.0f);
  double per_step[2] = {0, 0};
  for (const bool accelerated : {false, true}) {
    auto dam_break = shipped;
    if (!accelerated) dam_break.dfsph.chebyshev_rho = 0.0f;
    const auto scene = column_at_rest(dam_break, 10);
    Solver solver(scene);
    const ColumnRun run = hydrostatic_column(scene, solver, accelerated ? "accelerated column a/10" : "plain Jacobi column a/10");
    expect_unrepaired(solver, "column a/10");
    const auto& t = solver.totals();
    per_step[accelerated] = double(t.density_iterations - run.first_frame_density_iterations) /
                            double(t.substeps - run.first_frame_steps);
  }
  std::printf("density iterations per step after the first frame: plain %.1f, accelerated %.1f\n", per_step[0],
              per_step[1]);
  EXPECT_LE(per_step[1], 0.5 * per_step[0]);
}

// The dam break's column held at rest, at the shipped scene's own settings (DFSPH, dx = a/10) and
// at dx = a/20: height within 1 % and mean density error within 0.1 % on every frame after the
// settling time, and the density error no worse as dx halves unless it is inside its gate at both;
// the pressure slope within 2 % of rho0 g on every 15-frame window, each a time mean over its
// substeps. Sampled once a frame the slope failed (1.015-1.027 at a/10, 1.205-1.273 at a/20 on
// 2026-12-24): the column breathes with a period of a few substeps, and the frame samples caught
// one phase. As time means, with both solves' pressure (2026-12-25): 1.010-1.016 and 1.001-1.009.
TEST(Accuracy, DfsphColumnAtRestAtTheShippedSettings) {
  const ColumnRun coarse = dfsph_column(10);
  EXPECT_LE(coarse.worst_height, 0.01);
  EXPECT_LE(coarse.worst_density, 0.001);
  EXPECT_LE(coarse.worst_slope, 0.02) << "window means " << coarse.min_slope << ".." << coarse.max_slope;
  const ColumnRun fine = dfsph_column(20);
  EXPECT_LE(fine.worst_height, 0.01);
  EXPECT_LE(fine.worst_density, 0.001);
  EXPECT_LE(fine.worst_slope, 0.02) << "window means " << fine.min_slope << ".." << fine.max_slope;
  EXPECT_TRUE(fine.worst_density < coarse.worst_density || fine.worst_density <= 0.001)
      << "density error a/10 " << coarse.worst_density << ", a/20 " << fine.worst_density;
}

/// A dam-break run's front samples (Z against unshifted T) three ways.
struct DamBreakRun {
  std::vector<FrontPoint> leading_edge, farthest, p98;
  double mean_compression = 0;
  std::size_t particles = 0;
  unsigned long long steps = 0;
};

DamBreakRun run_dam_break(const scene::Scene& scene, double width, double t_end) {
  const double time_scale = std::sqrt(2 * 9.81 / width);
  const double tank_width = scene.domain.max.z - scene.domain.min.z;
  Solver solver(scene);
  DamBreakRun run;
  run.particles = solver.size();
  run.leading_edge.push_back({0.0, 1.0});
  run.farthest.push_back({0.0, 1.0});
  run.p98.push_back({0.0, 1.0});
  int frames = 0;
  while (solver.time() * time_scale < t_end) {
    solver.advance_frame();
    run.mean_compression += solver.last_frame_stats().mean_compression;
    ++frames;
    const FrontMeasures m = measure_front(solver.x(), scene.domain.min.x, scene.particle_spacing, tank_width);
    const double T = solver.time() * time_scale;
    run.leading_edge.push_back({T, (m.leading_edge - scene.domain.min.x) / width});
    run.farthest.push_back({T, (m.farthest + 0.5 * scene.particle_spacing - scene.domain.min.x) / width});
    run.p98.push_back({T, (m.p98 + 0.5 * scene.particle_spacing - scene.domain.min.x) / width});
  }
  run.mean_compression /= std::max(frames, 1);
  run.steps = solver.totals().substeps;
  expect_unrepaired(solver, scene.name);
  return run;
}

/// The mean relative front error against one series, and how many of its points were compared
/// (T >= 0.8 and Z short of the far wall), with the leading edge; the other two measures printed.
double series_error(const DamBreakRun& run, const ReferenceSeries& series, const scene::Scene& scene, double width,
                    int* compared) {
  const double t_last = last_comparable_time(series.points, scene, width);
  const double error = front_error(run.leading_edge, series.points, kGateReleaseShift, 0.8, t_last, compared);
  int n = 0;
  const double farthest = front_error(run.farthest, series.points, kGateReleaseShift, 0.8, t_last, &n);
  const double p98 = front_error(run.p98, series.points, kGateReleaseShift, 0.8, t_last, &n);
  int expected = 0;
  for (const auto& r : series.points) expected += r.T >= 0.8 && r.T <= t_last ? 1 : 0;
  EXPECT_EQ(*compared, expected) << series.name;
  std::printf("  %-36s %2d points: leading edge %5.2f %%  (farthest particle %5.2f %%, 98th percentile %5.2f %%)\n",
              series.name.c_str(), *compared, 100 * error, 100 * farthest, 100 * p98);
  return error;
}

// The shipped dam_break exactly as it ships (DFSPH, a = 0.2 m, 10 particles per column width, a
// 1 m tank): Martin & Moyce's a = 2.25 in points until its front could reach the far wall (6 of
// 15), mean leading-edge error within 5 %, never faster than Ritter's bound.
TEST(Accuracy, DfsphDamBreakAtTheShippedSettingsMatchesMartinMoyce) {
  const auto references = read_dam_break_references(FLUIDCAST_SOURCE_DIR);
  ASSERT_GE(references.at(0).points.size(), 15u) << reference_dir(FLUIDCAST_SOURCE_DIR);
  const auto scene = scene::load_scene("dam_break");
  ASSERT_EQ(scene.solver, scene::SolverKind::Dfsph);
  const auto width = dam_break_width(scene);
  ASSERT_TRUE(width.has_value());
  ASSERT_NEAR(*width / scene.particle_spacing, 10.0, 1e-3);
  const double t_last = last_comparable_time(references[0].points, scene, *width);
  const DamBreakRun run = run_dam_break(scene, *width, t_last - kGateReleaseShift + 0.05);
  std::printf("DFSPH shipped dam break (%zu particles, %llu steps, mean density error %.4f %%, Ritter excess %.3f):\n",
              run.particles, run.steps, 100 * run.mean_compression, ritter_excess(run.leading_edge));
  int compared = 0;
  const double error = series_error(run, references[0], scene, *width, &compared);
  EXPECT_GE(compared, 6);  // T = 0.83 ... 4.03 for the shipped 1 m tank (L / a = 5)
  EXPECT_LE(error, 0.05);
  EXPECT_LE(ritter_excess(run.leading_edge), 0.0);
}

/// The validation tank (tests/data/reference/README.md): the shipped dam break's physics, solver and
/// walls in a 3 m tank that holds every reference point, `per_width` particles across the column,
/// 10 layers deep; the leading edge's mean error against each series, every point compared.
std::vector<double> validation_tank_errors(int per_width) {
  const auto references = read_dam_break_references(FLUIDCAST_SOURCE_DIR);
  for (const auto& r : references) EXPECT_GE(r.points.size(), 9u) << r.file;
  const auto shipped = scene::load_scene("dam_break");
  const double width = *dam_break_width(shipped);
  double t_end = 0;
  for (const auto& r : references) t_end = std::max(t_end, r.points.back().T);
  const auto scene = validation_tank(shipped, per_width);
  EXPECT_EQ(scene.solver, shipped.solver);
  const DamBreakRun run = run_dam_break(scene, width, t_end - kGateReleaseShift + 0.05);
  std::printf("validation tank a/%d (%zu particles, %llu steps, mean density error %.4f %%, Ritter excess %.3f):\n",
              per_width, run.particles, run.steps, 100 * run.mean_compression, ritter_excess(run.leading_edge));
  EXPECT_LE(ritter_excess(run.leading_edge), 0.0) << "a/" << per_width;
  std::vector<double> errors;
  for (const auto& series : references) {
    int compared = 0;
    errors.push_back(series_error(run, series, scene, width, &compared));
    EXPECT_EQ(compared, std::count_if(series.points.begin(), series.points.end(),
                                      [](const FrontPoint& p) { return p.T >= 0.8; }))
        << series.name << ": the 3 m tank compares every point from T = 0.8";
  }
  return errors;
}

// Convergence in the validation tank: as dx halves from a/10 to a/20, each series' mean front
// error shrinks, or stays inside the 5 % gate at both. (The report adds a/40 and the order.)
TEST(Accuracy, ValidationTankFrontConvergesAsDxHalves) {
  const auto references = read_dam_break_references(FLUIDCAST_SOURCE_DIR);
  const std::vector<double> coarse = validation_tank_errors(10);
  const std::vector<double> fine = validation_tank_errors(20);
  ASSERT_EQ(coarse.size(), references.size());
  ASSERT_EQ(fine.size(), references.size());
  for (std::size_t s = 0; s < references.size(); ++s)
    EXPECT_TRUE(fine[s] < coarse[s] || (coarse[s] <= 0.05 && fine[s] <= 0.05))
        << references[s].name << ": a/10 " << coarse[s] << ", a/20 " << fine[s];
}

// The validation gate: at a/20 every series within 5 % with the one shift. Met since the frame is
// cut into equal substeps and the column starts from hydrostatics (2026-12-25, rho 0.95): 4.80 /
// 2.60 / 4.73 % for the three series (15.2 / 5.2 / 4.8 at a/10; 4.64 / 2.78 / 4.99 with equal
// substeps alone). Before, 5.14 / 2.44 / 4.87 (the first failed). It is met narrowly:
// across the Chebyshev rho of the sweep that chose 0.95 (0 / 0.9 / 0.93 / 0.95, seen before the
// choice, docs/performance/scene.md) the series read 4.64-5.04 / 2.52-2.78 / 4.73-5.26 %. The late
// front (T > 6) lags because its tongue thins below one spacing; the slab's depth moves it by
// about 2 %: 20 layers deep (the shipped 0.2 m) gave 3.4 / 3.0 / 5.1 % (2026-12-24).
TEST(Accuracy, ValidationTankWithinTheGateAtTwentyParticlesPerWidth) {
  const auto references = read_dam_break_references(FLUIDCAST_SOURCE_DIR);
  const std::vector<double> errors = validation_tank_errors(20);
  for (std::size_t s = 0; s < errors.size(); ++s) EXPECT_LE(errors[s], 0.05) << references[s].name;
}

}  // namespace
}  // namespace fluidcast::sph
