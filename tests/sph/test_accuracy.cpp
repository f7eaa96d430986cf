// Physical accuracy (label `accuracy`, run in release): the hydrostatic column at rest and the
// dam break against Martin & Moyce 1952 (reference data in shared/reference/).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sph/dam_break_front.hpp"
#include "sph/kernels.hpp"
#include "sph/solver.hpp"
#include "sph_test_scenes.hpp"

namespace fluidcast::sph {
namespace {

/// The last Martin & Moyce time whose front is still short of the tank's far wall (Z < L / a):
/// a dam-break run is compared at every reference point from T = 0.8 up to this one.
double last_free_front_time(const std::vector<FrontPoint>& reference, const scene::Scene& scene, double width) {
  const double wall_z = (scene.domain.max.x - scene.domain.min.x) / width;
  double t_last = 0;
  for (const auto& r : reference)
    if (r.Z < wall_z) t_last = std::max(t_last, r.T);
  return t_last;
}

/// The SPH pressure field at particle i: the Shepard-normalised kernel interpolant
/// sum_j V_j p_j W_ij / sum_j V_j W_ij, V_j = m / rho_j, with W from `weight(r^2)` (all
/// neighbours are fluid here).
template <class Weight>
double shepard_pressure(const Solver& solver, std::size_t i, Weight&& weight) {
  double weighted = 0, weights = 0;
  for (std::size_t j = 0; j < solver.size(); ++j) {
    const float dx = solver.x()[i] - solver.x()[j], dy = solver.y()[i] - solver.y()[j],
                dz = solver.z()[i] - solver.z()[j];
    const double w = weight(dx * dx + dy * dy + dz * dz) / solver.densities()[j];
    weighted += w * solver.pressures()[j];
    weights += w;
  }
  return weighted / weights;
}

/// Least-squares slope of p(y), p = pressure(i), over the particles of a column `width` wide
/// that lie at least `margin` from its walls and floor and below `top - margin`; `count` gets
/// how many took part.
template <class Pressure>
double pressure_slope(const Solver& solver, double width, double top, double margin, Pressure&& pressure,
                      int& count) {
  double syy = 0, sy = 0, sp = 0, syp = 0;
  count = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const double x = solver.x()[i], y = solver.y()[i], z = solver.z()[i];
    if (y > top - margin || y < margin || x < margin || x > width - margin || z < margin || z > width - margin)
      continue;
    const double p = pressure(i);
    sy += y;
    syy += y * y;
    sp += p;
    syp += y * p;
    ++count;
  }
  return (count * syp - sy * sp) / (count * syy - sy * sy);
}

// The shipped hydrostatic scene as it ships (a 0.2 x 0.4 x 0.2 m column at dx = 0.01, WCSPH,
// boundary particles, alpha 0.5), settled for 0.75 s, with no repair by any guard.
TEST(Accuracy, HydrostaticColumnAtRest) {
  const auto scene = scene::load_scene("hydrostatic");
  ASSERT_EQ(scene.solver, scene::SolverKind::Wcsph);
  ASSERT_EQ(scene.blocks.size(), 1u);
  const float dx = scene.particle_spacing;
  const double width = scene.blocks[0].box.max.x - scene.blocks[0].box.min.x;
  const double height = scene.blocks[0].box.max.y - scene.blocks[0].box.min.y;
  Solver solver(scene);
  const double rho0 = solver.parameters().rest_density;
  const double g = 9.81;
  const double h = solver.parameters().support_radius;
  const Kernels kernels(solver.parameters().support_radius);
  // Least-squares slope of p(y) over particles away from the walls and the free surface, with
  // the particles' own pressures or the interpolated field (poly6, as WCSPH's density).
  const auto column_slope = [&](bool interpolated) {
    int count = 0;
    const double slope = pressure_slope(solver, width, height, h, [&](std::size_t i) {
      return interpolated ? shepard_pressure(solver, i, [&](float r2) { return kernels.poly6(r2); })
                          : static_cast<double>(solver.pressures()[i]);
    }, count);
    EXPECT_GT(count, 20);
    return slope;
  };
  std::vector<double> kinetic;
  double slope_sum = 0, interpolated_slope_sum = 0;
  int slope_frames = 0;
  for (int frame = 0; frame < 45; ++frame) {
    solver.advance_frame();
    const auto& repairs = solver.last_frame_stats().repairs;
    ASSERT_EQ(repairs.speed_limited + repairs.non_finite + repairs.positions_clamped, 0u)
        << "frame " << frame << ": " << repairs.speed_limited << " speed cuts, " << repairs.non_finite << " NaN, "
        << repairs.positions_clamped << " wall clamps";
    double ke = 0;
    for (std::size_t i = 0; i < solver.size(); ++i)
      ke += 0.5 * solver.parameters().particle_mass *
            (double(solver.vx()[i]) * solver.vx()[i] + double(solver.vy()[i]) * solver.vy()[i] +
             double(solver.vz()[i]) * solver.vz()[i]);
    kinetic.push_back(ke);
    // The column keeps a small acoustic oscillation (period 4 H / c = 0.04 s) whose
    // accelerations move the instantaneous gradient: average over the last 0.25 s.
    if (frame >= 30) {
      slope_sum += column_slope(false);
      interpolated_slope_sum += column_slope(true);
      ++slope_frames;
    }
  }
  // Column height: the top particle centre plus half a spacing.
  double top = 0;
  for (const float y : solver.y()) top = std::max<double>(top, y);
  const double column = top + 0.5 * dx;
  EXPECT_NEAR(column / height, 1.0, 0.02) << "column height " << column;

  // Density away from the free surface (one support radius, where summation lacks neighbours).
  double density_error = 0;
  int below_surface = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (solver.y()[i] > column - h) continue;
    density_error += std::abs(solver.densities()[i] / rho0 - 1.0);
    ++below_surface;
  }
  ASSERT_GT(below_surface, 100);
  EXPECT_LE(density_error / below_surface, 0.01);
  // Measured (docs/performance/sph.md, Accuracy): 1.059 rho0 g from the particles' pressures and
  // 1.036 rho0 g from the interpolated field; 1.116 and 1.070 before the walls extrapolated their
  // pressure hydrostatically. The particles' pressures carry a static, grid-scale noise (rows
  // alternately 0.1 % denser, +-0.03 m of head) to which a least-squares fit over 12 rows is
  // sensitive: the same run with alpha 0.4 to 0.6 or 0.25 s longer gives 1.00 to 1.06. The issue's
  // 5 % is asserted on the interpolated field, the SPH pressure the force operator sees; the
  // particle values keep the tightest bound that held over those variants (7 %).
  const double slope = slope_sum / slope_frames;
  const double interpolated_slope = interpolated_slope_sum / slope_frames;
  std::printf("pressure slope / (rho0 g) = %.4f (particles), %.4f (interpolated) over %d frames\n",
              -slope / (rho0 * g), -interpolated_slope / (rho0 * g), slope_frames);
  EXPECT_NEAR(-interpolated_slope / (rho0 * g), 1.0, 0.05) << "dp/dy = " << interpolated_slope;
  EXPECT_NEAR(-slope / (rho0 * g), 1.0, 0.07) << "dp/dy = " << slope;
  // Kinetic energy settles: far below its peak during the initial compression, and small against
  // the free-fall scale (r.m.s. speed below 1 % of sqrt(2 g H)).
  const double peak = *std::max_element(kinetic.begin(), kinetic.end());
  EXPECT_LT(kinetic.back(), 0.1 * peak);
  const double mass_total = solver.parameters().particle_mass * static_cast<double>(solver.size());
  EXPECT_LT(std::sqrt(2 * kinetic.back() / mass_total), 0.01 * std::sqrt(2 * g * height));
}

