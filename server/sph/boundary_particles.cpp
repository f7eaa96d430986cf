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
                                     float cell_size, const std::vector<Vec3f>& sheet, float rest_density,
                                     const std::function<float(float)>& kernel)
    : psi_(psi), sheet_size_(sheet.size()), grid_(grown(domain, static_cast<float>(layers) * spacing + cell_size), cell_size) {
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
  const std::size_t walls = x_.size();
  for (const auto& p : sheet) {
    x_.push_back(p.x);
    y_.push_back(p.y);
    z_.push_back(p.z);
  }
  grid_.build(x_, y_, z_);
  const auto order = grid_.order();
  std::vector<float> sx(order.size()), sy(order.size()), sz(order.size());
  sheet_.assign(order.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    sx[k] = x_[order[k]];
    sy[k] = y_[order[k]];
    sz[k] = z_[order[k]];
    sheet_[k] = order[k] >= walls ? 1 : 0;
  }
  x_.swap(sx);
  y_.swap(sy);
  z_.swap(sz);
  psis_.assign(x_.size(), psi_);
  if (sheet_size_ == 0) return;
  const float h2 = cell_size * cell_size;
  for (std::size_t b = 0; b < x_.size(); ++b) {
    if (!sheet_[b]) continue;
    double sum = 0.0;
    grid_.for_each_candidate_range(x_[b], y_[b], z_[b], [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t c = begin; c < end; ++c) {
        const float dx = x_[b] - x_[c], dy = y_[b] - y_[c], dz = z_[b] - z_[c];
        const float r2 = dx * dx + dy * dy + dz * dz;
        if (r2 < h2) sum += kernel(r2);
      }
    });
    psis_[b] = static_cast<float>(rest_density / sum);
  }
}

std::size_t BoundaryParticles::bytes() const {
  return (x_.capacity() + y_.capacity() + z_.capacity() + psis_.capacity()) * sizeof(float) + sheet_.capacity() +
         grid_.bytes();
}

}  // namespace fluidcast::sph
