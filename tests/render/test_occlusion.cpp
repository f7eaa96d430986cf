// The cpu stage's occlusion culling (OcclusionCuller through TriangleSoupBuilder::write) against
// a ray cast of the whole front-facing mesh: at every pixel centre the nearest surface is the same
// with the kept triangles as with all of them, while most triangles of a dense scene are dropped.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "surface/marching_cubes.hpp"
#include "render/occlusion.hpp"
#include "render/triangle_soup.hpp"
#include "soup_triangle.hpp"

namespace fluidcast::surface {
namespace {

using Vec = std::array<double, 3>;
Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec unit(const Vec& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

// A camera as the viewer's: look-at and a GL perspective projection (written out here, as the
// surface library has no matrix library), with the ray of each pixel centre.
struct Camera {
  Vec eye, forward, right, up;
  double tan_half_fov, aspect, near_plane, far_plane;
  int width, height;

  Camera(Vec from, Vec target, int w, int h) : eye(from), width(w), height(h) {
    forward = unit(sub(target, from));
    right = unit(cross(forward, {0, 1, 0}));
    up = cross(right, forward);
    tan_half_fov = std::tan(20.0 * 3.14159265358979 / 180.0);
    aspect = static_cast<double>(w) / h;
    const double distance = std::sqrt(dot(sub(target, from), sub(target, from)));
    near_plane = 0.01 * distance;
    far_plane = 10 * distance;
  }
  PixelView view() const {
    // clip = P V (x, 1): rows of P V, then stored column-major.
    const double sx = 1 / (aspect * tan_half_fov), sy = 1 / tan_half_fov;
    const double a = -(far_plane + near_plane) / (far_plane - near_plane);
    const double b = -2 * far_plane * near_plane / (far_plane - near_plane);
    const std::array<Vec, 3> basis{right, up, {-forward[0], -forward[1], -forward[2]}};  // view rows
    double rows[4][4];
    const double scale[3] = {sx, sy, 0};
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c) rows[r][c] = scale[r] * basis[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      rows[r][3] = -scale[r] * dot(basis[static_cast<std::size_t>(r)], eye);
    }
    for (int c = 0; c < 3; ++c) rows[2][c] = a * basis[2][static_cast<std::size_t>(c)];
    rows[2][3] = -a * dot(basis[2], eye) + b;
    for (int c = 0; c < 3; ++c) rows[3][c] = forward[static_cast<std::size_t>(c)];  // w = distance along forward
    rows[3][3] = -dot(forward, eye);
    PixelView out;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out.view_projection[static_cast<std::size_t>(c * 4 + r)] = static_cast<float>(rows[r][c]);
    out.width = width;
    out.height = height;
    return out;
  }
  // Direction through pixel centre (x, y), scaled so that t along it is clip w.
  Vec ray(int x, int y) const {
    const double nx = 2.0 * (x + 0.5) / width - 1, ny = 2.0 * (y + 0.5) / height - 1;
    Vec d{};
    for (std::size_t c = 0; c < 3; ++c) d[c] = forward[c] + nx * tan_half_fov * aspect * right[c] + ny * tan_half_fov * up[c];
    return d;
  }
};

// Nearest hit (clip w) of each pixel centre's ray on the triangles, within the near and far
// planes; infinity where none. Triangles are binned by the pixels of their projected box.
std::vector<double> ray_cast(const Camera& camera, const std::vector<SoupVertex>& triangles) {
  const int w = camera.width, h = camera.height;
  std::vector<std::vector<std::size_t>> bins(static_cast<std::size_t>(w * h));
  const PixelView view = camera.view();
  const auto project = [&](const SoupVertex& v, double& x, double& y) {
    double clip[4];
    for (int r = 0; r < 4; ++r) {
      clip[r] = view.view_projection[static_cast<std::size_t>(12 + r)];
      for (int c = 0; c < 3; ++c) clip[r] += view.view_projection[static_cast<std::size_t>(c * 4 + r)] * v.position[static_cast<std::size_t>(c)];
    }
    if (clip[3] <= 1e-9) return false;
    x = (clip[0] / clip[3] + 1) * 0.5 * w;
    y = (clip[1] / clip[3] + 1) * 0.5 * h;
    return true;
  };
  for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
    bool behind = true;  // wholly nearer than the near plane: no hit counts
    for (std::size_t v = t; v < t + 3; ++v) {
      const auto& q = triangles[v].position;
      behind = behind && dot(sub({q[0], q[1], q[2]}, camera.eye), camera.forward) < camera.near_plane;
    }
    if (behind) continue;
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    bool all_front = true;
    for (std::size_t v = t; v < t + 3; ++v) {
      double x = 0, y = 0;
      all_front = all_front && project(triangles[v], x, y);
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
    const int x0 = all_front ? std::max(0, static_cast<int>(std::floor(xmin - 1))) : 0;
    const int x1 = all_front ? std::min(w - 1, static_cast<int>(std::ceil(xmax + 1))) : w - 1;
    const int y0 = all_front ? std::max(0, static_cast<int>(std::floor(ymin - 1))) : 0;
    const int y1 = all_front ? std::min(h - 1, static_cast<int>(std::ceil(ymax + 1))) : h - 1;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) bins[static_cast<std::size_t>(y * w + x)].push_back(t);
  }
  std::vector<double> depth(static_cast<std::size_t>(w * h), std::numeric_limits<double>::infinity());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec d = camera.ray(x, y);
      double& nearest = depth[static_cast<std::size_t>(y * w + x)];
      for (const std::size_t t : bins[static_cast<std::size_t>(y * w + x)]) {
        // Moeller-Trumbore.
        const auto& p0 = triangles[t].position;
        const auto& p1 = triangles[t + 1].position;
        const auto& p2 = triangles[t + 2].position;
        const Vec a{p0[0], p0[1], p0[2]};
        const Vec e1 = sub({p1[0], p1[1], p1[2]}, a), e2 = sub({p2[0], p2[1], p2[2]}, a);
        const Vec pv = cross(d, e2);
        const double det = dot(e1, pv);
        if (std::abs(det) < 1e-300) continue;
        const Vec tv = sub(camera.eye, a);
        const double u = dot(tv, pv) / det;
        if (u < 0 || u > 1) continue;
        const Vec qv = cross(tv, e1);
        const double v = dot(d, qv) / det;
        if (v < 0 || u + v > 1) continue;
        const double hit = dot(e2, qv) / det;
        if (hit >= camera.near_plane && hit <= camera.far_plane) nearest = std::min(nearest, hit);
      }
    }
  }
  return depth;
}

