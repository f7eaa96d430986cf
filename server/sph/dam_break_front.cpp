#include "sph/dam_break_front.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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

std::string find_martin_moyce_reference(const std::string& source_dir) {
  const std::string name = "dam_break_martin_moyce_1952.csv";
  for (const std::string& dir : {source_dir + "/../shared/reference", source_dir + "/shared/reference",
                                 std::string("/work/shared/reference")}) {
    const std::string path = dir + "/" + name;
    if (std::filesystem::exists(path)) return path;
  }
  return {};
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
