// The generated table against the properties every marching-cubes table must have.
#include <gtest/gtest.h>

#include <bitset>

#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {
namespace {

std::uint16_t edges_used(int cube_case) {
  std::uint16_t used = 0;
  const auto& row = kMarchingCubesTable.triangle_edges[static_cast<std::size_t>(cube_case)];
  for (std::size_t i = 0; row[i] >= 0; ++i) used = static_cast<std::uint16_t>(used | (1u << row[i]));
  return used;
}

std::uint16_t sign_change_edges(int cube_case) {
  std::uint16_t edges = 0;
  for (int e = 0; e < 12; ++e) {
    const bool a = (cube_case >> kEdgeCorners[static_cast<std::size_t>(e)][0]) & 1;
    const bool b = (cube_case >> kEdgeCorners[static_cast<std::size_t>(e)][1]) & 1;
    if (a != b) edges = static_cast<std::uint16_t>(edges | (1u << e));
  }
  return edges;
}

TEST(MarchingCubesTable, EdgesUsedAreExactlyTheSignChangeEdges) {
  for (int c = 0; c < 256; ++c) {
    EXPECT_EQ(edges_used(c), sign_change_edges(c)) << "case " << c;
    EXPECT_EQ(kMarchingCubesTable.crossing_edges[static_cast<std::size_t>(c)], sign_change_edges(c));
  }
}

TEST(MarchingCubesTable, ComplementaryCasesUseTheSameEdges) {
  for (int c = 0; c < 256; ++c) EXPECT_EQ(edges_used(c), edges_used(255 - c)) << "case " << c;
}

TEST(MarchingCubesTable, EmptyAndFullCasesHaveNoTriangles) {
  EXPECT_EQ(kMarchingCubesTable.triangle_count[0], 0);
  EXPECT_EQ(kMarchingCubesTable.triangle_count[255], 0);
  for (int c = 1; c < 255; ++c) EXPECT_GT(kMarchingCubesTable.triangle_count[static_cast<std::size_t>(c)], 0) << c;
}

TEST(MarchingCubesTable, RowsAreTerminatedAndCountsMatch) {
  for (int c = 0; c < 256; ++c) {
    const auto& row = kMarchingCubesTable.triangle_edges[static_cast<std::size_t>(c)];
    std::size_t n = 0;
    while (row[n] >= 0) {
      EXPECT_LT(row[n], 12);
      ++n;
    }
    EXPECT_EQ(n, 3u * kMarchingCubesTable.triangle_count[static_cast<std::size_t>(c)]);
  }
  EXPECT_LE(kMaxTrianglesPerCube, 5);  // the classic bound for a face-consistent table
}

TEST(MarchingCubesTable, SingleCornerCasesCutOffTheCornerFacingOutward) {
  for (int corner = 0; corner < 8; ++corner) {
    const int c = 1 << corner;
    ASSERT_EQ(kMarchingCubesTable.triangle_count[static_cast<std::size_t>(c)], 1);
    // Edge midpoints of the triangle; its normal must point away from the inside corner.
    std::array<std::array<float, 3>, 3> p{};
    for (std::size_t v = 0; v < 3; ++v) {
      const int e = kMarchingCubesTable.triangle_edges[static_cast<std::size_t>(c)][v];
      for (int s = 0; s < 2; ++s) {
        const int k = kEdgeCorners[static_cast<std::size_t>(e)][static_cast<std::size_t>(s)];
        p[v][0] += 0.5f * static_cast<float>(k & 1);
        p[v][1] += 0.5f * static_cast<float>((k >> 1) & 1);
        p[v][2] += 0.5f * static_cast<float>((k >> 2) & 1);
      }
    }
    const std::array<float, 3> u{p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const std::array<float, 3> w{p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const std::array<float, 3> n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const std::array<float, 3> out{p[0][0] - static_cast<float>(corner & 1), p[0][1] - static_cast<float>((corner >> 1) & 1),
                                   p[0][2] - static_cast<float>((corner >> 2) & 1)};
    EXPECT_GT(n[0] * out[0] + n[1] * out[1] + n[2] * out[2], 0.0f) << "corner " << corner;
  }
}

TEST(MarchingCubesTable, PackedTexelsMirrorTheTable) {
  const auto texels = marching_cubes_table_texels();
  for (std::size_t c = 0; c < 256; ++c) {
    const std::uint32_t x = texels[2 * c], y = texels[2 * c + 1];
    const std::uint32_t triangles = y >> 28;
    ASSERT_EQ(triangles, kMarchingCubesTable.triangle_count[c]) << "case " << c;
    const std::uint64_t packed = x | static_cast<std::uint64_t>(y & 0x0fffffffu) << 32;
    for (std::size_t k = 0; k < 3 * triangles; ++k)
      ASSERT_EQ(static_cast<int>((packed >> (4 * k)) & 15), kMarchingCubesTable.triangle_edges[c][k])
          << "case " << c << " edge " << k;
    // Nothing beyond the case's edges: a shader that read one more would see edge 0.
    if (3 * triangles < 15) {
      ASSERT_EQ(packed >> (12 * triangles), 0u) << "case " << c;
    }
  }
}

}  // namespace
}  // namespace fluidcast::surface
