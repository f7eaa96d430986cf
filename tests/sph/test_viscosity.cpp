// DFSPH's viscosity, explicit and implicit (Weiler et al. 2018), against the Navier-Stokes closed
// form for a quadratic shear: v_x = a (y - y0)^2 is divergence-free, needs no pressure, and gains
// dv_x/dt = nu d2v_x/dy2 = 2 nu a everywhere. The implicit solve stays exact at ten times the
// explicit solve's stable step.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>

#include "sph/solver.hpp"

namespace fluidcast::sph {
namespace {

constexpr float kSpacing = 0.02f, kSide = 0.4f, kA = 10.0f;  // v_x = a (y - y0)^2, a in 1/(m s)

scene::Scene sheared_block(float nu, bool implicit, float max_step, float frame_rate = 100) {
  scene::Scene s;
  s.name = "sheared_block";
  s.domain = {{0, 0, 0}, {1, 1, 1}};
  s.particle_spacing = kSpacing;
  const float lo = 0.5f - kSide / 2, hi = 0.5f + kSide / 2;
  s.blocks.push_back({{{lo, lo, lo}, {hi, hi, hi}}, {}});
  const auto cells = static_cast<int>(kSide / kSpacing + 0.5f);
  // The block's lattice as explicit particles, each with its own velocity.
  s.blocks.clear();
  for (int k = 0; k < cells; ++k)
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i) {
        const Vec3f p{lo + (static_cast<float>(i) + 0.5f) * kSpacing, lo + (static_cast<float>(j) + 0.5f) * kSpacing,
                      lo + (static_cast<float>(k) + 0.5f) * kSpacing};
        s.particles.push_back({p, {kA * (p.y - 0.5f) * (p.y - 0.5f), 0, 0}});
      }
  s.physics.gravity = {0, 0, 0};
  s.physics.kinematic_viscosity = nu;
  s.physics.implicit_viscosity = implicit;
  s.solver = scene::SolverKind::Dfsph;
  s.dfsph.max_time_step = max_step;
  s.dfsph.min_time_step = std::min(1e-4f, max_step);
  s.frame_rate = frame_rate;
  return s;
}

/// The mean gain of v_x over the closed form's initial value, divided by the elapsed time, over
/// the particles at least two support radii inside the block (where the kernel sees no surface).
double measured_acceleration(const scene::Scene& scene, int frames, int* substeps, float margin_supports = 2.0f) {
  Solver solver(scene);
  for (int f = 0; f < frames; ++f) {
    solver.advance_frame();
    EXPECT_EQ(solver.last_frame_stats().unconverged_solves, 0) << f;
    EXPECT_EQ(solver.last_frame_stats().repairs.non_finite, 0u) << f;
  }
  const float margin = margin_supports * scene.support_radius();
  const float lo = 0.5f - kSide / 2 + margin, hi = 0.5f + kSide / 2 - margin;
  double gain = 0;
  int count = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const float x = solver.x()[i], y = solver.y()[i], z = solver.z()[i];
    if (y < lo || y > hi || z < lo || z > hi) continue;
    // x drifts with the flow: keep the interior in x at the particle's start.
    const float x0 = x - solver.vx()[i] * static_cast<float>(solver.time());
    if (x0 < lo || x0 > hi) continue;
    gain += solver.vx()[i] - kA * (y - 0.5f) * (y - 0.5f);
    ++count;
  }
  EXPECT_GT(count, 20);
  if (substeps != nullptr) *substeps = static_cast<int>(solver.totals().substeps);
  return gain / count / solver.time();
}

TEST(Viscosity, ExplicitAndImplicitGiveTheClosedFormsShearAcceleration) {
  const float nu = 1e-3f;
  const double exact = 2 * nu * kA;
  int explicit_steps = 0, implicit_steps = 0;
  const double explicit_rate = measured_acceleration(sheared_block(nu, false, 0.005f), 10, &explicit_steps);
  const double implicit_rate = measured_acceleration(sheared_block(nu, true, 0.005f), 10, &implicit_steps);
  std::printf("dv_x/dt: exact %.5f, explicit %.5f (%d steps), implicit %.5f (%d steps) m/s^2\n", exact, explicit_rate,
              explicit_steps, implicit_rate, implicit_steps);
  EXPECT_NEAR(explicit_rate / exact, 1.0, 0.05);
  EXPECT_NEAR(implicit_rate / exact, 1.0, 0.05);
}

TEST(Viscosity, TheImplicitSolveHoldsAtTenTimesTheExplicitStableStep) {
  // nu = 0.05 m^2/s: the explicit form needs dt <= 0.125 h^2 / nu (h the smoothing length).
  const float nu = 0.05f;
  const double smoothing = 0.5 * 2.0 * kSpacing;
  const auto explicit_limit = static_cast<float>(0.125 * smoothing * smoothing / nu);
  int explicit_steps = 0, implicit_steps = 0;
  const double exact = 2 * nu * kA;
  // At this viscosity the free surface's missing neighbours reach in fast (sqrt(nu t) = 2 cm in
  // one frame); the implicit solve couples the whole block at once: measured three supports in.
  // One 10 ms frame: the implicit solve takes it in one step of ten times the limit (and a bit, so
  // that the step is not split), the explicit one in the steps its limit allows.
  const double explicit_rate = measured_acceleration(sheared_block(nu, false, 0.01f), 1, &explicit_steps, 3.0f);
  const double implicit_rate =
      measured_acceleration(sheared_block(nu, true, 10.5f * explicit_limit), 1, &implicit_steps, 3.0f);
  std::printf("nu %.2f: explicit limit %.2e s, %d explicit steps, %d implicit steps; dv_x/dt exact %.4f, explicit "
              "%.4f, implicit %.4f\n",
              nu, explicit_limit, explicit_steps, implicit_steps, exact, explicit_rate, implicit_rate);
  EXPECT_EQ(implicit_steps, 1);
  EXPECT_GE(explicit_steps, 10 * implicit_steps);  // the explicit solve cut its step to its limit
  // Stable (every solve converged, nothing non-finite: measured_acceleration checks) and the same
  // flow as the explicit solve at its own stable step, within 5 % of the closed form's rate. Both
  // lag the closed form here (explicit 5 %, implicit 8 %, measured): at this viscosity the block's
  // free surface, where the kernel lacks neighbours, is felt three supports in within 10 ms.
  EXPECT_NEAR(implicit_rate, explicit_rate, 0.05 * exact);
  EXPECT_NEAR(implicit_rate / exact, 1.0, 0.10);
}

}  // namespace
}  // namespace fluidcast::sph
