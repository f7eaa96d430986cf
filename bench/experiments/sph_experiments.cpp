#include "sph_experiments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kGravity = 9.81;

/// Martin & Moyce (1952), column n^2 = 2, a = 2.25 in: (T = t sqrt(2g/a), Z = x_front/a), the
/// points of tests/data/reference/dam_break_martin_moyce_1952.csv (PySPH's comparison set).
constexpr std::array<std::array<double, 2>, 15> kMartinMoyce{{
    {0.832, 1.217}, {1.219, 1.474}, {1.997, 2.292}, {2.547, 2.995}, {3.345, 4.134},
    {4.034, 4.944}, {4.418, 5.881}, {5.091, 6.980}, {5.685, 7.945}, {6.306, 8.966},
    {6.822, 9.986}, {7.439, 10.963}, {8.031, 11.977}, {8.633, 13.005}, {9.237, 13.970}}};

/// Simulated time is compared at T_sim = T_exp - kGateShift: the experiment's gate release
/// delays its early front by about this much (the usual shift of SPH comparisons).
constexpr double kGateShift = 0.175;
/// Column width a: Martin & Moyce's 2.25 in.
constexpr float kColumnWidth = 0.05715f;
/// Particles that must have reached the front position (2 columns of the 4-layer slab).
constexpr std::size_t kFrontParticles = 8;
/// A run counts as unstable when its guards repaired anything (a speed cut to the limit, a NaN
/// put back, a position the domain box put back), a solve stopped unconverged, the state went
/// non-finite, or its mean density error (the time mean over frames of the mean over particles of
/// max(rho/rho0 - 1, 0)) passes this fraction: the same test for every experiment and solver.
constexpr double kUnstableMeanCompression = 0.01;

using Clock = std::chrono::steady_clock;

/// What a run's guards repaired and its solves left undone, from the solver's totals; and the
/// steps it took (the time step actually taken, so a row's label can be checked against it).
struct Guards {
  double speed_limited = 0, non_finite = 0, positions_clamped = 0;
  double unconverged = kNaN;  ///< DFSPH's solves; NaN (not applicable) for WCSPH
  double steps = 0, min_dt = kNaN, max_dt = kNaN;
  bool state_finite = true;
  [[nodiscard]] double repairs() const { return speed_limited + non_finite + positions_clamped; }
  /// The one stability test of docs/REPORT.md (see kUnstableMeanCompression).
  [[nodiscard]] bool stable(double mean_compression) const {
    return state_finite && repairs() == 0 && !(unconverged > 0) && std::isfinite(mean_compression) &&
           mean_compression <= kUnstableMeanCompression;
  }
  void track_frame(const sph::Solver& solver) {
    const auto& f = solver.last_frame_stats();
    if (f.substeps > 0) {
      min_dt = std::isfinite(min_dt) ? std::min(min_dt, f.min_dt) : f.min_dt;
      max_dt = std::isfinite(max_dt) ? std::max(max_dt, f.max_dt) : f.max_dt;
    }
  }
  void finish(const sph::Solver& solver) {
    const auto& t = solver.totals();
    speed_limited = static_cast<double>(t.repairs.speed_limited);
    non_finite = static_cast<double>(t.repairs.non_finite);
    positions_clamped = static_cast<double>(t.repairs.positions_clamped);
    if (solver.solver_kind() == scene::SolverKind::Dfsph) unconverged = static_cast<double>(t.unconverged_solves);
    steps = static_cast<double>(t.substeps);
  }
};

/// The guard columns every SPH experiment's table carries (in this order, see guard_figures).
const std::vector<std::string> kGuardColumns{"speed_cuts", "nan_repairs", "positions_clamped", "unconverged_solves"};

std::vector<std::string> with_guard_columns(std::vector<std::string> columns) {
  columns.insert(columns.end(), kGuardColumns.begin(), kGuardColumns.end());
  return columns;
}

std::vector<double> with_guard_figures(std::vector<double> figures, const Guards& g) {
  figures.insert(figures.end(), {g.speed_limited, g.non_finite, g.positions_clamped, g.unconverged});
  return figures;
}