std::vector<SoupVertex> gather(const std::vector<SoupVertex>& list, const std::vector<TriangleSoupBuilder::Range>& ranges) {
  std::vector<SoupVertex> out;
  for (const auto& r : ranges) out.insert(out.end(), list.begin() + static_cast<std::ptrdiff_t>(r.first),
                                          list.begin() + static_cast<std::ptrdiff_t>(r.first + r.count));
  return out;
}

// Every triangle of `kept` is one of `facing`, bit for bit, normals included (a culled write
// computes the normals of what it keeps itself).
std::size_t triangles_not_in(const std::vector<SoupVertex>& kept, const std::vector<SoupVertex>& facing) {
  std::set<SoupTriangle> known;
  for (std::size_t t = 0; t + 2 < facing.size(); t += 3) known.insert(soup_triangle_at(facing, t));
  std::size_t missing = 0;
  for (std::size_t t = 0; t + 2 < kept.size(); t += 3) missing += known.count(soup_triangle_at(kept, t)) == 0 ? 1 : 0;
  return missing;
}

TEST(OcclusionCulling, KeepsTheNearestSurfaceAtEveryPixelCentreAndDropsMostOfADenseScene) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<float> pos(0.08f, 0.92f);
  std::uniform_real_distribution<float> rad(0.025f, 0.05f);
  const FieldFunction field;
  std::vector<Metaball> balls(500);
  for (auto& b : balls) b = {pos(rng), pos(rng), pos(rng), rad(rng)};
  FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{{0, 0, 0}, {1, 1, 1}}, 40);
  lattice.sample(balls, field);
  TriangleSoupBuilder builder;
  const std::size_t vertices = builder.prepare(lattice, 0.25f, active_cells(lattice, 0.25f));
  ASSERT_GT(vertices, 3u * 10000);
  std::vector<SoupVertex> list(vertices);
  OcclusionCuller culler;
  struct Case {
    Vec eye, target;
    bool dense;  // seen from outside: most triangles hidden
  };
  // Outside at the eight octants' corners (every plane and row order), and from inside the box,
  // where the near plane cuts the lattice and cells lie behind the eye.
  const Case cases[] = {
      {{1.6, 1.4, 1.8}, {0.5, 0.5, 0.5}, true},    {{-0.7, 1.3, 1.6}, {0.5, 0.5, 0.5}, true},
      {{1.7, -0.5, -0.6}, {0.5, 0.5, 0.5}, true},  {{-0.6, -0.5, -0.8}, {0.5, 0.5, 0.5}, true},
      {{0.5, 2.2, 0.52}, {0.5, 0.5, 0.5}, true},   {{0.45, 0.5, 0.55}, {0.9, 0.6, 0.1}, false},
  };
  for (const Case& c : cases) {
    const Camera camera(c.eye, c.target, 96, 72);
    const float eye[3] = {static_cast<float>(c.eye[0]), static_cast<float>(c.eye[1]), static_cast<float>(c.eye[2])};
    const std::vector<SoupVertex> facing = gather(list, builder.write(list.data(), eye));
    culler.begin(camera.view(), lattice.geometry());
    const std::vector<SoupVertex> kept = gather(list, builder.write(list.data(), eye, &culler));
    ASSERT_LE(kept.size(), facing.size());
    if (c.dense) {
      EXPECT_LT(kept.size(), facing.size() / 2) << "a dense scene from outside: most facing triangles are hidden";
    } else {
      EXPECT_LT(kept.size(), facing.size()) << "from inside";
    }
    EXPECT_EQ(triangles_not_in(kept, facing), 0u) << "kept triangles are the list's own";
    const std::vector<double> all = ray_cast(camera, facing);
    const std::vector<double> left = ray_cast(camera, kept);
    std::size_t covered = 0, differing = 0;
    for (std::size_t p = 0; p < all.size(); ++p) {
      covered += std::isfinite(all[p]) ? 1 : 0;
      const bool same = std::isfinite(all[p]) ? std::abs(left[p] - all[p]) <= 1e-6 * all[p] : !std::isfinite(left[p]);
      differing += same ? 0 : 1;
    }
    EXPECT_GT(covered, all.size() / 10);
    EXPECT_EQ(differing, 0u) << "eye " << c.eye[0] << " " << c.eye[1] << " " << c.eye[2] << ": " << kept.size() / 3
                             << " of " << facing.size() / 3 << " triangles kept";
  }
}

