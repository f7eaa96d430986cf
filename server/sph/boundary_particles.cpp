#include "sph/boundary_particles.hpp"

#include <cmath>

namespace fluidcast::sph {

namespace {
Box3f grown(const Box3f& box, float margin) {
  return {{box.min.x - margin, box.min.y - margin, box.min.z - margin},
          {box.max.x + margin, box.max.y + margin, box.max.z + margin}};
}
}  // namespace

BoundaryParticles::BoundaryParticles(const Box3f& domain, float spacing, int layers, float psi,
                                     float cell_size)
    : psi_(psi), grid_(grown(domain, static_cast<float>(layers) * spacing + cell_size), cell_size) {
  // Lattice points min + (i + 1/2) dx for i in [-layers, n + layers), kept when outside the box.
  const auto cells = [&](float lo, float hi) {
    return static_cast<int>(std::floor((hi - lo) / spacing + 0.5f));
  };
  const int n[3] = {cells(domain.min.x, domain.max.x), cells(domain.min.y, domain.max.y),
                    cells(domain.min.z, domain.max.z)};
  for (int k = -layers; k < n[2] + layers; ++k)
    for (int j = -layers; j < n[1] + layers; ++j)
      for (int i = -layers; i < n[0] + layers; ++i) {
        const bool outside = i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2];
        if (!outside) continue;
        x_.push_back(domain.min.x + (static_cast<float>(i) + 0.5f) * spacing);
        y_.push_back(domain.min.y + (static_cast<float>(j) + 0.5f) * spacing);
        z_.push_back(domain.min.z + (static_cast<float>(k) + 0.5f) * spacing);
      }
  grid_.build(x_, y_, z_);
  const auto order = grid_.order();
  std::vector<float> sx(order.size()), sy(order.size()), sz(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    sx[k] = x_[order[k]];
    sy[k] = y_[order[k]];
    sz[k] = z_[order[k]];
  }
  x_.swap(sx);
  y_.swap(sy);
  z_.swap(sz);
}

std::size_t BoundaryParticles::bytes() const {
  return (x_.capacity() + y_.capacity() + z_.capacity()) * sizeof(float) + grid_.bytes();
}

}  // namespace fluidcast::sph
