// fluidcast-bench-sph: times the WCSPH substep (neighbour search, density, forces, integration)
// on a block of N particles at rest under gravity (spacing dx, support 2 dx, ~30 neighbours) for
// several N and thread counts, and the brute-force density pass against the grid's.
#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sph/brute_force_search.hpp"
#include "sph/solver.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using fluidcast::sph::Solver;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// CPU seconds used by the calling thread: with one thread the work itself, whatever else the
/// (shared) machine is doing.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

fluidcast::scene::Scene block_scene(std::size_t n) {
  const float dx = 0.01f;
  const auto side = static_cast<int>(std::lround(std::cbrt(static_cast<double>(n))));
  const float length = dx * static_cast<float>(side);
  fluidcast::scene::Scene s;
  s.name = "bench_block";
  s.particle_spacing = dx;
  s.support_factor = 2.0f;
  s.domain = {{0, 0, 0}, {length, length * 1.5f, length}};
  s.blocks.push_back({{{0, 0, 0}, {length, length, length}}, {}});
  s.max_particles = 10'000'000;
  return s;
}

struct Result {
  std::size_t particles = 0;
  int threads = 1;
  double ms_per_step = 0, us_per_particle_step = 0;
  /// Main-thread CPU time per particle-step (equals the work when threads = 1).
  double cpu_us_per_particle_step = 0;
  double sort_share = 0, density_share = 0, forces_share = 0, integrate_share = 0;
  double neighbours = 0, bytes_per_particle = 0;
};

Result run_grid(std::size_t n, int threads, int steps) {
  omp_set_num_threads(threads);
  Solver solver(block_scene(n), threads);
  auto& step = solver.step();
  auto& particles = solver.particles();
  auto& grid = solver.grid();
  std::vector<double> total, sort, density, forces, integrate, cpu;
  for (int s = 0; s < steps + 2; ++s) {
    const double c0 = thread_cpu_seconds();
    const auto t0 = Clock::now();
    const auto e = step.extremes(particles);
    (void)step.integrate(particles, static_cast<float>(step.time_step(e)));
    const auto t1 = Clock::now();
    step.sort_by_cell(particles, grid);
    const auto t2 = Clock::now();
    step.compute_density(particles, grid);
    const auto t3 = Clock::now();
    step.compute_forces(particles, grid);
    const auto t4 = Clock::now();
    const double c1 = thread_cpu_seconds();
    if (s < 2) continue;  // warm-up
    cpu.push_back(c1 - c0);
    using D = std::chrono::duration<double>;
    integrate.push_back(D(t1 - t0).count());
    sort.push_back(D(t2 - t1).count());
    density.push_back(D(t3 - t2).count());
    forces.push_back(D(t4 - t3).count());
    total.push_back(D(t4 - t0).count());
  }
  Result r;
  r.particles = solver.size();
  r.threads = threads;
  const double t = median(total);
  r.ms_per_step = 1e3 * t;
  r.us_per_particle_step = 1e6 * t / static_cast<double>(r.particles);
  r.cpu_us_per_particle_step = 1e6 * median(cpu) / static_cast<double>(r.particles);
  r.sort_share = median(sort) / t;
  r.density_share = median(density) / t;
  r.forces_share = median(forces) / t;
  r.integrate_share = median(integrate) / t;
  // Neighbours within the support radius, averaged over a sample (self excluded).
  std::vector<std::uint32_t> found;
  double sum = 0;
  std::size_t sampled = 0;
  for (std::size_t i = 0; i < solver.size(); i += std::max<std::size_t>(1, solver.size() / 2000)) {
    grid.neighbours(solver.x(), solver.y(), solver.z(), solver.x()[i], solver.y()[i], solver.z()[i],
                    solver.parameters().support_radius, found);
    sum += static_cast<double>(found.size()) - 1.0;
    ++sampled;
  }
  r.neighbours = sampled ? sum / static_cast<double>(sampled) : 0.0;
  r.bytes_per_particle = static_cast<double>(solver.fluid_bytes()) / static_cast<double>(r.particles);
  return r;
}

struct BruteResult {
  std::size_t particles = 0;
  int threads = 1;
  double grid_ms = 0, brute_ms = 0;
};

