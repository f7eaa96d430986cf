#include "sph/dam_break_front.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace fluidcast::sph {

std::vector<FrontPoint> read_front_reference(const std::string& path) {
  std::vector<FrontPoint> points;
  std::ifstream file(path);
  if (!file) return points;
  std::string line;
  std::getline(file, line);  // header
  while (std::getline(file, line)) {
    std::istringstream fields(line);
    FrontPoint p;
    char comma = 0;
    if (fields >> p.T >> comma >> p.Z) points.push_back(p);
  }
  return points;
}

std::string reference_dir(const std::string& source_dir) { return source_dir + "/tests/data/reference"; }

std::vector<ReferenceSeries> read_dam_break_references(const std::string& source_dir) {
  std::vector<ReferenceSeries> series{
      {"Martin & Moyce 1952, a = 2.25 in", "dam_break_martin_moyce_1952.csv", {}},
      {"Martin & Moyce 1952, a = 1.125 in", "dam_break_martin_moyce_1952_small.csv", {}},
      {"Koshizuka & Oka 1996", "dam_break_koshizuka_oka_1996.csv", {}},
  };
  for (auto& s : series) s.points = read_front_reference(reference_dir(source_dir) + "/" + s.file);
  return series;
}

FrontMeasures measure_front(std::span<const float> x, double x_wall, double spacing, double width) {
  FrontMeasures m{x_wall, x_wall, x_wall};
  if (x.empty() || !(spacing > 0) || !(width > 0)) return m;
  std::vector<float> sorted(x.begin(), x.end());
  m.farthest = *std::max_element(sorted.begin(), sorted.end());
  const std::size_t k = static_cast<std::size_t>(std::floor(0.98 * static_cast<double>(sorted.size() - 1)));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  m.p98 = sorted[k];
  // Cells of dx / 16 from the wall to past the farthest particle; each holds the mean height over
  // its length, from the overlap of every particle's slab [x - dx/2, x + dx/2] with it.
  const double cell = spacing / 16.0;
  const double end = std::max(m.farthest, x_wall) + spacing;
  const std::size_t cells = static_cast<std::size_t>(std::ceil((end - x_wall) / cell)) + 1;
  std::vector<double> height(cells, 0.0);
  const double per_length = spacing * spacing / width;  // height per unit overlap length / cell
  for (const float xi : x) {
    const double lo = std::max(static_cast<double>(xi) - 0.5 * spacing, x_wall);
    const double hi = static_cast<double>(xi) + 0.5 * spacing;
    if (!(hi > lo)) continue;
    auto c = static_cast<std::size_t>((lo - x_wall) / cell);
    for (; c < cells; ++c) {
      const double a = x_wall + static_cast<double>(c) * cell, b = a + cell;
      if (a >= hi) break;
      const double overlap = std::min(b, hi) - std::max(a, lo);
      if (overlap > 0) height[c] += overlap * per_length / cell;
    }
  }
  // A relative margin keeps a full single layer (height exactly dx) on the fluid's side of it.
  const double threshold = spacing * (1.0 - 1e-4);
  std::size_t c = 0;
  while (c < cells && height[c] >= threshold) ++c;
  m.leading_edge = x_wall + static_cast<double>(c) * cell;
  return m;
}

scene::Scene validation_tank(const scene::Scene& dam_break, int particles_per_width, double length,
                             int depth_layers) {
  scene::Scene s = dam_break;
  const auto a = dam_break_width(dam_break);
  if (!a) return s;
  const float dx = static_cast<float>(*a / particles_per_width);
  const float depth = dx * static_cast<float>(depth_layers);
  s.particle_spacing = dx;
  s.domain.max.x = s.domain.min.x + static_cast<float>(length);
  s.domain.max.z = s.domain.min.z + depth;
  s.blocks.at(0).box.max.z = s.blocks[0].box.min.z + depth;
  s.name = dam_break.name + "_validation_a" + std::to_string(particles_per_width);
  return s;
}

double last_comparable_time(const std::vector<FrontPoint>& reference, const scene::Scene& scene, double width) {
  const double wall_z = (scene.domain.max.x - scene.domain.min.x) / width;
  double t_last = 0;
  for (const auto& r : reference)
    if (r.Z < wall_z) t_last = std::max(t_last, r.T);
  return t_last;
}

std::optional<double> dam_break_width(const scene::Scene& scene) {
  if (scene.blocks.size() != 1 || !scene.spheres.empty() || !scene.particles.empty()) return std::nullopt;
  const Box3f& b = scene.blocks[0].box;
  const Box3f& d = scene.domain;
  const double a = b.min.x == d.min.x ? b.max.x - b.min.x : 0.0;
  const double height = b.max.y - b.min.y;
  if (!(a > 0) || b.min.y != d.min.y || std::abs(height - 2 * a) > 1e-4 * a) return std::nullopt;
  if (scene.physics.gravity.x != 0 || scene.physics.gravity.z != 0 || !(scene.physics.gravity.y < 0))
    return std::nullopt;
  return a;
}

double front_error(const std::vector<FrontPoint>& samples, const std::vector<FrontPoint>& reference,
                   double shift, double t_min, double t_max, int* compared) {
  const auto z_at = [&](double T) {
    for (std::size_t k = 1; k < samples.size(); ++k) {
      if (samples[k].T >= T) {
        const double w = (T - samples[k - 1].T) / (samples[k].T - samples[k - 1].T);
        return samples[k - 1].Z + w * (samples[k].Z - samples[k - 1].Z);
      }
    }
    return samples.back().Z;
  };
  double error = 0;
  int count = 0;
  if (!samples.empty()) {
    for (const auto& r : reference) {
      if (r.T < t_min || r.T > t_max || r.T - shift > samples.back().T) continue;
      error += std::abs(z_at(r.T - shift) - r.Z) / r.Z;
      ++count;
    }
  }
  if (compared != nullptr) *compared = count;
  return count > 0 ? error / count : 0.0;
}

double ritter_excess(const std::vector<FrontPoint>& samples) {
  double excess = -1e30;
  for (const auto& s : samples) excess = std::max(excess, s.Z - (1.0 + 2.0 * s.T));
  return excess;
}

}  // namespace fluidcast::sph
