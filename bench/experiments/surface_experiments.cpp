#include "surface_experiments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "scene/scene.hpp"
#include "sph/solver.hpp"
#include "surface/field_function.hpp"
#include "surface/field_lattice.hpp"
#include "surface/marching_cubes.hpp"

namespace fluidcast::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;
using surface::Aabb;
using surface::FieldFunction;
using surface::FieldKind;
using surface::FieldLattice;
using surface::Metaball;
using surface::TriangleMesh;

/// The solver's particles after `seconds` of `scene_name`, as metaballs of the scene's radius.
std::vector<Metaball> solver_frame(scene::Scene s, double seconds, int threads, Aabb& domain) {
  sph::Solver solver(s, threads);
  while (solver.time() < seconds - 1e-9) solver.advance_frame();
  const float radius = s.render.particle_radius > 0 ? s.render.particle_radius : s.particle_spacing;
  std::vector<Metaball> balls(solver.size());
  for (std::size_t i = 0; i < solver.size(); ++i) balls[i] = {solver.x()[i], solver.y()[i], solver.z()[i], radius};
  domain.min = {s.domain.min.x, s.domain.min.y, s.domain.min.z};
  domain.max = {s.domain.max.x, s.domain.max.y, s.domain.max.z};
  return balls;
}

/// One CPU frame: lattice covering the balls, field sampled, surface extracted.
TriangleMesh surface_of(const std::vector<Metaball>& balls, const FieldFunction& field, const Aabb& domain,
                        int grid, float iso) {
  FieldLattice lattice = FieldLattice::covering(balls, field, domain, grid);
  lattice.sample(balls, field);
  return surface::extract_isosurface(lattice, iso);
}

/// Median wall milliseconds of `repeats` frames, the last mesh in `mesh`.
double median_frame_ms(const std::vector<Metaball>& balls, const FieldFunction& field, const Aabb& domain,
                       int grid, float iso, int repeats, TriangleMesh& mesh) {
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    mesh = surface_of(balls, field, domain, grid, iso);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

/// Nearest-vertex distances from one mesh to another (a hash grid over the reference vertices).
class VertexDistance {
 public:
  VertexDistance(const TriangleMesh& reference, float cell) : reference_(reference), cell_(cell) {
    for (std::uint32_t i = 0; i < reference.vertices.size(); ++i) cells_[key(reference.vertices[i])].push_back(i);
  }
  /// Distance from `p` to the nearest reference vertex within 1.5 cells (else 1.5 cells).
  [[nodiscard]] double distance(const std::array<float, 3>& p) const {
    double best = 1.5 * cell_;
    const auto c = coords(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (const auto i : it->second) {
            const auto& q = reference_.vertices[i];
            const double d = std::sqrt(double(p[0] - q[0]) * (p[0] - q[0]) + double(p[1] - q[1]) * (p[1] - q[1]) +
                                       double(p[2] - q[2]) * (p[2] - q[2]));
            best = std::min(best, d);
          }
        }
    return best;
  }

 private:
  [[nodiscard]] std::array<long, 3> coords(const std::array<float, 3>& p) const {
    return {std::lround(std::floor(p[0] / cell_)), std::lround(std::floor(p[1] / cell_)),
            std::lround(std::floor(p[2] / cell_))};
  }
  static long long pack(long i, long j, long k) {
    return (static_cast<long long>(i) & 0x1fffff) | ((static_cast<long long>(j) & 0x1fffff) << 21) |
           ((static_cast<long long>(k) & 0x1fffff) << 42);
  }
  [[nodiscard]] long long key(const std::array<float, 3>& p) const {
    const auto c = coords(p);
    return pack(c[0], c[1], c[2]);
  }
  const TriangleMesh& reference_;
  float cell_;
  std::unordered_map<long long, std::vector<std::uint32_t>> cells_;
};

/// Mean and max of a list.
struct Spread {
  double mean = kNaN, max = kNaN;
};
Spread spread(const std::vector<double>& values) {
  if (values.empty()) return {};
  Spread s{0, 0};
  for (const double v : values) s.mean += v, s.max = std::max(s.max, v);
  s.mean /= static_cast<double>(values.size());
  return s;
}

}  // namespace

