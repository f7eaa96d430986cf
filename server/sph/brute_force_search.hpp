#pragma once
/// The O(N^2) reference neighbour search: every pair is tested. Kept for tests (the grid must
/// return exactly its sets) and for the benchmark's comparison.

#include <cstdint>
#include <span>
#include <vector>

namespace fluidcast::sph {

/// Exhaustive neighbour search over a set of positions (structure of arrays).
class BruteForceSearch {
 public:
  /// Borrows the positions; they must outlive the search.
  BruteForceSearch(std::span<const float> x, std::span<const float> y, std::span<const float> z)
      : x_(x), y_(y), z_(z) {}

  /// Indices j with |p - x_j|^2 < radius^2, ascending (the same float arithmetic as the grid).
  void neighbours(float px, float py, float pz, float radius, std::vector<std::uint32_t>& out) const;

  /// SPH density by poly6 summation over all pairs (the benchmark's brute-force step);
  /// `density` must have one entry per particle.
  void poly6_density(float support_radius, float particle_mass, std::span<float> density) const;

 private:
  std::span<const float> x_, y_, z_;
};

}  // namespace fluidcast::sph
