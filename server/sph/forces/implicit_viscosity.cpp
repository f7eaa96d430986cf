#include "sph/forces/implicit_viscosity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sph/forces/viscosity.hpp"
#include "sph/kernels.hpp"
#include "sph/parallel_thresholds.hpp"

namespace fluidcast::sph::forces {

namespace {
/// Elements per block of the deterministic dot products.
constexpr std::size_t kBlock = 512;
}  // namespace

ImplicitViscosity::ImplicitViscosity(const FluidParameters& parameters)
    : coefficient_(10.0f *
                   lattice_viscosity_correction(parameters.particle_spacing, Kernels(parameters.support_radius),
                                                parameters.particle_mass / parameters.rest_density) *
                   parameters.kinematic_viscosity),
      eta2_(0.01f * parameters.support_radius * parameters.support_radius),
      max_iterations_(parameters.max_iterations) {}

SolveResult ImplicitViscosity::solve(const PairView& pairs, ParticleSet& particles, float dt) {
  const std::size_t n = pairs.count;
  const auto count = static_cast<std::int64_t>(n);
  const float k = dt * coefficient_;
  const float* px = particles.x.data();
  const float* py = particles.y.data();
  const float* pz = particles.z.data();
  const std::uint32_t* offset = pairs.offset;
  const std::uint32_t* neighbour = pairs.neighbour;
  // The pair weights dt 2 (d + 2) nu / rho^_ij / (r^2 + eta^2), once per solve.
  weight_.resize(offset[n]);
#pragma omp parallel for schedule(static) if (count > kParallelNeighbourLoop)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
      const std::uint32_t j = neighbour[p];
      const float dx = px[i] - px[j], dy = py[i] - py[j], dz = pz[i] - pz[j];
      weight_[p] = k * 2.0f / (pairs.density[i] + pairs.density[j]) / (dx * dx + dy * dy + dz * dz + eta2_);
    }
  }
  auto& x = x_;
  auto& r = r_;
  auto& d = d_;
  auto& q = q_;
  for (auto* v : {&x, &r, &d, &q}) v->resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    x[3 * i] = particles.vx[i];
    x[3 * i + 1] = particles.vy[i];
    x[3 * i + 2] = particles.vz[i];
  }
  // out = A in.
  const auto apply = [&](const std::vector<float>& in, std::vector<float>& out) {
#pragma omp parallel for schedule(static) if (count > kParallelNeighbourLoop)
    for (std::int64_t ii = 0; ii < count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      float sx = 0.0f, sy = 0.0f, sz = 0.0f;
      for (std::uint32_t p = offset[i]; p < offset[i + 1]; ++p) {
        const std::uint32_t j = neighbour[p];
        const float dx = px[i] - px[j], dy = py[i] - py[j], dz = pz[i] - pz[j];
        const float s = weight_[p] * ((in[3 * i] - in[3 * j]) * dx + (in[3 * i + 1] - in[3 * j + 1]) * dy +
                                      (in[3 * i + 2] - in[3 * j + 2]) * dz);
        sx += s * pairs.grad_x[p];
        sy += s * pairs.grad_y[p];
        sz += s * pairs.grad_z[p];
      }
      out[3 * i] = in[3 * i] - sx;
      out[3 * i + 1] = in[3 * i + 1] - sy;
      out[3 * i + 2] = in[3 * i + 2] - sz;
    }
  };
  // Dot products by fixed blocks, summed in order: the same on any thread count.
  const auto dot = [&](const std::vector<float>& a, const std::vector<float>& b) {
    const auto blocks = static_cast<std::int64_t>((3 * n + kBlock - 1) / kBlock);
    block_sums_.resize(static_cast<std::size_t>(blocks));
#pragma omp parallel for schedule(static) if (count > kParallelStreamingLoop)
    for (std::int64_t blk = 0; blk < blocks; ++blk) {
      double sum = 0.0;
      const auto first = static_cast<std::size_t>(blk) * kBlock;
      const std::size_t end = std::min(3 * n, first + kBlock);
      for (std::size_t e = first; e < end; ++e) sum += static_cast<double>(a[e]) * b[e];
      block_sums_[static_cast<std::size_t>(blk)] = sum;
    }
    double total = 0.0;
    for (const double sum : block_sums_) total += sum;
    return total;
  };
  const double b_norm2 = dot(x, x);
  apply(x, q);
  for (std::size_t e = 0; e < 3 * n; ++e) r[e] = x[e] - q[e];  // b = v*, x0 = v*
  d = r;
  double rr = dot(r, r);
  const double target2 = 1e-8 * b_norm2;
  SolveResult result;
  while (rr > target2 && result.iterations < max_iterations_) {
    apply(d, q);
    const double dq = dot(d, q);
    if (!(dq > 0.0)) break;
    const auto alpha = static_cast<float>(rr / dq);
    for (std::size_t e = 0; e < 3 * n; ++e) {
      x[e] += alpha * d[e];
      r[e] -= alpha * q[e];
    }
    const double next = dot(r, r);
    const auto beta = static_cast<float>(next / rr);
    rr = next;
    for (std::size_t e = 0; e < 3 * n; ++e) d[e] = r[e] + beta * d[e];
    ++result.iterations;
  }
  result.error = b_norm2 > 0 ? std::sqrt(rr / b_norm2) : 0.0;
  result.converged = rr <= target2;
  for (std::size_t i = 0; i < n; ++i) {
    particles.vx[i] = x[3 * i];
    particles.vy[i] = x[3 * i + 1];
    particles.vz[i] = x[3 * i + 2];
  }
  return result;
}

std::size_t ImplicitViscosity::bytes() const {
  std::size_t bytes = block_sums_.capacity() * sizeof(double);
  for (const auto* v : {&weight_, &x_, &r_, &d_, &q_}) bytes += v->capacity() * sizeof(float);
  return bytes;
}

}  // namespace fluidcast::sph::forces