ResultTable run_marching_cubes_grid(const ExperimentOptions& options) {
  ResultTable table("marching_cubes_grid",
                    {"grid", "sphere_max_error_rel", "sphere_mean_error_rel", "frame_mean_distance_radii",
                     "frame_max_distance_radii", "frame_ms", "triangles"});
  const std::vector<int> grids = options.quick ? std::vector<int>{32, 64, 128}
                                               : std::vector<int>{32, 48, 64, 96, 128, 192, 256};
  const int reference_grid = grids.back();
  const int repeats = options.quick ? 1 : 3;

  // The exact sphere: one compact ball, a = 0.1 m, centre off the lattice, iso 0.25 -> r* = a.
  const FieldFunction compact{};
  const float iso = 0.25f;
  const Metaball ball{0.5123f, 0.4871f, 0.5057f, 0.1f};
  const Aabb unit{};
  const double r_star = compact.lone_ball_surface_radius(ball.radius, iso);

  // A real frame: the built-in dam break at 0.02 m after 0.3 s of collapse.
  scene::Scene dam = scene::load_scene("dam_break");
  dam.particle_spacing = 0.02f;
  dam.render.particle_radius = 0.02f;
  Aabb dam_domain;
  const auto frame = solver_frame(dam, options.quick ? 0.1 : 0.3, options.threads, dam_domain);
  TriangleMesh reference;
  (void)median_frame_ms(frame, compact, dam_domain, reference_grid, iso, 1, reference);
  const float reference_spacing = 1.0f / static_cast<float>(reference_grid);  // longest side 1 m
  const VertexDistance to_reference(reference, 2.0f * reference_spacing);

  for (const int grid : grids) {
    const std::vector<Metaball> one{ball};
    const TriangleMesh sphere = surface_of(one, compact, unit, grid, iso);
    std::vector<double> sphere_errors;
    for (const auto& v : sphere.vertices) {
      const double r = std::sqrt(double(v[0] - ball.x) * (v[0] - ball.x) + double(v[1] - ball.y) * (v[1] - ball.y) +
                                 double(v[2] - ball.z) * (v[2] - ball.z));
      sphere_errors.push_back(std::abs(r - r_star) / r_star);
    }
    TriangleMesh mesh;
    const double ms = median_frame_ms(frame, compact, dam_domain, grid, iso, grid >= 192 ? 1 : repeats, mesh);
    std::vector<double> distances;
    for (const auto& v : mesh.vertices) distances.push_back(to_reference.distance(v) / dam.render.particle_radius);
    const Spread s = spread(sphere_errors), d = spread(distances);
    table.add_row(fmt::format("grid {}", grid),
                  {static_cast<double>(grid), s.max, s.mean, grid == reference_grid ? 0.0 : d.mean,
                   grid == reference_grid ? 0.0 : d.max, ms, static_cast<double>(mesh.triangle_count())});
  }
  table.add_note(fmt::format(
      "sphere: lone compact ball a = 0.1 m in the unit cube, iso 0.25, r* = {:.3f} m, error |r - r*|/r* per vertex; "
      "frame: built-in dam break at dx = 0.02 m ({} balls, radius 0.02 m, longest side 1 m), vertex distance to "
      "the nearest vertex of the {}^3 surface (capped at 3 reference cells), in ball radii; ms = lattice + "
      "sampling + extraction on the CPU reference, median of {}",
      r_star, frame.size(), reference_grid, repeats));
  return table;
}

