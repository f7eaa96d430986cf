#pragma once
/// A scalar field sampled on a regular lattice of cubic cells: the metaball field evaluated once
/// per lattice point (not once per cell corner), over the part of the domain the balls cover.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "surface/field_function.hpp"

namespace fluidcast::surface {

/// Axis-aligned box, metres.
struct Aabb {
  std::array<float, 3> min{0, 0, 0};
  std::array<float, 3> max{1, 1, 1};
};

/// Where a lattice's points are: origin + (i, j, k) * spacing for 0 <= i < points[0], ...
struct LatticeGeometry {
  std::array<float, 3> origin{0, 0, 0};
  float spacing = 1.0f;
  std::array<int, 3> points{0, 0, 0};
  /// True when the lattice has no points.
  [[nodiscard]] bool empty() const { return points[0] <= 0 || points[1] <= 0 || points[2] <= 0; }
};

/// Field values at the points origin + (i, j, k) * spacing, x fastest.
class FieldLattice {
 public:
  /// An empty lattice (no points).
  FieldLattice() = default;
  /// A lattice of `points` points per axis starting at `origin`, values zero.
  FieldLattice(std::array<float, 3> origin, float spacing, std::array<int, 3> points);

  /// The lattice of the global grid of `domain` (spacing = longest side / cells_per_axis) that
  /// covers the balls' supports plus one cell, clipped to the domain. Empty when there are no
  /// balls.
  [[nodiscard]] static FieldLattice covering(std::span<const Metaball> balls,
                                             const FieldFunction& field, const Aabb& domain,
                                             int cells_per_axis);
  /// Where covering() puts its points, without allocating the values (the GPU field pass).
  [[nodiscard]] static LatticeGeometry covering_geometry(std::span<const Metaball> balls,
                                                         const FieldFunction& field, const Aabb& domain,
                                                         int cells_per_axis);

  /// Sums every ball's field into the lattice's values, which are zero after construction and
  /// after reset() (splatting onto the points inside its support, OpenMP over z planes): sample
  /// once per construction or reset. With `close_boundary` the outermost layer of points is set to zero so
  /// the extracted surface is closed where it meets the lattice's faces.
  void sample(std::span<const Metaball> balls, const FieldFunction& field,
              bool close_boundary = true);

  /// Makes this the zero lattice of `geometry`, keeping the storage: a renderer that re-samples
  /// every frame then touches no fresh pages (at 128^3 a new 8 MB vector per frame cost more in
  /// page faults than the sampling itself).
  void reset(const LatticeGeometry& geometry);

  [[nodiscard]] std::array<int, 3> points() const { return points_; }
  [[nodiscard]] std::array<float, 3> origin() const { return origin_; }
  [[nodiscard]] float spacing() const { return spacing_; }
  [[nodiscard]] LatticeGeometry geometry() const { return {origin_, spacing_, points_}; }
  [[nodiscard]] bool empty() const { return values_.empty(); }
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(points_[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(points_[1]) * static_cast<std::size_t>(k));
  }
  [[nodiscard]] float at(int i, int j, int k) const { return values_[index(i, j, k)]; }
  [[nodiscard]] float& at(int i, int j, int k) { return values_[index(i, j, k)]; }
  [[nodiscard]] std::array<float, 3> position(int i, int j, int k) const {
    return {origin_[0] + static_cast<float>(i) * spacing_, origin_[1] + static_cast<float>(j) * spacing_,
            origin_[2] + static_cast<float>(k) * spacing_};
  }
  /// Central-difference gradient (one-sided on the faces), per metre.
  [[nodiscard]] std::array<float, 3> gradient(int i, int j, int k) const;
  /// All values, x fastest (the layout of the 3D texture).
  [[nodiscard]] std::span<const float> values() const { return values_; }
  [[nodiscard]] std::span<float> values() { return values_; }

 private:
  void close_plane(int k);  // zeroes plane k's points on the lattice's faces
  std::array<float, 3> origin_{0, 0, 0};
  float spacing_ = 1.0f;
  std::array<int, 3> points_{0, 0, 0};
  std::vector<float> values_;
};

}  // namespace fluidcast::surface