/// The note every SPH experiment carries on its stability test.
std::string stability_note() {
  return fmt::format(
      "unstable = any repair (speed cut to the limit, NaN repaired, position put back by the domain box; with "
      "the bouncing box as the walls its hits are the wall model and not counted, server/sph/solver.cpp), an "
      "unconverged solve (DFSPH; - for WCSPH, which has none), a non-finite state, or a mean density error "
      "(time mean of mean max(rho/rho0 - 1, 0)) above {:g} %",
      100 * kUnstableMeanCompression);
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The built-in dam break reshaped to Martin & Moyce's column (width a, height 2a) in a tank
/// 7a long, 4 particle layers deep (quasi two-dimensional, walls free-slip).
scene::Scene dam_break(int particles_per_width) {
  scene::Scene s = scene::load_scene("dam_break");
  s.solver = scene::SolverKind::Wcsph;  // these experiments sweep WCSPH's knobs
  const float a = kColumnWidth;
  const float dx = a / static_cast<float>(particles_per_width);
  const float depth = 4.0f * dx;
  s.name = fmt::format("martin_moyce_{}", particles_per_width);
  s.particle_spacing = dx;
  s.domain = {{0, 0, 0}, {7.0f * a, 2.5f * a, depth}};
  s.blocks = {scene::FluidBlock{{{0, 0, 0}, {a, 2.0f * a, depth}}, {}}};
  s.spheres.clear();
  s.particles.clear();
  s.frame_rate = 400.0f;  // output (front sampling) every dT = 0.046
  return s;
}

/// The built-in hydrostatic column reshaped: 0.1 x 0.1 m cross-section, height `height`, at
/// spacing `dx`; boundary model and equation of state set by the caller.
scene::Scene hydrostatic(float dx, float height) {
  scene::Scene s = scene::load_scene("hydrostatic");
  s.solver = scene::SolverKind::Wcsph;  // the equation of state and the wall models are WCSPH's knobs
  const float width = 0.1f;
  const float depth = width;
  s.name = fmt::format("hydrostatic_{:.4f}", dx);
  s.particle_spacing = dx;
  s.domain = {{0, 0, 0}, {width, 1.25f * height, depth}};
  s.blocks = {scene::FluidBlock{{{0, 0, 0}, {width, height, depth}}, {}}};
  s.spheres.clear();
  s.particles.clear();
  s.frame_rate = 60.0f;
  return s;
}

/// Health of one frame: finite state, compression, clamp engaged.
struct Health {
  bool finite = true;
  double max_density_ratio = 0;
  double mean_compression = 0;  ///< mean over particles of max(rho/rho0 - 1, 0)
  double max_speed = 0;
};

Health health_of(const sph::Solver& solver) {
  Health h;
  const double rho0 = solver.parameters().rest_density;
  const auto x = solver.x(), y = solver.y(), z = solver.z();
  const auto rho = solver.densities();
  const auto vx = solver.vx(), vy = solver.vy(), vz = solver.vz();
  double compression = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i]) || !std::isfinite(rho[i]) ||
        !std::isfinite(vx[i]) || !std::isfinite(vy[i]) || !std::isfinite(vz[i]))
      h.finite = false;
    const double ratio = rho[i] / rho0;
    h.max_density_ratio = std::max(h.max_density_ratio, ratio);
    compression += std::max(ratio - 1.0, 0.0);
    h.max_speed = std::max(h.max_speed, std::sqrt(double(vx[i]) * vx[i] + double(vy[i]) * vy[i] + double(vz[i]) * vz[i]));
  }
  h.mean_compression = solver.size() > 0 ? compression / static_cast<double>(solver.size()) : 0;
  return h;
}

/// What one dam-break run measured.
struct DamBreakResult {
  bool stable = true;
  double cost = kNaN;             ///< wall s per simulated s
  double front_rms = kNaN;        ///< RMS of Z_sim - Z_exp over the compared points (shifted)
  double front_rms_unshifted = kNaN;
  double mean_compression = kNaN; ///< time mean of the mean compression
  double max_density_ratio = 0;
  double max_speed_ratio = 0;     ///< max |v| / speed limit over the run
  double mean_dt = kNaN;
  std::size_t particles = 0;
  Guards guards;
};