ResultTable run_field_function(const ExperimentOptions& options) {
  ResultTable table("field_function", {"kind", "cutoff_scale", "iso", "mean_deviation_radii",
                                       "max_deviation_radii", "frame_ms", "triangles"});
  const int grid = options.quick ? 64 : 128;
  const int repeats = options.quick ? 1 : 3;
  // The seed program's setting: the seed_box scene (100 balls, radius 0.07 m) after 0.5 s.
  scene::Scene seed = scene::load_scene("seed_box");
  Aabb domain;
  const auto balls = solver_frame(seed, 0.5, options.threads, domain);
  const float radius = seed.render.particle_radius;

  TriangleMesh mesh;
  const FieldFunction compact{};
  const double compact_ms = median_frame_ms(balls, compact, domain, grid, 0.25f, repeats, mesh);
  table.add_row("compact R=1.41a", {0, compact.radius_scale, 0.25, kNaN, kNaN, compact_ms,
                                    static_cast<double>(mesh.triangle_count())});
  const std::vector<float> cutoffs = options.quick ? std::vector<float>{2, 4} : std::vector<float>{1.5f, 2, 3, 4, 6, 8};
  // The "uncut" reference: a cut-off of 30 a covers the whole unit cube from every ball. Its iso
  // is its value one radius above the highest ball, so the reference surface passes there; the
  // cut fields use the same iso (a fixed iso draws a dome: the inverse sums grow with N).
  constexpr float kUncutScale = 30.0f;
  const Metaball top = *std::max_element(balls.begin(), balls.end(), [](const Metaball& a, const Metaball& b) { return a.y < b.y; });
  for (const FieldKind kind : {FieldKind::inverse_square, FieldKind::inverse_linear}) {
    const FieldFunction uncut{kind, compact.radius_scale, kUncutScale};
    double iso_sum = 0;
    for (const auto& b : balls) {
      const float dx = b.x - top.x, dy = b.y - (top.y + radius), dz = b.z - top.z;
      iso_sum += uncut.value(dx * dx + dy * dy + dz * dz, b.radius);
    }
    const float iso = static_cast<float>(iso_sum);
    TriangleMesh reference;
    const double uncut_ms = median_frame_ms(balls, uncut, domain, grid, iso, 1, reference);
    const VertexDistance to_reference(reference, radius);
    table.add_row(fmt::format("{} uncut (Rc={:g}a)", surface::field_kind_name(kind), kUncutScale),
                  {static_cast<double>(static_cast<int>(kind)), kUncutScale, iso, 0.0, 0.0, uncut_ms,
                   static_cast<double>(reference.triangle_count())});
    for (const float rc : cutoffs) {
      FieldFunction field{kind, compact.radius_scale, rc};
      const double ms = median_frame_ms(balls, field, domain, grid, iso, repeats, mesh);
      // Both ways: cut vertices to the uncut surface, and uncut vertices to the cut surface (what
      // the cut lost shows only in the second); distances capped at 1.5 radii.
      std::vector<double> deviation;
      for (const auto& v : mesh.vertices) deviation.push_back(to_reference.distance(v) / radius);
      const VertexDistance to_cut(mesh, radius);
      for (const auto& v : reference.vertices) deviation.push_back(to_cut.distance(v) / radius);
      const Spread d = spread(deviation);
      table.add_row(fmt::format("{} Rc={:g}a", surface::field_kind_name(kind), rc),
                    {static_cast<double>(static_cast<int>(kind)), rc, iso, d.mean, d.max, ms,
                     static_cast<double>(mesh.triangle_count())});
    }
  }
  table.add_note(fmt::format(
      "seed_box scene after 0.5 s ({} balls, radius {} m), grid {} over the unit cube; uncut = cut-off 30 a (the "
      "whole cube); iso of each inverse field = its uncut value one radius above the highest ball; deviation = "
      "nearest-vertex distance between the cut and the uncut surface, both ways (capped at 1.5 radii), in ball "
      "radii; no triangles = the cut field never reaches that iso; compact has no uncut form",
      balls.size(), radius, grid));
  return table;
}

}  // namespace fluidcast::bench
