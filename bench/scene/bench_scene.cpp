// fluidcast-bench-scene: what a user of a scene sees. Runs a scene (built-in name or file) for a
// simulated time with each solver and thread count and prints wall seconds per simulated second
// (the inverse of the real-time factor), substeps, mean iterations of each DFSPH solve, the mean
// density error (per frame the mean over fluid particles of max(rho / rho0 - 1, 0), averaged over
// the frames) and, for a dam break, the front error against Martin & Moyce 1952.
//   fluidcast-bench scene --scene dam_break --solver dfsph,wcsph --threads 1,2 --seconds 1
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "scene/scene.hpp"
#include "sph/column_at_rest.hpp"
#include "sph/dam_break_front.hpp"
#include "sph/solver.hpp"

namespace {

using fluidcast::scene::SolverKind;
namespace sph = fluidcast::sph;

struct Case {
  SolverKind solver = SolverKind::Dfsph;
  int threads = 1;
  /// DFSPH: density error target (percent) and CFL factor; WCSPH: speed of sound (0: derived).
  float density_error = 0, cfl = 0, speed_of_sound = 0;
  /// DFSPH: Chebyshev acceleration's rho (negative: the scene's).
  float chebyshev = -1;
};

struct Row {
  Case c;
  std::size_t particles = 0;
  double seconds = 0, wall = 0;
  std::uint64_t steps = 0;
  double density_iterations = 0, divergence_iterations = 0, viscosity_iterations = 0;
  double density_error = 0, max_density_error = 0;
  std::uint64_t unconverged = 0, error_limited_steps = 0;
  sph::Repairs repairs;
  /// Front errors against the primary reference (Martin & Moyce a = 2.25 in): the leading edge
  /// (tests/data/reference/README.md), and beside it the farthest particle and the 98th percentile.
  double front_error = -1, front_error_farthest = -1, front_error_p98 = -1, ritter_excess = 0;
  /// The leading edge against every reference series.
  struct SeriesError {
    std::string name;
    double error = -1;
    int points = 0;
  };
  std::vector<SeriesError> series;
  /// The speed of sound the WCSPH run used (derived when the scene gives 0).
  double speed_of_sound_used = 0;
  int front_points = 0;
  /// Adaptive threads (--threads 0): the count chosen at the end, and how often it changed.
  int threads_final = 0;
  std::uint64_t thread_switches = 0, thread_trials_skipped = 0;
  std::string thread_comparison;
};

const char* name_of(SolverKind k) { return k == SolverKind::Dfsph ? "dfsph" : "wcsph"; }

/// The scene with the case's solver and sweep settings.
fluidcast::scene::Scene with_case(const fluidcast::scene::Scene& base, const Case& c) {
  auto scene = base;
  scene.solver = c.solver;
  if (c.solver == SolverKind::Dfsph) {
    if (c.density_error > 0) scene.dfsph.max_density_error = c.density_error;
    if (c.cfl > 0) scene.dfsph.cfl_number = c.cfl;
    if (c.chebyshev >= 0) scene.dfsph.chebyshev_rho = c.chebyshev;
  } else if (c.speed_of_sound > 0) {
    scene.physics.speed_of_sound = c.speed_of_sound;
  }
  return scene;
}

/// --resting-column: the dam break's column held at rest (sph::column_at_rest) through the fixed
/// observables; its cost is the solver's wall time per simulated second, the observables' own
/// time taken out.
nlohmann::json run_column(const fluidcast::scene::Scene& base, const Case& c, int per_width, bool json_output) {
  const auto scene = sph::column_at_rest(with_case(base, c), per_width);
  const auto column = scene.blocks.at(0).box;
  sph::Solver solver(scene, c.threads == 0 ? sph::Solver::kAdaptiveThreads : c.threads);
  const auto t0 = std::chrono::steady_clock::now();
  const sph::ColumnRun r =
      sph::run_column_at_rest(solver, column.max.x - column.min.x, column.max.y - column.min.y);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - r.measuring_seconds;
  const auto& t = solver.totals();
  const double per_second = solver.time() > 0 ? wall / solver.time() : 0;
  const double iterations = t.substeps ? double(t.density_iterations) / double(t.substeps) : 0;
  const std::uint64_t later_steps = t.substeps - r.first_frame_steps;
  const double later_iterations =
      later_steps ? double(t.density_iterations - r.first_frame_density_iterations) / double(later_steps) : 0;
  const auto repairs = r.repairs.positions_clamped + r.repairs.speed_limited + r.repairs.non_finite;
  const auto settling = r.settling_repairs.positions_clamped + r.settling_repairs.speed_limited +
                        r.settling_repairs.non_finite;
  if (!json_output) {
    std::printf("%-6s %3d %7zu a/%-3d %5.3g %9.3f %7llu %8.1f %8.1f %9.3f %10.4f %7.4f..%-7.4f %8llu %8llu %6llu\n",
                name_of(c.solver), c.threads, solver.size(), per_width,
                c.solver == SolverKind::Dfsph ? scene.dfsph.chebyshev_rho : 0.0f, per_second,
                static_cast<unsigned long long>(t.substeps), iterations, later_iterations, 100 * r.worst_height, 100 * r.worst_density,
                r.min_slope, r.max_slope, static_cast<unsigned long long>(settling),
                static_cast<unsigned long long>(repairs), static_cast<unsigned long long>(t.unconverged_solves));
    std::fflush(stdout);
  }
  return {{"scene", scene.name}, {"solver", name_of(c.solver)}, {"threads", c.threads},
          {"particles", solver.size()}, {"particles_per_width", per_width},
          {"setting", "a/" + std::to_string(per_width)},
          {"max_density_error_target_percent", c.solver == SolverKind::Dfsph ? scene.dfsph.max_density_error : 0.0f},
          {"simulated_seconds", solver.time()}, {"wall_seconds", wall}, {"wall_per_simulated_second", per_second},
          {"steps", t.substeps}, {"mean_density_iterations", iterations},
          {"mean_density_iterations_after_first_frame", later_iterations},
          {"first_frame_density_iterations", r.first_frame_density_iterations},
          {"chebyshev_rho", c.solver == SolverKind::Dfsph ? scene.dfsph.chebyshev_rho : 0.0f},
          {"column_frames", r.frames}, {"column_windows", r.windows}, {"column_thin_frames", r.thin_frames},
          {"column_worst_height_percent", 100 * r.worst_height},
          {"column_worst_density_error_percent", 100 * r.worst_density},
          {"column_slope_min", r.min_slope}, {"column_slope_max", r.max_slope},
          {"column_worst_slope_percent", 100 * r.worst_slope},
          {"repairs_while_settling", settling}, {"repairs", repairs},
          {"positions_clamped", r.repairs.positions_clamped}, {"speeds_limited", r.repairs.speed_limited},
          {"non_finite_repaired", r.repairs.non_finite}, {"unconverged_solves", t.unconverged_solves}};
}

Row run(const fluidcast::scene::Scene& base, const Case& c, double seconds,
        const std::vector<sph::ReferenceSeries>& references, const std::string& front_csv) {
  const auto scene = with_case(base, c);
  sph::Solver solver(scene, c.threads == 0 ? sph::Solver::kAdaptiveThreads : c.threads);
  const auto width = sph::dam_break_width(scene);
  const double g = std::abs(scene.physics.gravity.y);
  std::vector<sph::FrontPoint> front{{0.0, 1.0}}, farthest{{0.0, 1.0}}, p98{{0.0, 1.0}};
  const double tank_width = scene.domain.max.z - scene.domain.min.z;
  Row row;
  row.c = c;
  row.particles = solver.size();
  row.speed_of_sound_used = solver.parameters().speed_of_sound;
  double compression_sum = 0;
  int frames = 0;
  double wall = 0;
  while (solver.time() < seconds - 1e-9) {
    const auto t0 = std::chrono::steady_clock::now();
    solver.advance_frame();
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& s = solver.last_frame_stats();
    compression_sum += s.mean_compression;
    row.max_density_error = std::max(row.max_density_error, s.mean_compression);
    ++frames;
    if (width) {
      const auto m = sph::measure_front(solver.x(), scene.domain.min.x, scene.particle_spacing, tank_width);
      const double T = solver.time() * std::sqrt(2 * g / *width), x0 = scene.domain.min.x;
      const double half = 0.5 * scene.particle_spacing;
      front.push_back({T, (m.leading_edge - x0) / *width});
      farthest.push_back({T, (m.farthest + half - x0) / *width});
      p98.push_back({T, (m.p98 + half - x0) / *width});
    }
  }
  if (const auto* tuner = solver.thread_tuner()) {
    row.threads_final = tuner->chosen();
    row.thread_switches = tuner->switches();
    row.thread_trials_skipped = tuner->skipped();
    row.thread_comparison = tuner->last_comparison();
  }
  row.seconds = solver.time();
  row.wall = wall;
  if (!front_csv.empty() && width) {
    std::ofstream csv(front_csv);
    csv << "T,Z_leading_edge,Z_farthest,Z_p98\n";
    for (std::size_t k = 0; k < front.size(); ++k)
      csv << front[k].T << ',' << front[k].Z << ',' << farthest[k].Z << ',' << p98[k].Z << '\n';
    if (!csv) std::fprintf(stderr, "fluidcast-bench-scene: --front-csv: cannot write '%s'\n", front_csv.c_str());
  }
  const auto& t = solver.totals();
  row.steps = t.substeps;
  row.density_iterations = t.substeps ? double(t.density_iterations) / double(t.substeps) : 0;
  row.divergence_iterations = t.substeps ? double(t.divergence_iterations) / double(t.substeps) : 0;
  row.viscosity_iterations = t.substeps ? double(t.viscosity_iterations) / double(t.substeps) : 0;
  row.unconverged = t.unconverged_solves;
  row.error_limited_steps = t.error_limited_steps;
  row.repairs = t.repairs;
  row.density_error = frames ? compression_sum / frames : 0;
  if (width && !references.empty() && !references[0].points.empty()) {
    const auto& reference = references[0].points;
    const double t_last = sph::last_comparable_time(reference, scene, *width);
    row.front_error = sph::front_error(front, reference, sph::kGateReleaseShift, 0.8, t_last, &row.front_points);
    int n = 0;
    row.front_error_farthest = sph::front_error(farthest, reference, sph::kGateReleaseShift, 0.8, t_last, &n);
    row.front_error_p98 = sph::front_error(p98, reference, sph::kGateReleaseShift, 0.8, t_last, &n);
    row.ritter_excess = sph::ritter_excess(front);
    if (row.front_points == 0) row.front_error = row.front_error_farthest = row.front_error_p98 = -1;
    for (const auto& r : references) {
      Row::SeriesError e{r.name, -1, 0};
      if (!r.points.empty()) {
        e.error = sph::front_error(front, r.points, sph::kGateReleaseShift, 0.8,
                                   sph::last_comparable_time(r.points, scene, *width), &e.points);
        if (e.points == 0) e.error = -1;
      }
      row.series.push_back(e);
    }
  }
  return row;
}

nlohmann::json optional(double value) { return value >= 0 ? nlohmann::json(value) : nlohmann::json(); }

nlohmann::json series_json(const Row& r) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& e : r.series) out.push_back({{"series", e.name}, {"error", optional(e.error)}, {"points", e.points}});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-bench-scene: runs a scene for a simulated time with each solver and thread "
               "count; prints wall s per simulated s, substeps, mean solver iterations, the mean "
               "density error, what the guards repaired and (dam breaks) the leading edge's error against "
               "Martin & Moyce 1952 (the farthest particle's and the 98th percentile's beside it) and "
               "every reference series (tests/data/reference/README.md)."};
  std::string scene_name = "dam_break";
  std::vector<std::string> solvers{"dfsph", "wcsph"};
  std::vector<int> thread_counts{1, 2};
  double seconds = 1.0;
  float spacing = 0;
  std::vector<float> density_errors, cfls, sound_speeds, chebyshevs;
  bool json_output = false;
  std::string reference_path;
  int validation_per_width = 0, validation_layers = 10, column_per_width = 0;
  std::string front_csv;
  app.add_option("--scene", scene_name, "Built-in scene name or scene file")->capture_default_str();
  app.add_option("--solver", solvers, "Solvers to run: dfsph, wcsph")->delimiter(',')->capture_default_str();
  app.add_option("--threads", thread_counts, "Thread counts (0: adaptive, as the server's default)")
      ->delimiter(',')->capture_default_str();
  app.add_option("--seconds", seconds, "Simulated seconds per run")->check(CLI::Range(1e-3, 1e4))->capture_default_str();
  app.add_option("--spacing", spacing, "Particle spacing (m) instead of the scene's")->check(CLI::PositiveNumber);
  app.add_option("--max-density-error", density_errors,
                 "DFSPH density error targets to sweep (percent; default: the scene's)")
      ->delimiter(',')->check(CLI::Range(1e-6, 10.0));
  app.add_option("--cfl", cfls, "DFSPH CFL factors to sweep (default: the scene's)")
      ->delimiter(',')->check(CLI::Range(1e-3, 2.0));
  app.add_option("--chebyshev", chebyshevs,
                 "DFSPH Chebyshev acceleration rho values to sweep (0: plain Jacobi; default: the scene's)")
      ->delimiter(',')->check(CLI::Range(0.0, 0.998));
  app.add_option("--speed-of-sound", sound_speeds, "WCSPH speeds of sound to sweep (m/s; default: the scene's)")
      ->delimiter(',')->check(CLI::PositiveNumber);
  app.add_option("--reference", reference_path,
                 "Martin & Moyce CSV in place of tests/data/reference/dam_break_martin_moyce_1952.csv");
  app.add_option("--validation-tank", validation_per_width,
                 "Run the dam break in the 3 m validation tank at N particles per column width, 10 layers "
                 "deep (every reference point comparable; its physics and solver those of --scene)")
      ->check(CLI::Range(2, 200));
  app.add_option("--tank-layers", validation_layers,
                 "With --validation-tank: the tank's depth in particle layers (a sensitivity check; the "
                 "validation runs use 10)")
      ->check(CLI::Range(1, 400))
      ->capture_default_str();
  app.add_option("--front-csv", front_csv,
                 "Write the front's samples (T, Z of the leading edge, farthest particle, 98th percentile) "
                 "of the last run to this CSV");
  app.add_option("--resting-column", column_per_width,
                 "Instead of running the scene, hold the dam break's column at rest (walls on all four sides) at "
                 "N particles per width for 1 s and measure it (tests/data/reference/README.md): the worst height "
                 "and mean density error of any frame after 0.5 s, the pressure slope's 15-frame window means "
                 "(rho0 g), what the guards repaired while it settled and after; --seconds does not apply")
      ->check(CLI::Range(2, 200));
  bool nonlinear_prediction = false;
  app.add_flag("--nonlinear-prediction", nonlinear_prediction,
               "DFSPH: the density solve adds its linear prediction's remainder (dfsph.nonlinear_prediction, "
               "off in every shipped scene)");
  std::string step_error_control;
  app.add_option("--step-error-control", step_error_control,
                 "DFSPH: on or off overrides the scene's dfsph.step_error_control (the next step's length from "
                 "the compression the last one left; on in the dam break)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_flag("--json", json_output, "Print machine-readable figures instead of the table");
  CLI11_PARSE(app, argc, argv);

  fluidcast::scene::Scene scene;
  try {
    scene = fluidcast::scene::load_scene(scene_name);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluidcast-bench-scene: %s\n", e.what());
    return 2;
  }
  if ((validation_per_width > 0 || column_per_width > 0) && !sph::dam_break_width(scene)) {
    std::fprintf(stderr, "fluidcast-bench-scene: --%s: scene '%s' is not a dam break (one block at the domain's "
                 "low corner, twice as high as wide)\n", validation_per_width > 0 ? "validation-tank" : "resting-column",
                 scene.name.c_str());
    return 2;
  }
  if (validation_per_width > 0 && column_per_width > 0) {
    std::fprintf(stderr, "fluidcast-bench-scene: choose --validation-tank or --resting-column\n");
    return 2;
  }
  if (validation_per_width > 0) {
    scene = sph::validation_tank(scene, validation_per_width, 3.0, validation_layers);
  }
  if (spacing > 0) scene.particle_spacing = spacing;
  if (nonlinear_prediction) scene.dfsph.nonlinear_prediction = true;
  if (!step_error_control.empty()) scene.dfsph.step_error_control = step_error_control == "on";
  auto references = sph::read_dam_break_references(FLUIDCAST_SOURCE_DIR);
  if (!reference_path.empty()) {
    references.at(0).file = reference_path;
    references.at(0).points = sph::read_front_reference(reference_path);
    if (references[0].points.empty()) {
      std::fprintf(stderr, "fluidcast-bench-scene: --reference: cannot read front points from '%s'\n",
                   reference_path.c_str());
      return 2;
    }
  }
  const bool no_reference = references.empty() || references[0].points.empty();

  std::vector<Case> cases;
  for (const auto& name : solvers) {
    if (name != "dfsph" && name != "wcsph") {
      std::fprintf(stderr, "fluidcast-bench-scene: --solver: unknown solver '%s' (dfsph, wcsph)\n", name.c_str());
      return 2;
    }
    for (const int threads : thread_counts) {
      if (threads < 0) {
        std::fprintf(stderr, "fluidcast-bench-scene: --threads: %d is not a thread count (0: adaptive)\n", threads);
        return 2;
      }
      if (name == "dfsph") {
        for (const float e : density_errors.empty() ? std::vector<float>{0} : density_errors)
          for (const float c : cfls.empty() ? std::vector<float>{0} : cfls)
            for (const float ch : chebyshevs.empty() ? std::vector<float>{-1} : chebyshevs)
              cases.push_back({SolverKind::Dfsph, threads, e, c, 0, ch});
      } else {
        for (const float c : sound_speeds.empty() ? std::vector<float>{0} : sound_speeds)
          cases.push_back({SolverKind::Wcsph, threads, 0, 0, c});
      }
    }
  }

  if (column_per_width > 0) {
    if (!json_output)
      std::printf("column of %s at rest, a/%d, 1 s (gates from 0.5 s)\n%-6s %3s %7s %-5s %5s %9s %7s %8s %8s %9s %10s %-16s "
                  "%8s %8s %6s\n",
                  scene.name.c_str(), column_per_width, "solver", "thr", "N", "dx", "cheb", "wall/sim", "steps", "it dens",
                  "it later",
                  "height %", "rho err %", "slope windows", "settling", "repairs", "unconv");
    nlohmann::json rows = nlohmann::json::array();
    for (const Case& c : cases) rows.push_back(run_column(scene, c, column_per_width, json_output));
    if (json_output) std::printf("%s\n", rows.dump(2).c_str());
    return 0;
  }
  if (!json_output) {
    std::printf("scene %s, %.3g simulated s%s\n", scene.name.c_str(), seconds,
                no_reference ? " (no Martin & Moyce reference found: no front error)" : "");
    std::printf("%-6s %3s %7s %-21s %9s %7s %7s %7s %7s %10s %10s %6s %7s %6s %6s %8s %8s %8s\n", "solver", "thr",
                "N", "setting", "wall/sim", "steps", "it dens", "it div", "it visc", "rho err %", "max err %",
                "unconv", "clamped", "cut", "NaN", "front", "farthest", "p98");
  }
  nlohmann::json out = nlohmann::json::array();
  for (const Case& c : cases) {
    const Row r = run(scene, c, seconds, references, front_csv);
    const double per_second = r.seconds > 0 ? r.wall / r.seconds : 0;
    char setting[64];
    if (c.solver == SolverKind::Dfsph)
      std::snprintf(setting, sizeof setting, "e%.3g%% cfl%.3g ch%.3g",
                    c.density_error > 0 ? c.density_error : scene.dfsph.max_density_error,
                    c.cfl > 0 ? c.cfl : scene.dfsph.cfl_number,
                    c.chebyshev >= 0 ? c.chebyshev : scene.dfsph.chebyshev_rho);
    else
      std::snprintf(setting, sizeof setting, "c=%s", c.speed_of_sound > 0 ? std::to_string(c.speed_of_sound).substr(0, 5).c_str() : "auto");
    if (json_output) {
      out.push_back({{"scene", scene.name}, {"solver", name_of(c.solver)}, {"threads", c.threads},
                     {"particles", r.particles}, {"setting", setting},
                     {"max_density_error_target_percent", c.solver == SolverKind::Dfsph ? (c.density_error > 0 ? c.density_error : scene.dfsph.max_density_error) : 0.0f},
                     {"cfl", c.solver == SolverKind::Dfsph ? (c.cfl > 0 ? c.cfl : scene.dfsph.cfl_number) : scene.time_stepping.cfl_number},
                     {"speed_of_sound", c.speed_of_sound},
                     {"chebyshev_rho", c.solver == SolverKind::Dfsph ? (c.chebyshev >= 0 ? c.chebyshev : scene.dfsph.chebyshev_rho) : 0.0f},
                     {"nonlinear_prediction", c.solver == SolverKind::Dfsph && scene.dfsph.nonlinear_prediction},
                     {"step_error_control", c.solver == SolverKind::Dfsph && scene.dfsph.step_error_control},
                     {"error_limited_steps", r.error_limited_steps},
                     {"speed_of_sound_used", c.solver == SolverKind::Wcsph ? r.speed_of_sound_used : 0.0},
                     {"simulated_seconds", r.seconds}, {"wall_seconds", r.wall},
                     {"wall_per_simulated_second", per_second},
                     {"real_time_factor", r.wall > 0 ? r.seconds / r.wall : 0}, {"steps", r.steps},
                     {"mean_density_iterations", r.density_iterations},
                     {"mean_divergence_iterations", r.divergence_iterations},
                     {"mean_viscosity_iterations", r.viscosity_iterations},
                     {"mean_density_error_percent", 100 * r.density_error},
                     {"max_frame_density_error_percent", 100 * r.max_density_error},
                     {"mean_step_seconds", r.steps ? r.seconds / double(r.steps) : 0.0},
                     {"unconverged_solves", r.unconverged}, {"positions_clamped", r.repairs.positions_clamped},
                     {"speeds_limited", r.repairs.speed_limited}, {"non_finite_repaired", r.repairs.non_finite},
                     {"repairs", r.repairs.positions_clamped + r.repairs.speed_limited + r.repairs.non_finite},
                     {"front_error", optional(r.front_error)},
                     {"front_error_farthest", optional(r.front_error_farthest)},
                     {"front_error_p98", optional(r.front_error_p98)},
                     {"front_points", r.front_points}, {"ritter_excess", r.ritter_excess},
                     {"front_errors", series_json(r)},
                     {"threads_adaptive", c.threads == 0}, {"threads_final", r.threads_final},
                     {"thread_switches", r.thread_switches},
                     {"thread_trials_skipped", r.thread_trials_skipped}, {"thread_comparison", r.thread_comparison}});
    } else {
      const auto percent = [](double e) {
        char text[16] = "-";
        if (e >= 0) std::snprintf(text, sizeof text, "%.1f%%", 100 * e);
        return std::string(text);
      };
      std::printf("%-6s %3d %7zu %-21s %9.3f %7llu %7.2f %7.2f %7.2f %10.4f %10.4f %6llu %7llu %6llu %6llu %8s %8s %8s\n",
                  name_of(c.solver), c.threads, r.particles, setting, per_second,
                  static_cast<unsigned long long>(r.steps), r.density_iterations, r.divergence_iterations,
                  r.viscosity_iterations,
                  100 * r.density_error, 100 * r.max_density_error,
                  static_cast<unsigned long long>(r.unconverged),
                  static_cast<unsigned long long>(r.repairs.positions_clamped),
                  static_cast<unsigned long long>(r.repairs.speed_limited),
                  static_cast<unsigned long long>(r.repairs.non_finite), percent(r.front_error).c_str(),
                  percent(r.front_error_farthest).c_str(), percent(r.front_error_p98).c_str());
      if (r.series.size() > 1 && r.front_points > 0)
        for (const auto& e : r.series)
          std::printf("         leading edge against %-36s %s over %d points\n", e.name.c_str(),
                      percent(e.error).c_str(), e.points);
      std::fflush(stdout);
    }
  }
  if (json_output) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