DamBreakResult run_dam_break(const scene::Scene& s, double t_final_dimensionless, int threads) {
  DamBreakResult r;
  sph::Solver solver(s, threads);
  r.particles = solver.size();
  const double a = kColumnWidth;
  const double time_scale = std::sqrt(2.0 * kGravity / a);  // T = t * time_scale
  const double t_end = t_final_dimensionless / time_scale;
  const double dx = s.particle_spacing;
  std::vector<double> times{0.0}, fronts{1.0};
  std::vector<float> front_x;
  double compression_sum = 0;
  int frames = 0, substeps = 0;
  const auto start = Clock::now();
  while (solver.time() < t_end) {
    solver.advance_frame();
    substeps += solver.last_frame_stats().substeps;
    r.guards.track_frame(solver);
    const Health h = health_of(solver);
    ++frames;
    compression_sum += h.mean_compression;
    r.max_density_ratio = std::max(r.max_density_ratio, h.max_density_ratio);
    r.max_speed_ratio = std::max(r.max_speed_ratio, h.max_speed / solver.parameters().speed_limit);
    if (!h.finite) {
      r.guards.state_finite = false;
      break;
    }
    // The leading edge without the odd particle squirted ahead along the floor: the x that
    // kFrontParticles particles (two lattice columns of the 4-layer slab) reach.
    front_x.assign(solver.x().begin(), solver.x().end());
    const std::size_t k = std::min<std::size_t>(kFrontParticles, front_x.size()) - 1;
    std::nth_element(front_x.begin(), front_x.begin() + static_cast<std::ptrdiff_t>(k), front_x.end(), std::greater<float>());
    const double front = front_x[k] + 0.5 * dx;
    times.push_back(solver.time() * time_scale);
    fronts.push_back(front / a);
  }
  const double wall = seconds_since(start);
  r.cost = solver.time() > 0 ? wall / solver.time() : kNaN;
  r.mean_compression = frames > 0 ? compression_sum / frames : kNaN;
  r.mean_dt = substeps > 0 ? solver.time() / substeps : kNaN;
  r.guards.finish(solver);
  r.stable = r.guards.stable(r.mean_compression);
  const auto rms = [&](double shift) {
    double sum = 0;
    int count = 0;
    for (const auto& [t_exp, z_exp] : kMartinMoyce) {
      const double t = t_exp - shift;
      if (t <= 0 || t > times.back()) continue;
      const auto it = std::lower_bound(times.begin(), times.end(), t);
      const std::size_t k = static_cast<std::size_t>(it - times.begin());
      const double w = (t - times[k - 1]) / (times[k] - times[k - 1]);
      const double z = fronts[k - 1] + w * (fronts[k] - fronts[k - 1]);
      sum += (z - z_exp) * (z - z_exp);
      ++count;
    }
    return count > 0 ? std::sqrt(sum / count) : kNaN;
  };
  if (std::isfinite(r.cost) && times.back() >= t_final_dimensionless - 1e-6) {
    r.front_rms = rms(kGateShift);
    r.front_rms_unshifted = rms(0.0);
  }
  return r;
}

/// What one hydrostatic run measured, averaged over the second half of the run.
struct HydrostaticResult {
  bool stable = true;
  double cost = kNaN;
  double density_error = kNaN;   ///< mean |rho/rho0 - 1| below the surface layer
  double wall_pressure_error = kNaN;  ///< mean |p - rho0 g (H - y)| / (rho0 g H), within one support of a wall
  double interior_pressure_error = kNaN;
  double height_error = kNaN;    ///< (H_sim - H0) / H0, H_sim = top-layer height, robust to splashes
  double density_bias = kNaN;    ///< mean rho/rho0 - 1 below the surface layer (signed)
  double mean_compression = kNaN;  ///< time mean over all frames of mean max(rho/rho0 - 1, 0)
  std::size_t particles = 0, boundary_particles = 0;
  Guards guards;
};

