#pragma once
/// Static boundary particles sampling the domain walls, after Akinci, Ihmsen, Akinci, Solenthaler
/// & Teschner 2012 ("Versatile rigid-fluid coupling for incompressible SPH"): a boundary particle
/// b adds psi_b W_ib to a fluid particle's density and pushes it with the pressure term
/// -psi_b (p_i/rho_i^2 + p_b/rho_i^2) grad W_ib, where the wall pressure p_b is the fluid
/// particle's extrapolated hydrostatically, p_b = max(0, p_i + rho_i g . (x_b - x_i)) (Adami, Hu &
/// Adams 2012, "A generalized wall boundary condition for smoothed particle hydrodynamics"), not
/// Akinci's mirror p_b = p_i: measured on a resting column (tests/sph/test_accuracy.cpp), the mirror
/// leaves the wall layers short of vertical support, drives a slow circulation (column 1.4 % too
/// tall, kinetic energy 4x) and steepens the interior pressure slope to 1.116 rho0 g.
/// Akinci's psi_b = rho0 / sum_k W_bk is meant for one-layer sheets; we sample the walls as
/// ceil(support/spacing) lattice layers continuing the fluid lattice, where that formula would
/// count the wall twice, so psi_b = rho0 V_b with V_b the lattice volume (psi_b = fluid mass).
/// Measured at h = 2 dx with poly6: a single Akinci sheet overestimates the density of the first
/// fluid layer by 12 %, the layered lattice reproduces rho0 exactly.
///
/// Obstacles (meshes, server/sph/mesh_sampling.hpp) join the same set as one sheet of samples on
/// their surface, where no lattice continues the fluid's: each sheet particle gets Akinci's own
/// psi_b = rho0 / sum_k W_bk over every boundary particle k near it (the walls' included), with the
/// solver's density kernel. The walls keep the lattice volume.

#include <cstddef>
#include <functional>
#include <vector>

#include "protocol/messages.hpp"
#include "sph/neighbour_grid.hpp"

namespace fluidcast::sph {

/// Boundary particles outside the six walls of a box, sorted by cell in their own grid.
class BoundaryParticles {
 public:
  /// Samples `layers` lattice layers of `spacing` outside `domain`; `psi` is each lattice
  /// particle's boundary mass rho0 V_b; the grid cells have `cell_size` (the support radius).
  /// `sheet` adds obstacle surface samples, whose psi is rho0 / sum_k kernel(r_bk^2), `kernel`
  /// being the solver's normalised density kernel of r^2 (required when `sheet` is not empty).
  BoundaryParticles(const Box3f& domain, float spacing, int layers, float psi, float cell_size,
                    const std::vector<Vec3f>& sheet = {}, float rest_density = 0.0f,
                    const std::function<float(float)>& kernel = {});

  /// Number of boundary particles.
  [[nodiscard]] std::size_t size() const { return x_.size(); }
  [[nodiscard]] const std::vector<float>& x() const { return x_; }
  [[nodiscard]] const std::vector<float>& y() const { return y_; }
  [[nodiscard]] const std::vector<float>& z() const { return z_; }
  /// rho0 V_b of the lattice (wall) particles.
  [[nodiscard]] float psi() const { return psi_; }
  /// rho0 V_b of each particle (sorted order): the lattice's psi() for walls, Akinci's for sheets.
  [[nodiscard]] const std::vector<float>& psis() const { return psis_; }
  /// Whether each particle (sorted order) belongs to an obstacle's sheet rather than a wall.
  [[nodiscard]] const std::vector<unsigned char>& sheet() const { return sheet_; }
  /// Number of sheet particles (0: every particle has psi()).
  [[nodiscard]] std::size_t sheet_size() const { return sheet_size_; }
  /// The grid the boundary particles are sorted in.
  [[nodiscard]] const NeighbourGrid& grid() const { return grid_; }
  /// Bytes held.
  [[nodiscard]] std::size_t bytes() const;

 private:
  std::vector<float> x_, y_, z_;
  float psi_;
  std::vector<float> psis_;
  std::vector<unsigned char> sheet_;
  std::size_t sheet_size_ = 0;
  NeighbourGrid grid_;
};

}  // namespace fluidcast::sph
