#pragma once
/// Boundary particles on a mesh's surface: an even, blue-noise sampling at the fluid's spacing, so
/// that an obstacle joins the walls' boundary set (server/sph/boundary_particles.hpp) and every
/// solver sees it.

#include <vector>

#include "mesh/triangle_mesh.hpp"

namespace fluidcast::sph {

/// Points on the surface of `mesh`, about `spacing` apart: each holds about spacing^2 of the
/// surface, as a lattice wall particle holds of a flat wall. Dart throwing (Cook 1986) over dense
/// area-weighted candidates in a random order: a candidate is kept unless a kept point lies
/// within 0.8 spacing (the nearest neighbour is then typically 0.84 spacing away, as in any
/// blue-noise set of that density; a square lattice's 1.0 needs a lattice). Deterministic: the same
/// mesh and spacing give the same points on every machine.
std::vector<Vec3f> sample_surface(const mesh::TriangleMesh& mesh, float spacing);

}  // namespace fluidcast::sph