HydrostaticResult run_hydrostatic(const scene::Scene& s, double settle_time, int threads) {
  HydrostaticResult r;
  sph::Solver solver(s, threads);
  r.particles = solver.size();
  r.boundary_particles = solver.boundary_size();
  const double rho0 = solver.parameters().rest_density;
  const double g = kGravity;
  const double h0 = s.blocks.front().box.max.y;
  const double support = s.support_radius();
  const double dx = s.particle_spacing;
  const Box3f d = s.domain;
  // Time means per particle (by id), so the acoustic noise of WCSPH averages out.
  const std::size_t n = solver.size();
  std::vector<double> mean_p(n, 0.0), mean_y(n, 0.0), mean_x(n, 0.0), mean_z(n, 0.0);
  std::vector<float> sorted_y;
  double density_sum = 0, bias_sum = 0, height_sum = 0, compression_sum = 0;
  int samples = 0, frames = 0;
  const auto start = Clock::now();
  while (solver.time() < settle_time - 1e-9) {
    solver.advance_frame();
    r.guards.track_frame(solver);
    const Health health = health_of(solver);
    compression_sum += health.mean_compression;
    ++frames;
    if (!health.finite) {
      r.guards.state_finite = false;
      break;
    }
    if (solver.time() < 0.5 * settle_time) continue;
    const auto x = solver.x(), y = solver.y(), z = solver.z();
    const auto rho = solver.densities(), p = solver.pressures();
    const auto id = solver.ids();
    // The surface, robust to a few splashed particles: the height below which all but half a
    // lattice layer of the particles lie (a settled column's top layer centre), plus dx/2.
    sorted_y.assign(y.begin(), y.end());
    const double layers = h0 / dx;
    const auto rank = static_cast<std::size_t>(std::clamp((1.0 - 0.5 / layers) * static_cast<double>(n), 0.0,
                                                          static_cast<double>(n - 1)));
    std::nth_element(sorted_y.begin(), sorted_y.begin() + static_cast<std::ptrdiff_t>(rank), sorted_y.end());
    const double height = sorted_y[rank] + 0.5 * dx;
    double density = 0, bias = 0;
    int density_n = 0;
    for (std::size_t i = 0; i < n; ++i) {
      mean_p[id[i]] += p[i], mean_y[id[i]] += y[i], mean_x[id[i]] += x[i], mean_z[id[i]] += z[i];
      if (y[i] > height - support) continue;  // surface layer: kernel truncated
      density += std::abs(rho[i] / rho0 - 1.0), bias += rho[i] / rho0 - 1.0, ++density_n;
    }
    density_sum += density_n ? density / density_n : 0;
    bias_sum += density_n ? bias / density_n : 0;
    height_sum += height;
    ++samples;
  }
  if (samples > 0) {
    const double height = height_sum / samples;
    double wall = 0, interior = 0;
    int wall_n = 0, interior_n = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double py = mean_p[k] / samples, y = mean_y[k] / samples, x = mean_x[k] / samples,
                 z = mean_z[k] / samples;
      if (y > height - support) continue;
      const double err = std::abs(py - rho0 * g * (height - y)) / (rho0 * g * h0);
      const double wall_distance = std::min({x - d.min.x, d.max.x - x, z - d.min.z, d.max.z - z, y - d.min.y});
      if (wall_distance < support) wall += err, ++wall_n;
      else interior += err, ++interior_n;
    }
    r.wall_pressure_error = wall_n ? wall / wall_n : kNaN;
    r.interior_pressure_error = interior_n ? interior / interior_n : kNaN;
    r.density_bias = bias_sum / samples;
  }
  const double wall_time = seconds_since(start);
  r.cost = solver.time() > 0 ? wall_time / solver.time() : kNaN;
  if (samples > 0) {
    r.density_error = density_sum / samples;
    r.height_error = (height_sum / samples - h0) / h0;
  }
  r.mean_compression = frames > 0 ? compression_sum / frames : kNaN;
  r.guards.finish(solver);
  r.stable = r.guards.stable(r.mean_compression);
  return r;
}

}  // namespace

