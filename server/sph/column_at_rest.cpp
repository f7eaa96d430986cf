#include "sph/column_at_rest.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "sph/kernels.hpp"

namespace fluidcast::sph {
namespace {

/// The SPH pressure field: the Shepard-normalised kernel interpolant
/// p(x_i) = sum_j V_j p_j W_ij / sum_j V_j W_ij, V_j = m / rho_j, W from `weight(r^2)` over the
/// fluid neighbours within the support (all neighbours are fluid here), found on cells of the
/// support radius.
class ShepardPressure {
 public:
  explicit ShepardPressure(const Solver& solver) : solver_(solver), h_(solver.parameters().support_radius) {
    const Box3f& d = solver.parameters().domain;
    origin_[0] = d.min.x, origin_[1] = d.min.y, origin_[2] = d.min.z;
    const float extent[3] = {d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z};
    for (int a = 0; a < 3; ++a) cells_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / h_)) + 1);
    start_.assign(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2] + 1, 0);
    std::vector<std::size_t> cell_of(solver.size());
    for (std::size_t i = 0; i < solver.size(); ++i) {
      cell_of[i] = cell(coord(solver.x()[i], 0), coord(solver.y()[i], 1), coord(solver.z()[i], 2));
      ++start_[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(solver.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < solver.size(); ++i) order_[fill[cell_of[i]]++] = i;
  }

  template <class Weight>
  double at(std::size_t i, Weight&& weight) const {
    const float xi = solver_.x()[i], yi = solver_.y()[i], zi = solver_.z()[i];
    const int cx = coord(xi, 0), cy = coord(yi, 1), cz = coord(zi, 2);
    double weighted = 0, weights = 0;
    for (int a = std::max(cx - 1, 0); a <= std::min(cx + 1, cells_[0] - 1); ++a)
      for (int b = std::max(cy - 1, 0); b <= std::min(cy + 1, cells_[1] - 1); ++b)
        for (int c = std::max(cz - 1, 0); c <= std::min(cz + 1, cells_[2] - 1); ++c) {
          const std::size_t k = cell(a, b, c);
          for (std::size_t q = start_[k]; q < start_[k + 1]; ++q) {
            const std::size_t j = order_[q];
            const float dx = xi - solver_.x()[j], dy = yi - solver_.y()[j], dz = zi - solver_.z()[j];
            const float r2 = dx * dx + dy * dy + dz * dz;
            if (!(r2 < h_ * h_)) continue;
            const double w = weight(r2) / solver_.densities()[j];
            weighted += w * solver_.pressures()[j];
            weights += w;
          }
        }
    return weighted / weights;
  }

 private:
  [[nodiscard]] int coord(float v, int axis) const {
    const int c = static_cast<int>(std::floor((v - origin_[axis]) / h_));
    return std::clamp(c, 0, cells_[axis] - 1);
  }
  [[nodiscard]] std::size_t cell(int a, int b, int c) const {
    return (static_cast<std::size_t>(a) * cells_[1] + b) * cells_[2] + c;
  }
  const Solver& solver_;
  float h_;
  float origin_[3] = {0, 0, 0};
  int cells_[3] = {1, 1, 1};
  std::vector<std::size_t> start_, order_;
};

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

template <class Weight>
ColumnRun run_with(Solver& solver, double width, double height, double spacing, Weight&& weight) {
  const double rho0 = solver.parameters().rest_density, g = 9.81, h = solver.parameters().support_radius;
  ColumnRun run;
  int thin = 0;
  // Per frame after settling: the integral of the slope over its substeps, and their duration.
  std::vector<double> slope_time, frame_time;
  const auto slope_now = [&] {
    const auto started = std::chrono::steady_clock::now();
    struct Lap {
      std::chrono::steady_clock::time_point from;
      double& into;
      ~Lap() { into += std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count(); }
    } lap{started, run.measuring_seconds};
    double top = 0;
    for (const float y : solver.y()) top = std::max<double>(top, y);
    int count = 0;
    const ShepardPressure field(solver);
    const double slope = pressure_slope(solver, width, top, h, [&](std::size_t i) { return field.at(i, weight); }, count);
    if (count <= 20) ++thin;
    return -slope / (rho0 * g);
  };
  for (int frame = 0; frame < kColumnEndFrames; ++frame) {
    if (frame < kColumnSettleFrames) {
      solver.advance_frame();
    } else {
      double integral = 0, duration = 0;
      solver.advance_frame([&](double dt) {
        integral += slope_now() * dt;
        duration += dt;
      });
      slope_time.push_back(integral);
      frame_time.push_back(duration);
    }
    if (frame + 1 == kColumnSettleFrames) run.settling_repairs = solver.totals().repairs;
    if (frame == 0) {
      run.first_frame_density_iterations = solver.totals().density_iterations;
      run.first_frame_steps = solver.totals().substeps;
    }
    if (frame < kColumnSettleFrames) continue;
    double top = 0;
    for (const float y : solver.y()) top = std::max<double>(top, y);
    const double column = top + 0.5 * spacing;
    run.worst_height = std::max(run.worst_height, std::abs(column / height - 1.0));
    double density_error = 0;
    int below = 0;
    for (std::size_t i = 0; i < solver.size(); ++i) {
      if (solver.y()[i] > column - h) continue;
      density_error += std::abs(solver.densities()[i] / rho0 - 1.0);
      ++below;
    }
    if (below <= 100) ++thin;
    run.worst_density = std::max(run.worst_density, density_error / std::max(below, 1));
    ++run.frames;
  }
  run.repairs = solver.totals().repairs;
  run.repairs.speed_limited -= run.settling_repairs.speed_limited;
  run.repairs.non_finite -= run.settling_repairs.non_finite;
  run.repairs.positions_clamped -= run.settling_repairs.positions_clamped;
  for (std::size_t start = 0; start + kColumnSlopeWindow <= slope_time.size(); ++start) {
    double integral = 0, duration = 0;
    for (std::size_t k = start; k < start + kColumnSlopeWindow; ++k) {
      integral += slope_time[k];
      duration += frame_time[k];
    }
    const double mean = integral / duration;
    run.min_slope = std::min(run.min_slope, mean);
    run.max_slope = std::max(run.max_slope, mean);
    run.worst_slope = std::max(run.worst_slope, std::abs(mean - 1.0));
    ++run.windows;
  }
  run.thin_frames = thin;
  return run;
}


}  // namespace

scene::Scene column_at_rest(const scene::Scene& dam_break, int per_width) {
  scene::Scene scene = dam_break;
  const Box3f column = scene.blocks.at(0).box;
  const double width = column.max.x - column.min.x;
  scene.particle_spacing = static_cast<float>(width / per_width);
  scene.domain.max.x = column.max.x;
  scene.domain.max.z = column.max.z;
  scene.name = dam_break.name + "_column_a" + std::to_string(per_width);
  return scene;
}

ColumnRun run_column_at_rest(Solver& solver, double width, double height) {
  const Kernels kernels(solver.parameters().support_radius);
  const double spacing = solver.parameters().particle_spacing;
  if (solver.solver_kind() == scene::SolverKind::Dfsph)
    return run_with(solver, width, height, spacing, [&](float r2) { return kernels.cubic(std::sqrt(r2)); });
  return run_with(solver, width, height, spacing, [&](float r2) { return kernels.poly6(r2); });
}

}  // namespace fluidcast::sph