// Noise fields, whose surface reaches the lattice's faces (closed: the faces are outside; open:
// edges on the far faces are crossed too): culled, the triangles kept are still the whole list's,
// normals and all, also where the normals take one-sided differences.
TEST(OcclusionCulling, KeepsTheListsOwnTrianglesOnNoiseFieldsClosedAndOpen) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  TriangleSoupBuilder builder;
  OcclusionCuller culler;
  for (const bool closed : {true, false}) {
    FieldLattice lattice({0.0f, 0.0f, 0.0f}, 1.0f / 15.0f, {16, 14, 12});
    for (float& v : lattice.values()) v = value(rng);
    if (closed) {
      const auto p = lattice.points();
      for (int k = 0; k < p[2]; ++k)
        for (int j = 0; j < p[1]; ++j)
          for (int i = 0; i < p[0]; ++i)
            if (i == 0 || j == 0 || k == 0 || i == p[0] - 1 || j == p[1] - 1 || k == p[2] - 1) lattice.at(i, j, k) = 0;
    }
    const std::size_t vertices = builder.prepare(lattice, 0.5f, active_cells(lattice, 0.5f));
    std::vector<SoupVertex> list(vertices);
    // The same culled write from the cell pass's own layout (the renderer's way).
    ActiveCellFinder finder;
    finder.find(lattice, 0.5f);
    TriangleSoupBuilder from_finder;
    ASSERT_EQ(from_finder.prepare(lattice, 0.5f, finder), vertices);
    std::vector<SoupVertex> list_from_finder(vertices);
    for (const Vec eye : {Vec{2.1, 1.7, 2.4}, Vec{-1.2, 0.4, -1.5}}) {
      const Camera camera(eye, {0.5, 0.45, 0.38}, 64, 48);
      const float e[3] = {static_cast<float>(eye[0]), static_cast<float>(eye[1]), static_cast<float>(eye[2])};
      const std::vector<SoupVertex> facing = gather(list, builder.write(list.data(), e));
      culler.begin(camera.view(), lattice.geometry());
      const std::vector<SoupVertex> kept = gather(list, builder.write(list.data(), e, &culler));
      ASSERT_GT(kept.size(), 30u);
      ASSERT_LT(kept.size(), facing.size());
      EXPECT_EQ(triangles_not_in(kept, facing), 0u) << (closed ? "closed" : "open");
      culler.begin(camera.view(), lattice.geometry());
      const std::vector<SoupVertex> kept_from_finder =
          gather(list_from_finder, from_finder.write(list_from_finder.data(), e, &culler));
      ASSERT_GT(kept_from_finder.size(), 30u);
      EXPECT_EQ(triangles_not_in(kept_from_finder, facing), 0u) << (closed ? "closed" : "open") << ", the finder's layout";
    }
  }
}

