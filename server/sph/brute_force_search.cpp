#include "sph/brute_force_search.hpp"

#include "sph/parallel_thresholds.hpp"

#include <cstddef>

#include "sph/kernels.hpp"

namespace fluidcast::sph {

void BruteForceSearch::neighbours(float px, float py, float pz, float radius,
                                  std::vector<std::uint32_t>& out) const {
  out.clear();
  const float r2 = radius * radius;
  for (std::size_t j = 0; j < x_.size(); ++j) {
    const float dx = px - x_[j];
    const float dy = py - y_[j];
    const float dz = pz - z_[j];
    if (dx * dx + dy * dy + dz * dz < r2) out.push_back(static_cast<std::uint32_t>(j));
  }
}

void BruteForceSearch::poly6_density(float support_radius, float particle_mass,
                                     std::span<float> density) const {
  const Kernels kernels(support_radius);
  const float h2 = kernels.support_radius_squared();
  const auto count = static_cast<std::int64_t>(x_.size());
#pragma omp parallel for schedule(static) if(count > kParallelNeighbourLoop)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    float sum = 0.0f;
    for (std::size_t j = 0; j < x_.size(); ++j) {
      const float dx = x_[i] - x_[j];
      const float dy = y_[i] - y_[j];
      const float dz = z_[i] - z_[j];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const float d = r2 < h2 ? h2 - r2 : 0.0f;
      sum += d * d * d;
    }
    density[i] = particle_mass * kernels.poly6_norm() * sum;
  }
}

}  // namespace fluidcast::sph