ResultTable run_time_stepping(const ExperimentOptions& options) {
  ResultTable table("time_stepping",
                    with_guard_columns({"cfl", "fixed_dt_s", "mean_dt_s", "min_dt_s", "max_dt_s", "steps_per_sim_s",
                                        "step_matches_label", "wall_s_per_sim_s", "front_rms_Z",
                                        "front_rms_Z_unshifted", "mean_compression", "max_density_ratio"}));
  const auto steps_per_second = [](const DamBreakResult& r) {
    return std::isfinite(r.mean_dt) && r.mean_dt > 0 ? 1.0 / r.mean_dt : kNaN;
  };
  const int resolution = options.quick ? 6 : 10;
  const double t_final = options.quick ? 2.7 : 4.6;
  const scene::Scene base = dam_break(resolution);
  std::vector<double> cfls = options.quick ? std::vector<double>{0.2, 0.4, 1.0}
                                           : std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0};
  for (const double cfl : cfls) {
    scene::Scene s = base;
    s.time_stepping.cfl_number = static_cast<float>(cfl);
    const DamBreakResult r = run_dam_break(s, t_final, options.threads);
    table.add_row(fmt::format("cfl {:.1f}", cfl),
                  with_guard_figures({cfl, kNaN, r.mean_dt, r.guards.min_dt, r.guards.max_dt, steps_per_second(r), kNaN,
                                      r.cost, r.front_rms, r.front_rms_unshifted, r.mean_compression,
                                      r.max_density_ratio},
                                     r.guards),
                  r.stable);
  }
  // Fixed steps: the CFL and force criteria switched off, every substep max_time_step. The steps
  // divide the output frame (1/400 s) so that no frame ends in a shorter remainder step: every
  // substep is the label's, and the row shows the smallest and largest step taken to prove it.
  std::vector<double> fixed = options.quick ? std::vector<double>{2.5e-4, 1.25e-3}
                                            : std::vector<double>{1e-4, 2.5e-4, 5e-4, 1.25e-3, 2.5e-3};
  for (const double dt : fixed) {
    scene::Scene s = base;
    s.time_stepping.cfl_number = 1e6f;
    s.time_stepping.force_factor = 1e6f;
    s.time_stepping.max_time_step = static_cast<float>(dt);
    const DamBreakResult r = run_dam_break(s, t_final, options.threads);
    // The label's step against the steps taken (relative 1e-3: float steps of a double time).
    const auto near = [dt](double v) { return std::isfinite(v) && std::abs(v - dt) <= 1e-3 * dt; };
    const bool matches = near(r.guards.min_dt) && near(r.guards.max_dt) && near(r.mean_dt);
    table.add_row(fmt::format("fixed {:.3g} s", dt),
                  with_guard_figures({kNaN, dt, r.mean_dt, r.guards.min_dt, r.guards.max_dt, steps_per_second(r),
                                      matches ? 1.0 : 0.0, r.cost, r.front_rms, r.front_rms_unshifted,
                                      r.mean_compression, r.max_density_ratio},
                                     r.guards),
                  r.stable);
  }
  table.add_note(fmt::format(
      "Martin & Moyce column a = {} m, {} particles per width, 4 layers deep; front = the x that 8 particles "
      "reach, + dx/2; compared at "
      "T_sim = T_exp - {} up to T = {}; {}; fixed steps: CFL and force criteria off, each a divisor of the "
      "1/400 s output frame, step_matches_label = 1 when the smallest, largest and mean step taken all equal "
      "the label's (relative 1e-3)",
      kColumnWidth, resolution, kGateShift, t_final, stability_note()));
  return table;
}

ResultTable run_equation_of_state(const ExperimentOptions& options) {
  ResultTable table("equation_of_state",
                    with_guard_columns({"speed_of_sound", "stiffness_K", "wall_s_per_sim_s", "density_error",
                                        "density_bias", "height_error", "mean_compression"}));
  const float dx = options.quick ? 0.025f : 0.0125f;
  const float height = 0.2f;
  const double settle = options.quick ? 0.3 : 0.6;
  const std::vector<float> speeds = options.quick ? std::vector<float>{10, 40} : std::vector<float>{5, 10, 20, 40, 80};
  for (const float c : speeds) {
    scene::Scene s = hydrostatic(dx, height);
    s.physics.equation_of_state = scene::EquationOfState::Tait;
    s.physics.speed_of_sound = c;
    const HydrostaticResult r = run_hydrostatic(s, settle, options.threads);
    table.add_row(fmt::format("tait c={:g}", c),
                  with_guard_figures({c, kNaN, r.cost, r.density_error, r.density_bias, r.height_error,
                                      r.mean_compression},
                                     r.guards),
                  r.stable);
  }
  const std::vector<float> stiffnesses = options.quick ? std::vector<float>{100, 1600}
                                                       : std::vector<float>{20, 100, 400, 1600, 6400};
  for (const float k : stiffnesses) {
    scene::Scene s = hydrostatic(dx, height);
    s.physics.equation_of_state = scene::EquationOfState::IdealGas;
    s.physics.stiffness = k;
    s.physics.speed_of_sound = std::sqrt(k);  // the sound speed of p = K (rho - rho0)
    const HydrostaticResult r = run_hydrostatic(s, settle, options.threads);
    table.add_row(fmt::format("ideal gas K={:g}", k),
                  with_guard_figures({std::sqrt(k), k, r.cost, r.density_error, r.density_bias, r.height_error,
                                      r.mean_compression},
                                     r.guards),
                  r.stable);
  }
  table.add_note(fmt::format("hydrostatic column 0.1 x 0.1 x {} m, spacing {} m, boundary particles, settled {} s, "
                             "errors averaged over the second half; density error = mean |rho/rho0 - 1| "
                             "below the surface layer; time step from c (CFL 0.4); {}",
                             height, dx, settle, stability_note()));
  return table;
}

