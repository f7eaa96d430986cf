// fluidcast-bench-experiments: the speed-versus-error experiments behind docs/REPORT.md.
//   fluidcast-bench-experiments <experiment> [--quick] [--json] [--threads N]
// Each prints a table (one row per setting, unstable ones marked) or, with --json, the same
// figures for scripts/report.
#include <CLI/CLI.hpp>
#include <omp.h>

#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <string>

#include "encoding_experiments.hpp"
#include "sph_experiments.hpp"
#include "surface_experiments.hpp"

int main(int argc, char** argv) {
  using namespace fluidcast::bench;
  CLI::App app{"fluidcast speed-versus-error experiments (docs/REPORT.md)"};
  app.require_subcommand(1, 1);
  ExperimentOptions options;
  options.threads = 1;
  bool json = false;
  app.add_flag("--quick", options.quick, "Small sizes and fewer settings (CI)");
  app.add_flag("--json", json, "Print machine-readable results instead of the table");
  app.add_option("--threads", options.threads, "Solver and lattice threads (0 = OpenMP default; 1 by default: on a shared 2-core machine OpenMP barriers cost more than the second core gives)")
      ->check(CLI::NonNegativeNumber);
  const std::map<std::string, std::pair<std::string, std::function<ResultTable(const ExperimentOptions&)>>>
      experiments{
          {"time-stepping", {"1. CFL factor and fixed steps: dam-break front error vs cost", run_time_stepping}},
          {"equation-of-state", {"2. Tait vs ideal gas: hydrostatic density error vs cost", run_equation_of_state}},
          {"resolution", {"3. particles per column width: front error vs cost", run_resolution}},
          {"boundary-model", {"4. bouncing box vs boundary particles: wall pressure error vs cost", run_boundary_model}},
          {"mc-grid", {"5. marching-cubes grid: surface error vs ms per frame (CPU)", run_marching_cubes_grid}},
          {"field-function", {"6. field function and cut-off: deviation vs ms per frame (CPU)", run_field_function}},
          {"encoding", {"7. f32/q16 wire and none/lz4/zstd recordings: bytes vs error", run_encoding}},
      };
  for (const auto& [name, entry] : experiments) app.add_subcommand(name, entry.first)->fallthrough();
  CLI11_PARSE(app, argc, argv);
  if (options.threads > 0) omp_set_num_threads(options.threads);
  const std::string chosen = app.get_subcommands().front()->get_name();
  try {
    const ResultTable table = experiments.at(chosen).second(options);
    std::fputs((json ? table.json() + "\n" : table.text()).c_str(), stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluidcast-bench-experiments %s: %s\n", chosen.c_str(), e.what());
    return 1;
  }
  return 0;
}
