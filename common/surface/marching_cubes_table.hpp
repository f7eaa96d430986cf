#pragma once
/// The 256-case marching-cubes tables (Lorensen & Cline 1987, "Marching cubes: a high resolution
/// 3D surface construction algorithm"), generated here from first principles at compile time
/// rather than copied:
///  1. for each corner-sign case, every cube face gets its iso-segments; a face with four
///     sign changes (the ambiguous face) is resolved by one rule that looks only at the face's own
///     corners, "inside corners are separated", so two cubes sharing a face always agree and the
///     mesh is watertight;
///  2. every segment is oriented so that, seen along the face's outward normal n, n x (q - p)
///     points away from the inside corners;
///  3. the oriented segments chain into closed loops (each crossing edge lies on two faces and
///     starts one segment and ends another), which are fan-triangulated. Triangles are wound
///     counter-clockwise seen from outside (the side where the field is below the iso level).
///
/// Conventions: corner c sits at (c & 1, (c >> 1) & 1, (c >> 2) & 1); a corner is "inside" and
/// sets bit c of the case index when its field value is >= the iso level. Edge e joins
/// kEdgeCorners[e][0] to kEdgeCorners[e][1], always from the lower to the higher coordinate.

#include <array>
#include <cstdint>

namespace fluidcast::surface {

/// The corners each of the 12 cube edges joins (x-edges 0..3, y-edges 4..7, z-edges 8..11).
inline constexpr std::array<std::array<int, 2>, 12> kEdgeCorners = {{
    {0, 1}, {2, 3}, {4, 5}, {6, 7},   // along x
    {0, 2}, {1, 3}, {4, 6}, {5, 7},   // along y
    {0, 4}, {1, 5}, {2, 6}, {3, 7},   // along z
}};

/// Room per case in MarchingCubesTable::triangle_edges (triangles * 3 plus a -1 terminator).
inline constexpr int kTableRowLength = 37;

/// Edge-intersection triangles for every corner-sign case.
struct MarchingCubesTable {
  /// For case c: edge indices, three per triangle, terminated by -1.
  std::array<std::array<std::int8_t, kTableRowLength>, 256> triangle_edges{};
  /// Triangles per case.
  std::array<std::uint8_t, 256> triangle_count{};
  /// Bit e set when edge e has a sign change in case c (12 bits).
  std::array<std::uint16_t, 256> crossing_edges{};
};

namespace detail {

struct IVec3 {
  int x = 0, y = 0, z = 0;
};

constexpr IVec3 corner_position(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

// Doubled coordinates of an edge midpoint (integers).
constexpr IVec3 edge_midpoint2(int e) {
  const IVec3 a = corner_position(kEdgeCorners[static_cast<std::size_t>(e)][0]);
  const IVec3 b = corner_position(kEdgeCorners[static_cast<std::size_t>(e)][1]);
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}

constexpr int edge_between(int a, int b) {
  for (int e = 0; e < 12; ++e) {
    const auto& ec = kEdgeCorners[static_cast<std::size_t>(e)];
    if ((ec[0] == a && ec[1] == b) || (ec[0] == b && ec[1] == a)) return e;
  }
  throw "corners are not joined by an edge";
}

constexpr IVec3 cross(IVec3 a, IVec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr int dot(IVec3 a, IVec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// True when cube edges a != b lie on a common face (all four corners share one coordinate).
constexpr bool edges_share_face(int a, int b) {
  const auto& ea = kEdgeCorners[static_cast<std::size_t>(a)];
  const auto& eb = kEdgeCorners[static_cast<std::size_t>(b)];
  for (int axis = 0; axis < 3; ++axis) {
    const int bit = ea[0] & (1 << axis);
    if ((ea[1] & (1 << axis)) == bit && (eb[0] & (1 << axis)) == bit && (eb[1] & (1 << axis)) == bit) return true;
  }
  return false;
}

constexpr MarchingCubesTable generate_marching_cubes_table() {
  MarchingCubesTable table{};
  for (int cube_case = 0; cube_case < 256; ++cube_case) {
    const auto inside = [cube_case](int c) { return ((cube_case >> c) & 1) != 0; };
    std::uint16_t crossing = 0;
    for (int e = 0; e < 12; ++e) {
      if (inside(kEdgeCorners[static_cast<std::size_t>(e)][0]) !=
          inside(kEdgeCorners[static_cast<std::size_t>(e)][1])) {
        crossing = static_cast<std::uint16_t>(crossing | (1u << e));
      }
    }
    table.crossing_edges[static_cast<std::size_t>(cube_case)] = crossing;

    // next_edge[p] = q for the oriented segment p -> q; -1 where none starts.
    std::array<int, 12> next_edge{};
    std::array<int, 12> ends_here{};
    for (int e = 0; e < 12; ++e) next_edge[static_cast<std::size_t>(e)] = -1;

    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        const int u = (axis + 1) % 3;
        const int v = (axis + 2) % 3;
        std::array<int, 4> corners{};
        const std::array<std::array<int, 2>, 4> uv = {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
        for (int i = 0; i < 4; ++i) {
          corners[static_cast<std::size_t>(i)] =
              (side << axis) | (uv[static_cast<std::size_t>(i)][0] << u) |
              (uv[static_cast<std::size_t>(i)][1] << v);
        }
        IVec3 normal{};
        const int n_sign = side == 0 ? -1 : 1;
        if (axis == 0) normal.x = n_sign;
        if (axis == 1) normal.y = n_sign;
        if (axis == 2) normal.z = n_sign;
        // Edge i of the face joins corners i and i+1.
        std::array<int, 4> face_edges{};
        int face_crossings = 0;
        for (int i = 0; i < 4; ++i) {
          face_edges[static_cast<std::size_t>(i)] =
              edge_between(corners[static_cast<std::size_t>(i)],
                           corners[static_cast<std::size_t>((i + 1) % 4)]);
          if ((crossing >> face_edges[static_cast<std::size_t>(i)]) & 1) ++face_crossings;
        }
        std::array<std::array<int, 2>, 2> segments{};
        int segment_count = 0;
        if (face_crossings == 2) {
          int k = 0;
          for (int i = 0; i < 4; ++i) {
            if ((crossing >> face_edges[static_cast<std::size_t>(i)]) & 1) {
              segments[0][static_cast<std::size_t>(k++)] = face_edges[static_cast<std::size_t>(i)];
            }
          }
          segment_count = 1;
        } else if (face_crossings == 4) {
          // Ambiguous face: cut off each inside corner (inside corners stay separated).
          for (int i = 0; i < 4; ++i) {
            if (inside(corners[static_cast<std::size_t>(i)])) {
              segments[static_cast<std::size_t>(segment_count)] = {
                  face_edges[static_cast<std::size_t>((i + 3) % 4)],
                  face_edges[static_cast<std::size_t>(i)]};
              ++segment_count;
            }
          }
        }
        for (int s = 0; s < segment_count; ++s) {
          int p = segments[static_cast<std::size_t>(s)][0];
          int q = segments[static_cast<std::size_t>(s)][1];
          const IVec3 mp = edge_midpoint2(p);
          const IVec3 mq = edge_midpoint2(q);
          const IVec3 d{mq.x - mp.x, mq.y - mp.y, mq.z - mp.z};
          const IVec3 side_dir = cross(normal, d);
          // Reference corner: the first endpoint of p; it is never on the segment's line.
          const int ref = kEdgeCorners[static_cast<std::size_t>(p)][0];
          const IVec3 rc = corner_position(ref);
          const IVec3 mid2{mp.x + mq.x, mp.y + mq.y, mp.z + mq.z};  // 2 * (midpoint*2)
          const IVec3 to_ref{4 * rc.x - mid2.x, 4 * rc.y - mid2.y, 4 * rc.z - mid2.z};
          const int side_of_ref = dot(side_dir, to_ref);
          if (side_of_ref == 0) throw "reference corner on the segment line";
          // n x d must point away from the inside: towards ref when ref is outside.
          const bool points_to_ref = side_of_ref > 0;
          if (points_to_ref == inside(ref)) {
            const int t = p;
            p = q;
            q = t;
          }
          if (next_edge[static_cast<std::size_t>(p)] != -1) throw "edge starts two segments";
          next_edge[static_cast<std::size_t>(p)] = q;
          ++ends_here[static_cast<std::size_t>(q)];
        }
      }
    }

    // Chain the segments into loops and fan-triangulate each.
    std::array<bool, 12> visited{};
    int written = 0;
    int triangles = 0;
    auto& row = table.triangle_edges[static_cast<std::size_t>(cube_case)];
    for (int start = 0; start < 12; ++start) {
      if (!((crossing >> start) & 1)) {
        if (next_edge[static_cast<std::size_t>(start)] != -1) throw "segment on a non-crossing edge";
        continue;
      }
      if (next_edge[static_cast<std::size_t>(start)] == -1 ||
          ends_here[static_cast<std::size_t>(start)] != 1) {
        throw "crossing edge not on exactly one incoming and one outgoing segment";
      }
      if (visited[static_cast<std::size_t>(start)]) continue;
      std::array<int, 12> loop{};
      int loop_length = 0;
      int e = start;
      while (!visited[static_cast<std::size_t>(e)]) {
        visited[static_cast<std::size_t>(e)] = true;
        loop[static_cast<std::size_t>(loop_length++)] = e;
        e = next_edge[static_cast<std::size_t>(e)];
      }
      if (e != start || loop_length < 3) throw "segments do not close into a loop";
      // Fan from an apex whose diagonals never join two vertices of one cube face: such a
      // diagonal could also be drawn by the neighbour across that face (a non-manifold edge).
      int apex = -1;
      for (int r = 0; r < loop_length && apex < 0; ++r) {
        bool ok = true;
        for (int i = 2; i + 1 < loop_length && ok; ++i) {
          ok = !edges_share_face(loop[static_cast<std::size_t>(r)],
                                 loop[static_cast<std::size_t>((r + i) % loop_length)]);
        }
        if (ok) apex = r;
      }
      if (apex < 0) throw "no fan apex without face diagonals";
      for (int i = 1; i + 1 < loop_length; ++i) {
        const auto at = [&](int k) {
          return static_cast<std::int8_t>(loop[static_cast<std::size_t>((apex + k) % loop_length)]);
        };
        row[static_cast<std::size_t>(written++)] = at(0);
        row[static_cast<std::size_t>(written++)] = at(i);
        row[static_cast<std::size_t>(written++)] = at(i + 1);
        ++triangles;
      }
    }
    if (written >= kTableRowLength) throw "row too short";
    for (int i = written; i < kTableRowLength; ++i) row[static_cast<std::size_t>(i)] = -1;
    table.triangle_count[static_cast<std::size_t>(cube_case)] = static_cast<std::uint8_t>(triangles);
  }
  return table;
}

constexpr int max_triangle_count(const MarchingCubesTable& table) {
  int m = 0;
  for (auto c : table.triangle_count) m = c > m ? c : m;
  return m;
}

}  // namespace detail

/// The table, built by the compiler.
inline constexpr MarchingCubesTable kMarchingCubesTable = detail::generate_marching_cubes_table();

/// The most triangles any case emits (sizes the geometry shader's max_vertices).
inline constexpr int kMaxTrianglesPerCube = detail::max_triangle_count(kMarchingCubesTable);

static_assert(kMaxTrianglesPerCube <= 5, "the packed table holds 15 edges per case");

/// The table packed for the shaders as one RG32UI texel per case: edge k of the case (three per
/// triangle, k < 15) is the 4-bit nibble k of the 60-bit number x | (y & 0x0fffffff) << 32, and
/// the triangle count is y >> 28. One texture fetch per cell instead of one per edge.
[[nodiscard]] std::array<std::uint32_t, 2 * 256> marching_cubes_table_texels();

}  // namespace fluidcast::surface