ResultTable run_resolution(const ExperimentOptions& options) {
  ResultTable table("resolution",
                    with_guard_columns({"particles_per_width", "particles", "wall_s_per_sim_s", "front_rms_Z",
                                        "front_rms_Z_unshifted", "mean_compression", "max_density_ratio",
                                        "max_speed_over_limit"}));
  const std::vector<int> resolutions = options.quick ? std::vector<int>{5, 10} : std::vector<int>{10, 20, 40};
  const double t_final = options.quick ? 2.7 : 3.4;
  for (const int n : resolutions) {
    const DamBreakResult r = run_dam_break(dam_break(n), t_final, options.threads);
    table.add_row(fmt::format("{} per width", n),
                  with_guard_figures({static_cast<double>(n), static_cast<double>(r.particles), r.cost, r.front_rms,
                                      r.front_rms_unshifted, r.mean_compression, r.max_density_ratio,
                                      r.max_speed_ratio},
                                     r.guards),
                  r.stable);
  }
  table.add_note(fmt::format("Martin & Moyce column 4 layers deep, CFL 0.4, Tait c = 10 sqrt(2 g 2a), front = the x that 8 "
                             "particles reach, compared at T_sim = T_exp - 0.175 up to T = {}; {}",
                             t_final, stability_note()));
  return table;
}

ResultTable run_boundary_model(const ExperimentOptions& options) {
  ResultTable table("boundary_model",
                    with_guard_columns({"spacing_m", "particles", "boundary_particles", "wall_s_per_sim_s",
                                        "wall_pressure_error", "interior_pressure_error", "height_error",
                                        "density_error", "mean_compression"}));
  const std::vector<float> spacings = options.quick ? std::vector<float>{0.025f} : std::vector<float>{0.02f, 0.01f};
  const double settle = options.quick ? 0.3 : 0.5;
  for (const float dx : spacings) {
    for (const auto model : {scene::BoundaryModel::BouncingBox, scene::BoundaryModel::BoundaryParticles}) {
      scene::Scene s = hydrostatic(dx, 0.2f);
      s.boundary.model = model;
      const HydrostaticResult r = run_hydrostatic(s, settle, options.threads);
      const bool box = model == scene::BoundaryModel::BouncingBox;
      table.add_row(fmt::format("{} dx={:g}", box ? "bouncing box" : "boundary particles", dx),
                    with_guard_figures({dx, static_cast<double>(r.particles),
                                        static_cast<double>(r.boundary_particles), r.cost, r.wall_pressure_error,
                                        r.interior_pressure_error, r.height_error, r.density_error,
                                        r.mean_compression},
                                       r.guards),
                    r.stable);
    }
  }
  table.add_note(fmt::format("hydrostatic column 0.1 x 0.1 x 0.2 m, Tait c = 10 sqrt(2 g H), settled {} s; pressure "
                             "error = mean over particles of |time-mean p - rho0 g (H - y)| / (rho0 g H0) within one support of the floor "
                             "and the four side walls (wall) or farther (interior); {}",
                             settle, stability_note()));
  return table;
}

}  // namespace fluidcast::bench