// The culler alone: a triangle behind a nearer one that covers all its pixel centres is dropped,
// one that peeks out is kept, and one that covers no pixel centre is dropped.
TEST(OcclusionCulling, DropsWhatIsBehindAndWhatCoversNoPixelCentre) {
  const Camera camera({0, 0, 5}, {0, 0, 0}, 64, 64);
  OcclusionCuller culler;
  culler.begin(camera.view(), LatticeGeometry{{-1, -1, -1}, 0.1f, {21, 21, 21}});
  const auto vertex = [](float x, float y, float z) { return SoupVertex{{x, y, z}, {0, 0, 1}}; };
  // Counter-clockwise seen from +z.
  EXPECT_TRUE(culler.keep(vertex(-0.5f, -0.5f, 0.2f), vertex(0.5f, -0.5f, 0.2f), vertex(0.0f, 0.5f, 0.2f)));
  EXPECT_GT(culler.depth(32, 32), 0.0f);
  EXPECT_NEAR(1.0f / culler.depth(32, 32), 4.8f, 1e-4f);
  EXPECT_FALSE(culler.keep(vertex(-0.2f, -0.2f, -0.5f), vertex(0.2f, -0.2f, -0.5f), vertex(0.0f, 0.2f, -0.5f)))
      << "behind the first one everywhere";
  EXPECT_TRUE(culler.keep(vertex(0.3f, -0.2f, -0.5f), vertex(0.9f, -0.2f, -0.5f), vertex(0.6f, 0.4f, -0.5f)))
      << "reaches past the first one's edge";
  EXPECT_TRUE(culler.keep(vertex(-0.2f, -0.2f, 0.6f), vertex(0.2f, -0.2f, 0.6f), vertex(0.0f, 0.2f, 0.6f)))
      << "in front of the first one";
  // A tiny triangle between pixel centres: the centres of pixels 31 and 32 lie at x = 0 +- h/2.
  EXPECT_FALSE(culler.keep(vertex(0.001f, 0.001f, 1.0f), vertex(0.004f, 0.001f, 1.0f), vertex(0.002f, 0.004f, 1.0f)));
  // Behind the eye (w < 0): no claim, kept for the GL to clip.
  EXPECT_TRUE(culler.keep(vertex(-0.2f, -0.2f, 6.0f), vertex(0.2f, -0.2f, 6.0f), vertex(0.0f, 0.2f, 6.0f)));
  // Cells: one behind the first triangle is hidden, one beside it is not.
  EXPECT_TRUE(culler.hides_cell(10, 10, 2));   // around (0, 0, -0.75)
  EXPECT_FALSE(culler.hides_cell(19, 10, 2));  // around (0.95, 0, -0.75): beyond the triangle
  EXPECT_FALSE(culler.hides_cell(10, 10, 13)); // around (0, 0, 0.35): in front of it
}

