#pragma once
/// The fluid particles as a structure of arrays, kept in grid-cell order so that the
/// neighbour loops stream through memory.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fluidcast::sph {

/// Per-particle state (positions, velocities, the particle's original index) and the per-step
/// fields (density, pressure, acceleration, XSPH correction).
struct ParticleSet {
  std::vector<float> x, y, z;
  std::vector<float> vx, vy, vz;
  /// Original index of each particle (its place in the scene's initial list).
  std::vector<std::uint32_t> id;
  std::vector<float> density, pressure;
  /// p / rho^2, the particle's share of the symmetric pressure force.
  std::vector<float> pressure_term;
  std::vector<float> ax, ay, az;
  /// XSPH velocity correction (only allocated when XSPH is on).
  std::vector<float> xsph_x, xsph_y, xsph_z;
  /// Which grid candidates of each particle are its neighbours (0 < r < h), found by the density
  /// pass and reused by the force pass: bit k of particle i's words (from word
  /// `neighbour_word_offset[i]` on) is the k-th candidate in the grid's range order. Four 64-bit
  /// words cover the ~216 candidates of an interior particle: 36 bytes instead of recomputing
  /// the 216 distances, or 4 bytes per stored neighbour index.
  std::vector<std::uint32_t> neighbour_word_offset;
  std::vector<std::uint64_t> neighbour_words;
  /// DFSPH: the pressure k (m^2/s^2) each solve applied in the last step (density, divergence),
  /// the next step's warm start; empty with WCSPH. Permuted with the state.
  std::vector<float> kappa_density, kappa_divergence;

  /// Number of particles.
  [[nodiscard]] std::size_t size() const { return x.size(); }
  /// Sizes every array for `n` particles (XSPH arrays only when `with_xsph`).
  void resize(std::size_t n, bool with_xsph);
  /// Reorders the state (positions, velocities, ids) so that new slot k holds old slot order[k].
  void permute(std::span<const std::uint32_t> order);
  /// Bytes held, scratch included.
  [[nodiscard]] std::size_t bytes() const;
  /// The mean over particles of max(density / rest_density - 1, 0), summed in particle order on
  /// one thread: the same figure for any thread count (0 without particles).
  [[nodiscard]] double mean_compression(double rest_density) const;

 private:
  std::vector<float> scratch_;
  std::vector<std::uint32_t> scratch_ids_;
};

}  // namespace fluidcast::sph