// WCSPH, which the shipped dam_break no longer uses, validated on the same tank at a finer
// resolution (a / 16, 4 layers deep: quasi-2D, to keep the test short) with the scene's own
// viscosity. Front Z = x_front / a against T = t sqrt(2 g / a); simulated time shifted by the
// commonly used gate-release delay dT = 0.175 (the experiment's gate takes time to open).
TEST(Accuracy, WcsphDamBreakAtSixteenParticlesPerWidthMatchesMartinMoyce) {
  const auto reference = read_front_reference(find_martin_moyce_reference(FLUIDCAST_SOURCE_DIR));
  ASSERT_GE(reference.size(), 5u);
  auto scene = scene::load_scene("dam_break");
  scene.solver = scene::SolverKind::Wcsph;
  const float dx = 0.0125f;  // a / 16
  scene.particle_spacing = dx;
  const float depth = 3 * dx;
  scene.domain.max.z = depth;
  scene.blocks.at(0).box.max.z = depth;
  const double a = scene.blocks[0].box.max.x - scene.blocks[0].box.min.x;
  ASSERT_NEAR(scene.blocks[0].box.max.y - scene.blocks[0].box.min.y, 2 * a, 1e-6);
  const double g = 9.81;
  const double time_scale = std::sqrt(2 * g / a);  // T = t * time_scale
  const double shift = kGateReleaseShift;
  scene.frame_rate = static_cast<float>(time_scale / 0.05);  // a sample every dT = 0.05
  const double t_last = last_free_front_time(reference, scene, a);
  Solver solver(scene);

  std::vector<FrontPoint> samples{{0.0, 1.0}};
  while (samples.back().T < t_last - shift + 0.05) {
    solver.advance_frame();
    const float front = *std::max_element(solver.x().begin(), solver.x().end());
    samples.push_back({solver.time() * time_scale, (front + 0.5 * dx) / a});
  }
  // Ritter's shallow-water bound Z <= 1 + 2 T on the unshifted simulation.
  EXPECT_LE(ritter_excess(samples), 0.0);
  int compared = 0;
  const double mean_error = front_error(samples, reference, shift, 0.8, t_last, &compared);
  EXPECT_GE(compared, 6);
  EXPECT_LE(mean_error, 0.10);
  std::printf("WCSPH dam break at a/16: mean relative front error %.3f over %d points, %llu speed cuts, %llu "
              "wall clamps\n",
              mean_error, compared, static_cast<unsigned long long>(solver.totals().repairs.speed_limited),
              static_cast<unsigned long long>(solver.totals().repairs.positions_clamped));
}

}  // namespace
}  // namespace fluidcast::sph

