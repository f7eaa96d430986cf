// The renderer's CPU marching-cubes stage (TriangleSoupBuilder) against the reference
// (extract_isosurface): the same triangles in the same order, vertex for vertex, and, culled for
// an eye, exactly the triangles of that list that face the eye.
#include <gtest/gtest.h>

#include <random>

#include "surface/marching_cubes.hpp"
#include "surface/triangle_soup.hpp"

namespace fluidcast::surface {
namespace {

// The reference mesh expanded to one vertex per triangle corner.
std::vector<SoupVertex> reference_soup(const FieldLattice& lattice, float iso) {
  const TriangleMesh mesh = extract_isosurface(lattice, iso);
  std::vector<SoupVertex> out;
  for (const std::uint32_t i : mesh.indices) {
    out.push_back({{mesh.vertices[i][0], mesh.vertices[i][1], mesh.vertices[i][2]},
                   {mesh.normals[i][0], mesh.normals[i][1], mesh.normals[i][2]}});
  }
  return out;
}

void expect_same_vertices(const SoupVertex* a, const SoupVertex* b, std::size_t count, const char* what) {
  std::size_t differing = 0;
  for (std::size_t v = 0; v < count; ++v) {
    for (int c = 0; c < 3; ++c) {
      if (a[v].position[c] != b[v].position[c] || a[v].normal[c] != b[v].normal[c]) ++differing;
    }
  }
  EXPECT_EQ(differing, 0u) << what;
}

FieldLattice random_noise_lattice(std::mt19937& rng, std::array<int, 3> points, bool closed) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  FieldLattice lattice({0.1f, -0.2f, 0.3f}, 0.07f, points);
  for (float& v : lattice.values()) v = value(rng);
  if (closed) {
    for (int k = 0; k < points[2]; ++k)
      for (int j = 0; j < points[1]; ++j)
        for (int i = 0; i < points[0]; ++i)
          if (i == 0 || j == 0 || k == 0 || i == points[0] - 1 || j == points[1] - 1 || k == points[2] - 1)
            lattice.at(i, j, k) = 0;
  }
  return lattice;
}

// Bit for bit: the builder computes each vertex once with the reference's expressions (and takes
// the reference's own code where an edge touches the lattice's faces, or lies on its far faces,
// which only an open lattice crosses).
TEST(TriangleSoup, EqualsTheReferenceOnNoiseFieldsClosedAndOpen) {
  std::mt19937 rng(5);
  TriangleSoupBuilder builder;  // one builder: its buffers are reused from lattice to lattice
  for (int trial = 0; trial < 12; ++trial) {
    const bool closed = trial % 2 == 0;
    const FieldLattice lattice = random_noise_lattice(rng, {9 + trial % 4, 8 + trial % 3, 7 + trial % 5}, closed);
    const float iso = 0.5f;
    const std::vector<SoupVertex> reference = reference_soup(lattice, iso);
    ASSERT_GT(reference.size(), 300u);
    const std::size_t vertices = builder.prepare(lattice, iso, active_cells(lattice, iso));
    ASSERT_EQ(vertices, reference.size()) << "trial " << trial;
    std::vector<SoupVertex> out(vertices);
    const auto& ranges = builder.write(out.data());
    ASSERT_EQ(ranges.size(), 1u);
    EXPECT_EQ(ranges[0].first, 0u);
    EXPECT_EQ(ranges[0].count, vertices);
    expect_same_vertices(out.data(), reference.data(), vertices, closed ? "closed" : "open");
    // One vertex per crossed edge, as the reference welds them, except on an open lattice's far
    // faces, whose edges have no owning cell and get their vertex computed in place.
    const std::size_t welded = extract_isosurface(lattice, iso).vertices.size();
    if (closed) {
      EXPECT_EQ(builder.unique_vertices(), welded);
    } else {
      EXPECT_LT(builder.unique_vertices(), welded);
    }
  }
}

TEST(TriangleSoup, EqualsTheReferenceOnMetaballFields) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> pos(0.1f, 0.9f);
  std::uniform_real_distribution<float> rad(0.02f, 0.06f);
  const FieldFunction field;
  TriangleSoupBuilder builder;
  for (const int grid : {24, 61}) {
    std::vector<Metaball> balls(200);
    for (auto& b : balls) b = {pos(rng), pos(rng), pos(rng), rad(rng)};
    FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{{0, 0, 0}, {1, 1, 1}}, grid);
    lattice.sample(balls, field);
    const std::vector<SoupVertex> reference = reference_soup(lattice, 0.25f);
    const std::size_t vertices = builder.prepare(lattice, 0.25f, active_cells(lattice, 0.25f));
    ASSERT_EQ(vertices, reference.size()) << "grid " << grid;
    std::vector<SoupVertex> out(vertices);
    (void)builder.write(out.data());
    expect_same_vertices(out.data(), reference.data(), vertices, "metaballs");
  }
}