BruteResult run_brute(std::size_t n, int threads, int repeats) {
  omp_set_num_threads(threads);
  Solver solver(block_scene(n), threads);
  auto& step = solver.step();
  std::vector<double> grid_times, brute_times;
  std::vector<float> density(solver.size());
  for (int k = 0; k < repeats; ++k) {
    auto t0 = Clock::now();
    step.sort_by_cell(solver.particles(), solver.grid());
    step.compute_density(solver.particles(), solver.grid());
    grid_times.push_back(seconds_since(t0));
    t0 = Clock::now();
    const fluidcast::sph::BruteForceSearch brute(solver.x(), solver.y(), solver.z());
    brute.poly6_density(solver.parameters().support_radius, solver.parameters().particle_mass, density);
    brute_times.push_back(seconds_since(t0));
  }
  return {solver.size(), threads, 1e3 * median(grid_times), 1e3 * median(brute_times)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-bench-sph: cost of one WCSPH substep per particle, thread scaling, and "
               "the uniform grid against the O(N^2) brute-force search."};
  bool json_output = false;
  std::vector<std::size_t> sizes{1000, 10000, 100000, 1000000};
  std::vector<int> thread_counts{1, 2};
  std::size_t brute_max = 20000;
  int steps = 0;
  app.add_flag("--json", json_output, "Print machine-readable figures");
  app.add_option("--sizes", sizes, "Particle counts")->delimiter(',')->capture_default_str();
  app.add_option("--threads", thread_counts, "Thread counts")->delimiter(',')->capture_default_str();
  app.add_option("--brute-max", brute_max, "Largest N for the brute-force comparison")->capture_default_str();
  app.add_option("--steps", steps, "Timed steps per case (0: about 2e6 particle-steps, 3..50)");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json out;
  out["grid"] = nlohmann::json::array();
  out["brute_force"] = nlohmann::json::array();
  if (!json_output)
    std::printf("%9s %3s %10s %12s %9s %6s %6s %7s %7s %6s %7s %7s\n", "N", "thr", "ms/step",
                "us/particle", "cpu us/p", "nbrs", "B/part", "search", "density", "forces", "integr", "speedup");
  for (const std::size_t n : sizes) {
    const int s = steps > 0 ? steps : static_cast<int>(std::clamp<std::size_t>(2'000'000 / n, 3, 50));
    double one_thread = 0;
    for (const int threads : thread_counts) {
      const Result r = run_grid(n, threads, s);
      if (threads == 1) one_thread = r.ms_per_step;
      const double speedup = one_thread > 0 ? one_thread / r.ms_per_step : 0.0;
      if (json_output) {
        out["grid"].push_back({{"particles", r.particles}, {"threads", r.threads},
                               {"ms_per_step", r.ms_per_step},
                               {"us_per_particle_step", r.us_per_particle_step},
                               {"cpu_us_per_particle_step", r.cpu_us_per_particle_step},
                               {"neighbours_per_particle", r.neighbours},
                               {"bytes_per_particle", r.bytes_per_particle},
                               {"share_search", r.sort_share}, {"share_density", r.density_share},
                               {"share_forces", r.forces_share},
                               {"share_integration", r.integrate_share},
                               {"speedup_vs_1_thread", speedup}, {"steps", s}});
      } else {
        std::printf("%9zu %3d %10.3f %12.3f %9.3f %6.1f %6.0f %6.0f%% %6.0f%% %5.0f%% %6.0f%% %6.2fx\n",
                    r.particles, r.threads, r.ms_per_step, r.us_per_particle_step,
                    r.cpu_us_per_particle_step, r.neighbours,
                    r.bytes_per_particle, 100 * r.sort_share, 100 * r.density_share,
                    100 * r.forces_share, 100 * r.integrate_share, speedup);
        std::fflush(stdout);
      }
    }
  }
  if (!json_output)
    std::printf("\n%9s %3s %12s %12s %8s   (search + density pass)\n", "N", "thr", "grid ms",
                "brute ms", "ratio");
  for (const std::size_t n : sizes) {
    if (n > brute_max) continue;
    for (const int threads : thread_counts) {
      const BruteResult b = run_brute(n, threads, 3);
      if (json_output) {
        out["brute_force"].push_back({{"particles", b.particles}, {"threads", b.threads},
                                      {"grid_ms", b.grid_ms}, {"brute_force_ms", b.brute_ms},
                                      {"ratio", b.brute_ms / b.grid_ms}});
      } else {
        std::printf("%9zu %3d %12.3f %12.3f %7.0fx\n", b.particles, b.threads, b.grid_ms,
                    b.brute_ms, b.brute_ms / b.grid_ms);
        std::fflush(stdout);
      }
    }
  }
  if (json_output) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
