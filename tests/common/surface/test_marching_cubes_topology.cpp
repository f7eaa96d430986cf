// Meshes of random fields are closed 2-manifolds, consistently oriented, one sphere per ball.
#include <gtest/gtest.h>

#include <random>

#include "surface/marching_cubes.hpp"

namespace fluidcast::surface {
namespace {

TEST(MarchingCubesTopology, RandomNoiseFieldsGiveWatertightOrientedMeshes) {
  // Arbitrary values exercise every case, ambiguous faces included.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  for (int trial = 0; trial < 20; ++trial) {
    FieldLattice lattice({0, 0, 0}, 0.1f, {12, 11, 10});
    for (float& v : lattice.values()) v = value(rng);
    // Closed boundary: the outer layer is outside.
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 11; ++j)
        for (int i = 0; i < 12; ++i)
          if (i == 0 || j == 0 || k == 0 || i == 11 || j == 10 || k == 9) lattice.at(i, j, k) = 0;
    const TriangleMesh mesh = extract_isosurface(lattice, 0.5f);
    ASSERT_GT(mesh.triangle_count(), 100u);
    const MeshTopology topo = mesh.topology();
    EXPECT_TRUE(topo.watertight) << "trial " << trial;
    EXPECT_TRUE(topo.consistently_oriented) << "trial " << trial;
    EXPECT_EQ(topo.euler_characteristic % 2, 0) << "a closed orientable surface has even chi";
  }
}

TEST(MarchingCubesTopology, RandomCompactFieldsAreWatertightAndOriented) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> pos(0.15f, 0.85f);
  std::uniform_real_distribution<float> rad(0.03f, 0.08f);
  const FieldFunction field;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Metaball> balls(30);
    for (auto& b : balls) b = {pos(rng), pos(rng), pos(rng), rad(rng)};
    FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{}, 40);
    lattice.sample(balls, field);
    const TriangleMesh mesh = extract_isosurface(lattice, 0.25f);
    const MeshTopology topo = mesh.topology();
    EXPECT_TRUE(topo.watertight);
    EXPECT_TRUE(topo.consistently_oriented);
    EXPECT_GT(mesh.enclosed_volume(), 0.0) << "outward winding encloses positive volume";
  }
}

TEST(MarchingCubesTopology, SeparateBallsGiveOneSphereEach) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.03f, 0.03f);
  std::uniform_real_distribution<float> rad(0.05f, 0.07f);
  const FieldFunction field;
  for (int trial = 0; trial < 5; ++trial) {
    // A 3x3x2 arrangement with spacing 0.27 > 2 R for R = sqrt(2) * 0.07 + jitter.
    std::vector<Metaball> balls;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 2; ++k)
          balls.push_back({0.2f + 0.3f * static_cast<float>(i) + jitter(rng), 0.2f + 0.3f * static_cast<float>(j) + jitter(rng),
                           0.3f + 0.4f * static_cast<float>(k) + jitter(rng), rad(rng)});
    FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{}, 64);
    lattice.sample(balls, field);
    const MeshTopology topo = extract_isosurface(lattice, 0.25f).topology();
    EXPECT_TRUE(topo.watertight);
    EXPECT_TRUE(topo.consistently_oriented);
    EXPECT_EQ(topo.components, static_cast<int>(balls.size()));
    EXPECT_EQ(topo.euler_characteristic, 2 * static_cast<long>(balls.size()));
  }
}

TEST(MarchingCubesTopology, WeldingASoupRecoversTheIndexedMesh) {
  const std::vector<Metaball> balls{{0.5f, 0.5f, 0.5f, 0.2f}};
  const FieldFunction field;
  FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{}, 32);
  lattice.sample(balls, field);
  const TriangleMesh mesh = extract_isosurface(lattice, 0.25f);
  std::vector<std::array<float, 3>> soup;
  for (std::uint32_t i : mesh.indices) soup.push_back(mesh.vertices[i]);
  const TriangleMesh welded = TriangleMesh::weld(soup, 1e-6f);
  EXPECT_EQ(welded.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(welded.triangle_count(), mesh.triangle_count());
  EXPECT_EQ(welded.topology().euler_characteristic, 2);
}

}  // namespace
}  // namespace fluidcast::surface