// Culled for an eye: the ranges hold, in order, exactly the triangles of the whole list that are
// counter-clockwise seen from the eye, and nothing is written outside them.
TEST(TriangleSoup, CullingKeepsExactlyTheTrianglesFacingTheEye) {
  std::mt19937 rng(23);
  const FieldLattice lattice = random_noise_lattice(rng, {20, 18, 16}, true);
  TriangleSoupBuilder builder;
  const std::size_t vertices = builder.prepare(lattice, 0.5f, active_cells(lattice, 0.5f));
  std::vector<SoupVertex> whole(vertices);
  (void)builder.write(whole.data());
  for (const std::array<float, 3> eye : {std::array<float, 3>{3.0f, 2.0f, -4.0f}, std::array<float, 3>{0.7f, 0.5f, 0.9f}}) {
    std::vector<SoupVertex> expected;
    for (std::size_t t = 0; t + 2 < vertices; t += 3) {
      const auto& a = whole[t].position;
      const auto& b = whole[t + 1].position;
      const auto& c = whole[t + 2].position;
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      const double facing = n[0] * (eye[0] - a[0]) + n[1] * (eye[1] - a[1]) + n[2] * (eye[2] - a[2]);
      if (facing > 0) expected.insert(expected.end(), whole.begin() + static_cast<std::ptrdiff_t>(t),
                                      whole.begin() + static_cast<std::ptrdiff_t>(t) + 3);
    }
    ASSERT_GT(expected.size(), vertices / 5);
    ASSERT_LT(expected.size(), vertices);
    const SoupVertex sentinel{{-7, -7, -7}, {0, 0, 0}};
    std::vector<SoupVertex> culled(vertices, sentinel);
    const auto& ranges = builder.write(culled.data(), eye.data());
    std::vector<SoupVertex> kept;
    std::size_t previous_end = 0;
    for (const auto& r : ranges) {
      EXPECT_GE(r.first, previous_end) << "ranges in list order, apart";
      EXPECT_EQ(r.count % 3, 0u);
      previous_end = r.first + r.count;
      kept.insert(kept.end(), culled.begin() + static_cast<std::ptrdiff_t>(r.first),
                  culled.begin() + static_cast<std::ptrdiff_t>(previous_end));
    }
    EXPECT_LE(previous_end, vertices);
    // The single-precision test of the builder may disagree with this double one on a triangle
    // seen exactly edge-on; the random eyes here have none.
    ASSERT_EQ(kept.size(), expected.size());
    expect_same_vertices(kept.data(), expected.data(), kept.size(), "culled");
    std::size_t untouched = 0;
    for (const auto& v : culled) untouched += v.position[0] == -7.0f ? 1 : 0;
    EXPECT_EQ(untouched, vertices - kept.size()) << "written only inside the ranges";
  }
}

TEST(TriangleSoup, EmptyInputsGiveNothing) {
  TriangleSoupBuilder builder;
  const FieldLattice zero({0, 0, 0}, 0.1f, {6, 6, 6});
  EXPECT_EQ(builder.prepare(zero, 0.25f, active_cells(zero, 0.25f)), 0u);
  EXPECT_TRUE(builder.write(nullptr).empty());
  const FieldLattice empty;
  EXPECT_EQ(builder.prepare(empty, 0.25f, {}), 0u);
  EXPECT_TRUE(builder.write(nullptr, std::array<float, 3>{1, 1, 1}.data()).empty());
}

}  // namespace
}  // namespace fluidcast::surface