// A row's cell tests made four at a time (SSE4.1) are those each cell's own call makes (the
// scalar code), bit for bit: the pixel rectangle, the depth, and "no claim" for cells that cross
// the near plane (the eye inside the lattice) or lie behind the eye.
// Where the build targets the shipped instruction set (FLUIDCAST_EXPECT_SIMD, set by
// tests/CMakeLists.txt when CMAKE_CXX_FLAGS has -march=x86-64-v2 or newer, as the release and
// ASan presets do), the row below really is the SSE4.1 path, so the comparison is SIMD against
// the scalar single-cell code and not scalar against scalar.
TEST(OcclusionCulling, TheShippedBuildProjectsRowsWithSse41) {
#if defined(FLUIDCAST_EXPECT_SIMD)
  EXPECT_EQ(OcclusionCuller::row_lanes(), 4);
#else
  GTEST_SKIP() << "built without -march=x86-64-v2: the SSE4.1 row path is not compiled";
#endif
}

TEST(OcclusionCulling, ARowsCellTestsAreEachCellsOwn) {
  const LatticeGeometry cells{{-1, -1, -1}, 2.0f / 64, {65, 65, 65}};
  std::vector<std::uint32_t> row(64);
  for (std::uint32_t i = 0; i < 64; ++i) row[i] = i;
  std::size_t claims = 0, none = 0, empty = 0;
  for (const Vec eye : {Vec{0.3, 1.2, 4.0}, Vec{-3.0, -0.5, 1.0}, Vec{0.1, 0.05, 0.2}}) {
    const Camera camera(eye, {0, 0, 0}, 160, 120);
    OcclusionCuller culler;
    culler.begin(camera.view(), cells);
    std::vector<OcclusionCuller::CellTest> tests(row.size());
    for (std::uint32_t k = 0; k < 64; k += 7) {
      for (std::uint32_t j = 0; j < 64; j += 5) {
        culler.cell_tests(row.data(), row.size(), j, k, tests.data());
        for (std::uint32_t i = 0; i < 64; ++i) {
          OcclusionCuller::CellTest own{};
          culler.cell_tests(&i, 1, j, k, &own);
          const OcclusionCuller::CellTest& t = tests[i];
          ASSERT_EQ(t.never_hidden, own.never_hidden) << i << " " << j << " " << k;
          if (own.never_hidden) {
            ++none;
            continue;
          }
          ++claims;
          empty += own.x0 > own.x1 || own.y0 > own.y1 ? 1 : 0;
          EXPECT_EQ(t.x0, own.x0);
          EXPECT_EQ(t.x1, own.x1);
          EXPECT_EQ(t.y0, own.y0);
          EXPECT_EQ(t.y1, own.y1);
          EXPECT_EQ(t.behind, own.behind);
          EXPECT_EQ(culler.hides(t), culler.hides_cell(i, j, k));
        }
      }
    }
  }
  // All three kinds occur: cells seen, cells off the screen, cells across the near plane.
  EXPECT_GT(claims - empty, 1000u);
  EXPECT_GT(empty, 100u);
  EXPECT_GT(none, 10u);
}

}  // namespace
}  // namespace fluidcast::surface
