#include "sph/particle_set.hpp"

#include "sph/parallel_thresholds.hpp"

#include <algorithm>
#include <cassert>

namespace fluidcast::sph {

double ParticleSet::mean_compression(double rest_density) const {
  double compression = 0;
  for (const float rho : density) compression += std::max(0.0, rho / rest_density - 1.0);
  return density.empty() ? 0.0 : compression / static_cast<double>(density.size());
}

void ParticleSet::resize(std::size_t n, bool with_xsph) {
  for (auto* a : {&x, &y, &z, &vx, &vy, &vz, &density, &pressure, &pressure_term, &ax, &ay, &az}) a->resize(n);
  id.resize(n);
  for (auto* a : {&xsph_x, &xsph_y, &xsph_z}) a->resize(with_xsph ? n : 0);
}

void ParticleSet::permute(std::span<const std::uint32_t> order) {
  assert(order.size() == size());
  const auto count = static_cast<std::int64_t>(order.size());
  scratch_.resize(order.size());
  for (auto* a : {&x, &y, &z, &vx, &vy, &vz, &kappa_density, &kappa_divergence}) {
    if (a->size() != order.size()) continue;
    const float* source = a->data();
    float* target = scratch_.data();
#pragma omp parallel for schedule(static) if(count > kParallelStreamingLoop)
    for (std::int64_t k = 0; k < count; ++k) target[k] = source[order[static_cast<std::size_t>(k)]];
    a->swap(scratch_);
  }
  scratch_ids_.resize(order.size());
#pragma omp parallel for schedule(static) if(count > kParallelStreamingLoop)
  for (std::int64_t k = 0; k < count; ++k)
    scratch_ids_[static_cast<std::size_t>(k)] = id[order[static_cast<std::size_t>(k)]];
  id.swap(scratch_ids_);
}

std::size_t ParticleSet::bytes() const {
  std::size_t floats = scratch_.capacity();
  for (const auto* a : {&x, &y, &z, &vx, &vy, &vz, &density, &pressure, &pressure_term, &ax, &ay, &az, &xsph_x,
                        &xsph_y, &xsph_z, &kappa_density, &kappa_divergence})
    floats += a->capacity();
  return floats * sizeof(float) +
         (id.capacity() + scratch_ids_.capacity() + neighbour_word_offset.capacity()) * sizeof(std::uint32_t) +
         neighbour_words.capacity() * sizeof(std::uint64_t);
}

}  // namespace fluidcast::sph
