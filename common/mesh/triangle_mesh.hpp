#pragma once
/// Triangle meshes for obstacles: read from Wavefront OBJ and PLY (ASCII and binary), checked,
/// placed in the scene, and asked whether a point lies inside. The solver samples them into
/// boundary particles (server/sph/mesh_sampling.hpp); viewers draw them.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/messages.hpp"

namespace fluidcast::mesh {

/// A mesh file or mesh that cannot be used; the message starts with the file's name.
class MeshError : public std::runtime_error {
 public:
  MeshError(std::string_view source, std::string_view problem);
};

/// Vertices and triangles (indices into `vertices`, counter-clockwise seen from outside).
struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  friend bool operator==(const TriangleMesh&, const TriangleMesh&) = default;

  /// Total surface area, m^2.
  [[nodiscard]] double area() const;
  /// Signed enclosed volume (positive when the triangles face outwards), m^3.
  [[nodiscard]] double signed_volume() const;
  /// The axis-aligned bounds of the vertices.
  [[nodiscard]] Box3f bounds() const;
};

/// Parses Wavefront OBJ text: `v` and `f` statements (polygons split into fans, `a/b/c` and
/// negative indices understood); other statements are ignored. `source` names the input in errors.
TriangleMesh parse_obj(std::string_view text, std::string_view source);

/// Parses a PLY file (ascii, binary_little_endian or binary_big_endian): the `vertex` element's
/// x, y, z and the `face` element's index list; other elements and properties are skipped.
TriangleMesh parse_ply(std::string_view bytes, std::string_view source);

/// Reads an .obj or .ply file (by its extension, case-insensitive).
TriangleMesh load_mesh_file(const std::string& path);

/// The meshes compiled into the programs (scenes/meshes/: "bunny"), by name; nullptr if none is
/// called so. Parsed once.
const TriangleMesh* builtin_mesh(std::string_view name);
std::vector<std::string> builtin_mesh_names();

/// Checks what the solver and the inside test rely on, throwing MeshError naming `source`: at
/// least one triangle, finite vertices, indices in range, and a closed, consistently oriented
/// surface (every edge shared by exactly two triangles that run it in opposite directions).
/// Turns an inside-out mesh (negative volume) the right way out.
void require_closed(TriangleMesh& mesh, std::string_view source);

/// Scale (per axis), then rotation about x, then y, then z (degrees), then translation.
struct Placement {
  Vec3f scale{1.0f, 1.0f, 1.0f};
  Vec3f rotation_degrees;
  Vec3f translation;
  friend bool operator==(const Placement&, const Placement&) = default;
};

/// The mesh with every vertex placed; a negative scale's mirror is undone by reversing the
/// triangles so that they still face outwards.
TriangleMesh placed(const TriangleMesh& mesh, const Placement& placement);

/// Generalised winding number of a closed mesh around `p` (Jacobson et al. 2013): 1 inside, 0
/// outside, by summing the triangles' signed solid angles.
double winding_number(const TriangleMesh& mesh, const Vec3f& p);

/// Whether `p` lies inside the closed mesh (winding number above one half).
bool contains(const TriangleMesh& mesh, const Vec3f& p);

/// The same answer as contains() for many points: a vertical ray from the point crosses a
/// closed surface an odd number of times above it exactly when the point is inside; the
/// triangles are binned by their shadow on the x-z plane so that a query looks at a handful.
/// A ray that grazes an edge or a vertex (within 1e-7 of it) falls back to the winding number.
class InsideTest {
 public:
  /// `mesh` must be closed (require_closed) and outlive this object.
  explicit InsideTest(const TriangleMesh& mesh);
  [[nodiscard]] bool contains(const Vec3f& p) const;

 private:
  const TriangleMesh* mesh_;
  Box3f bounds_;
  int nx_ = 1, nz_ = 1;
  float cell_x_ = 1, cell_z_ = 1;
  std::vector<std::uint32_t> start_, triangles_;
};

}  // namespace fluidcast::mesh
