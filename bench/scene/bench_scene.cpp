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
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "scene/scene.hpp"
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
};

struct Row {
  Case c;
  std::size_t particles = 0;
  double seconds = 0, wall = 0;
  std::uint64_t steps = 0;
  double density_iterations = 0, divergence_iterations = 0, viscosity_iterations = 0;
  double density_error = 0, max_density_error = 0;
  std::uint64_t unconverged = 0, clamped = 0;
  double front_error = -1, ritter_excess = 0;
  /// The speed of sound the WCSPH run used (derived when the scene gives 0).
  double speed_of_sound_used = 0;
  int front_points = 0;
};

const char* name_of(SolverKind k) { return k == SolverKind::Dfsph ? "dfsph" : "wcsph"; }

Row run(const fluidcast::scene::Scene& base, const Case& c, double seconds,
        const std::vector<sph::FrontPoint>& reference) {
  auto scene = base;
  scene.solver = c.solver;
  if (c.solver == SolverKind::Dfsph) {
    if (c.density_error > 0) scene.dfsph.max_density_error = c.density_error;
    if (c.cfl > 0) scene.dfsph.cfl_number = c.cfl;
  } else if (c.speed_of_sound > 0) {
    scene.physics.speed_of_sound = c.speed_of_sound;
  }
  sph::Solver solver(scene, c.threads);
  const auto width = sph::dam_break_width(scene);
  const double g = std::abs(scene.physics.gravity.y);
  std::vector<sph::FrontPoint> front{{0.0, 1.0}};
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
      const float x_max = *std::max_element(solver.x().begin(), solver.x().end());
      front.push_back({solver.time() * std::sqrt(2 * g / *width),
                       (x_max - scene.domain.min.x + 0.5 * scene.particle_spacing) / *width});
    }
  }
  row.seconds = solver.time();
  row.wall = wall;
  const auto& t = solver.totals();
  row.steps = t.substeps;
  row.density_iterations = t.substeps ? double(t.density_iterations) / double(t.substeps) : 0;
  row.divergence_iterations = t.substeps ? double(t.divergence_iterations) / double(t.substeps) : 0;
  row.viscosity_iterations = t.substeps ? double(t.viscosity_iterations) / double(t.substeps) : 0;
  row.unconverged = t.unconverged_solves;
  row.clamped = t.repairs.positions_clamped;
  row.density_error = frames ? compression_sum / frames : 0;
  if (width && !reference.empty()) {
    row.front_error = sph::front_error(front, reference, sph::kGateReleaseShift, 0.8, 3.0, &row.front_points);
    row.ritter_excess = sph::ritter_excess(front);
    if (row.front_points == 0) row.front_error = -1;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-bench-scene: runs a scene for a simulated time with each solver and thread "
               "count; prints wall s per simulated s, substeps, mean solver iterations, the mean "
               "density error and (dam breaks) the front error against Martin & Moyce 1952."};
  std::string scene_name = "dam_break";
  std::vector<std::string> solvers{"dfsph", "wcsph"};
  std::vector<int> thread_counts{1, 2};
  double seconds = 1.0;
  float spacing = 0;
  std::vector<float> density_errors, cfls, sound_speeds;
  bool json_output = false;
  std::string reference_path;
  app.add_option("--scene", scene_name, "Built-in scene name or scene file")->capture_default_str();
  app.add_option("--solver", solvers, "Solvers to run: dfsph, wcsph")->delimiter(',')->capture_default_str();
  app.add_option("--threads", thread_counts, "Thread counts")->delimiter(',')->capture_default_str();
  app.add_option("--seconds", seconds, "Simulated seconds per run")->check(CLI::Range(1e-3, 1e4))->capture_default_str();
  app.add_option("--spacing", spacing, "Particle spacing (m) instead of the scene's")->check(CLI::PositiveNumber);
  app.add_option("--max-density-error", density_errors,
                 "DFSPH density error targets to sweep (percent; default: the scene's)")
      ->delimiter(',')->check(CLI::Range(1e-6, 10.0));
  app.add_option("--cfl", cfls, "DFSPH CFL factors to sweep (default: the scene's)")
      ->delimiter(',')->check(CLI::Range(1e-3, 2.0));
  app.add_option("--speed-of-sound", sound_speeds, "WCSPH speeds of sound to sweep (m/s; default: the scene's)")
      ->delimiter(',')->check(CLI::PositiveNumber);
  app.add_option("--reference", reference_path, "Martin & Moyce CSV (default: shared/reference)");
  app.add_flag("--json", json_output, "Print machine-readable figures instead of the table");
  CLI11_PARSE(app, argc, argv);

  fluidcast::scene::Scene scene;
  try {
    scene = fluidcast::scene::load_scene(scene_name);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluidcast-bench-scene: %s\n", e.what());
    return 2;
  }
  if (spacing > 0) scene.particle_spacing = spacing;
  if (reference_path.empty()) reference_path = sph::find_martin_moyce_reference(FLUIDCAST_SOURCE_DIR);
  const auto reference = sph::read_front_reference(reference_path);

  std::vector<Case> cases;
  for (const auto& name : solvers) {
    if (name != "dfsph" && name != "wcsph") {
      std::fprintf(stderr, "fluidcast-bench-scene: --solver: unknown solver '%s' (dfsph, wcsph)\n", name.c_str());
      return 2;
    }
    for (const int threads : thread_counts) {
      if (threads < 1) {
        std::fprintf(stderr, "fluidcast-bench-scene: --threads: %d is not a thread count\n", threads);
        return 2;
      }
      if (name == "dfsph") {
        for (const float e : density_errors.empty() ? std::vector<float>{0} : density_errors)
          for (const float c : cfls.empty() ? std::vector<float>{0} : cfls)
            cases.push_back({SolverKind::Dfsph, threads, e, c, 0});
      } else {
        for (const float c : sound_speeds.empty() ? std::vector<float>{0} : sound_speeds)
          cases.push_back({SolverKind::Wcsph, threads, 0, 0, c});
      }
    }
  }

  if (!json_output) {
    std::printf("scene %s, %.3g simulated s%s\n", scene.name.c_str(), seconds,
                reference.empty() ? " (no Martin & Moyce reference found: no front error)" : "");
    std::printf("%-6s %3s %7s %-14s %9s %7s %7s %7s %7s %10s %10s %6s %7s %8s\n", "solver", "thr", "N",
                "setting", "wall/sim", "steps", "it dens", "it div", "it visc", "rho err %", "max err %",
                "unconv", "clamped", "front");
  }
  nlohmann::json out = nlohmann::json::array();
  for (const Case& c : cases) {
    const Row r = run(scene, c, seconds, reference);
    const double per_second = r.seconds > 0 ? r.wall / r.seconds : 0;
    char setting[64];
    if (c.solver == SolverKind::Dfsph)
      std::snprintf(setting, sizeof setting, "e%.3g%% cfl%.3g",
                    c.density_error > 0 ? c.density_error : scene.dfsph.max_density_error,
                    c.cfl > 0 ? c.cfl : scene.dfsph.cfl_number);
    else
      std::snprintf(setting, sizeof setting, "c=%s", c.speed_of_sound > 0 ? std::to_string(c.speed_of_sound).substr(0, 5).c_str() : "auto");
    if (json_output) {
      out.push_back({{"scene", scene.name}, {"solver", name_of(c.solver)}, {"threads", c.threads},
                     {"particles", r.particles}, {"setting", setting},
                     {"max_density_error_target_percent", c.solver == SolverKind::Dfsph ? (c.density_error > 0 ? c.density_error : scene.dfsph.max_density_error) : 0.0f},
                     {"cfl", c.solver == SolverKind::Dfsph ? (c.cfl > 0 ? c.cfl : scene.dfsph.cfl_number) : scene.time_stepping.cfl_number},
                     {"speed_of_sound", c.speed_of_sound},
                     {"speed_of_sound_used", c.solver == SolverKind::Wcsph ? r.speed_of_sound_used : 0.0},
                     {"simulated_seconds", r.seconds}, {"wall_seconds", r.wall},
                     {"wall_per_simulated_second", per_second},
                     {"real_time_factor", r.wall > 0 ? r.seconds / r.wall : 0}, {"steps", r.steps},
                     {"mean_density_iterations", r.density_iterations},
                     {"mean_divergence_iterations", r.divergence_iterations},
                     {"mean_viscosity_iterations", r.viscosity_iterations},
                     {"mean_density_error_percent", 100 * r.density_error},
                     {"max_frame_density_error_percent", 100 * r.max_density_error},
                     {"unconverged_solves", r.unconverged}, {"positions_clamped", r.clamped},
                     {"front_error", r.front_error >= 0 ? nlohmann::json(r.front_error) : nlohmann::json()},
                     {"front_points", r.front_points}, {"ritter_excess", r.ritter_excess}});
    } else {
      char front[16] = "-";
      if (r.front_error >= 0) std::snprintf(front, sizeof front, "%.1f%%", 100 * r.front_error);
      std::printf("%-6s %3d %7zu %-14s %9.3f %7llu %7.2f %7.2f %7.2f %10.4f %10.4f %6llu %7llu %8s\n",
                  name_of(c.solver), c.threads, r.particles, setting, per_second,
                  static_cast<unsigned long long>(r.steps), r.density_iterations, r.divergence_iterations,
                  r.viscosity_iterations,
                  100 * r.density_error, 100 * r.max_density_error,
                  static_cast<unsigned long long>(r.unconverged), static_cast<unsigned long long>(r.clamped), front);
      std::fflush(stdout);
    }
  }
  if (json_output) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