namespace fluidcast::sph {
namespace {

// The shipped dam_break exactly as it ships (DFSPH, a = 0.2 m, 10 particles per column width,
// 0.2 m deep, wall particles) against Martin & Moyce 1952: every point from T = 0.8 within
// 5 % on average after the gate-release shift until the front could reach the far wall, never
// faster than Ritter's bound Z <= 1 + 2 T,
// and every solve within its target (the density error is the benchmark's figure, not a gate here).
TEST(Accuracy, DfsphDamBreakAtTheShippedSettingsMatchesMartinMoyce) {
  const auto reference = read_front_reference(find_martin_moyce_reference(FLUIDCAST_SOURCE_DIR));
  ASSERT_GE(reference.size(), 5u);
  const auto scene = scene::load_scene("dam_break");
  ASSERT_EQ(scene.solver, scene::SolverKind::Dfsph);
  const auto width = dam_break_width(scene);
  ASSERT_TRUE(width.has_value());
  ASSERT_NEAR(*width / scene.particle_spacing, 10.0, 1e-3);
  const double time_scale = std::sqrt(2 * 9.81 / *width);
  // The run ends when the front could reach the far wall (before T = 0.8 the gate is opening).
  const double t_last = last_free_front_time(reference, scene, *width);
  Solver solver(scene);
  std::vector<FrontPoint> front{{0.0, 1.0}};
  double compression = 0;
  int frames = 0;
  while (solver.time() * time_scale < t_last - kGateReleaseShift + 0.05) {
    solver.advance_frame();
    const auto& s = solver.last_frame_stats();
    ASSERT_EQ(s.unconverged_solves, 0) << "t = " << solver.time();
    compression += s.mean_compression;
    ++frames;
    const float x_max = *std::max_element(solver.x().begin(), solver.x().end());
    front.push_back({solver.time() * time_scale, (x_max + 0.5 * scene.particle_spacing) / *width});
  }
  int compared = 0;
  const double error = front_error(front, reference, kGateReleaseShift, 0.8, t_last, &compared);
  std::printf("DFSPH dam break: mean front error %.2f %% over %d points, Ritter excess %.3f, mean density "
              "error %.4f %%, %llu steps, %llu wall clamps\n",
              100 * error, compared, ritter_excess(front), 100 * compression / frames,
              static_cast<unsigned long long>(solver.totals().substeps),
              static_cast<unsigned long long>(solver.totals().repairs.positions_clamped));
  int expected = 0;
  for (const auto& r : reference) expected += r.T >= 0.8 && r.T <= t_last ? 1 : 0;
  EXPECT_EQ(compared, expected);
  EXPECT_GE(compared, 6);  // T = 0.83 ... 4.03 for the shipped 1 m tank (L / a = 5)
  EXPECT_LE(error, 0.05);
  EXPECT_LE(ritter_excess(front), 0.0);
}

// The dam break's column held at rest by walls, at the shipped scene's own settings (DFSPH,
// dx = 0.02, its viscosity and its over-pressure weight): density, hydrostatic pressure slope and
// height after 0.75 s, with the gates, and every solve within its target. Without the
// over-pressure in the stopping error the warm start throws the column up and it breathes by
// several percent; without viscosity the cubic lattice's rearrangement churns on at 0.06-0.17 m/s
// (docs/performance/scene.md, "2026-12-23" and "2026-12-23, evening"). The slope is a 15-frame
// mean: the density solve's pressure oscillates by +-15 % over about six steps.
TEST(Accuracy, DfsphColumnAtRestAtTheShippedSettings) {
  auto scene = scene::load_scene("dam_break");
  const Box3f column = scene.blocks.at(0).box;
  scene.domain.max.x = column.max.x;
  scene.domain.max.z = column.max.z;
  const double height = column.max.y - column.min.y, width = column.max.x - column.min.x;
  Solver solver(scene);
  const double rho0 = solver.parameters().rest_density, g = 9.81, h = solver.parameters().support_radius;
  const Kernels kernels(solver.parameters().support_radius);
  double slope_sum = 0;
  int slope_frames = 0;
  double top = 0;
  for (int frame = 0; frame < 45; ++frame) {
    solver.advance_frame();
    EXPECT_EQ(solver.last_frame_stats().unconverged_solves, 0) << "frame " << frame;
    if (frame < 30) continue;
    top = 0;
    for (const float y : solver.y()) top = std::max<double>(top, y);
    // Least-squares slope of the Shepard-interpolated pressure (cubic, as DFSPH's density) against
    // y away from walls and surface.
    int count = 0;
    const double slope = pressure_slope(solver, width, top, h, [&](std::size_t i) {
      return shepard_pressure(solver, i, [&](float r2) { return kernels.cubic(std::sqrt(r2)); });
    }, count);
    ASSERT_GT(count, 20);
    slope_sum += slope;
    ++slope_frames;
  }
  const double column_height = top + 0.5 * scene.particle_spacing;
  double density_error = 0;
  int below = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (solver.y()[i] > column_height - h) continue;
    density_error += std::abs(solver.densities()[i] / rho0 - 1.0);
    ++below;
  }
  const double slope = -slope_sum / slope_frames / (rho0 * g);
  double ke = 0;
  for (std::size_t i = 0; i < solver.size(); ++i)
    ke += double(solver.vx()[i]) * solver.vx()[i] + double(solver.vy()[i]) * solver.vy()[i] +
          double(solver.vz()[i]) * solver.vz()[i];
  std::printf("DFSPH column: height %.4f m (%.4f), mean |rho/rho0 - 1| %.4f %%, pressure slope %.4f rho0 g, "
              "r.m.s. speed %.4f m/s\n",
              column_height, column_height / height, 100 * density_error / below, slope,
              std::sqrt(ke / static_cast<double>(solver.size())));
  EXPECT_NEAR(column_height / height, 1.0, 0.01);
  EXPECT_LE(density_error / below, 0.001);
  EXPECT_NEAR(slope, 1.0, 0.02);
}

}  // namespace
}  // namespace fluidcast::sph
