// Obstacle meshes sampled into boundary particles: even spacing, the mesh's area, no holes, and a
// sphere mesh's samples on the analytic sphere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdio>
#include <map>
#include <numbers>
#include <vector>

#include "mesh/triangle_mesh.hpp"
#include "sph/mesh_sampling.hpp"
#include "test_meshes.hpp"

namespace fluidcast::sph {
namespace {

double distance(const Vec3f& a, const Vec3f& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Each point's distance to its nearest other point (brute force: the tests' sets are small).
std::vector<double> nearest_distances(const std::vector<Vec3f>& points) {
  std::vector<double> out(points.size(), 1e30);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < points.size(); ++j)
      if (i != j) out[i] = std::min(out[i], distance(points[i], points[j]));
  return out;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// Random points on the mesh's surface, area-weighted, with their own fixed sequence.
std::vector<Vec3f> probes(const mesh::TriangleMesh& m, std::size_t count) {
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& t : m.triangles) {
    const auto &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z, vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    total += 0.5 * std::sqrt(std::pow(uy * vz - uz * vy, 2) + std::pow(uz * vx - ux * vz, 2) +
                             std::pow(ux * vy - uy * vx, 2));
    cumulative.push_back(total);
  }
  std::vector<Vec3f> out;
  std::uint64_t state = 12345;
  const auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  for (std::size_t k = 0; k < count; ++k) {
    const auto t = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), uniform() * total) -
                                            cumulative.begin());
    const auto& tri = m.triangles[std::min(t, m.triangles.size() - 1)];
    const double r1 = std::sqrt(uniform()), r2 = uniform();
    const auto &a = m.vertices[tri[0]], &b = m.vertices[tri[1]], &c = m.vertices[tri[2]];
    const double wa = 1 - r1, wb = r1 * (1 - r2), wc = r1 * r2;
    out.push_back({static_cast<float>(wa * a.x + wb * b.x + wc * c.x), static_cast<float>(wa * a.y + wb * b.y + wc * c.y),
                   static_cast<float>(wa * a.z + wb * b.z + wc * c.z)});
  }
  return out;
}

struct SamplingFigures {
  double area_ratio;       // N spacing^2 / mesh area
  double worst_local;      // largest |local spacing / spacing - 1| over the patches
  int patches;
  double median_nearest;   // / spacing
  double min_nearest;      // / spacing
  double worst_gap;        // largest probe-to-sample distance / spacing
};

/// `keep(p)`: the part of the surface measured (the plane's edges, where a sampling is cut off, are
/// left out).
template <class Keep>
SamplingFigures figures(const mesh::TriangleMesh& m, float spacing, const std::vector<Vec3f>& samples, Keep&& keep) {
  SamplingFigures f{};
  const auto surface = probes(m, 40000);
  // Local spacing sqrt(area / samples) in cubes 8 spacings wide: a cube's share of the surface
  // measured by the probes that fall into it, over cubes holding at least 40 spacing^2.
  const double cube = 8.0 * spacing;
  const auto key = [&](const Vec3f& p) {
    return std::array<long, 3>{static_cast<long>(std::floor(p.x / cube)), static_cast<long>(std::floor(p.y / cube)),
                               static_cast<long>(std::floor(p.z / cube))};
  };
  std::map<std::array<long, 3>, std::pair<int, int>> cells;  // probes, samples
  int kept_probes = 0, kept_samples = 0;
  for (const auto& p : surface)
    if (keep(p)) {
      ++cells[key(p)].first;
      ++kept_probes;
    }
  for (const auto& p : samples)
    if (keep(p)) {
      ++cells[key(p)].second;
      ++kept_samples;
    }
  const double area_per_probe = m.area() / static_cast<double>(surface.size());
  f.area_ratio = kept_samples * static_cast<double>(spacing) * spacing / (kept_probes * area_per_probe);
  for (const auto& [k, c] : cells) {
    const double area = c.first * area_per_probe;
    if (area < 40.0 * spacing * spacing) continue;
    ++f.patches;
    f.worst_local = std::max(f.worst_local, std::abs(std::sqrt(area / std::max(c.second, 1)) / spacing - 1.0));
  }
  const auto nearest = nearest_distances(samples);
  f.median_nearest = median(nearest) / spacing;
  f.min_nearest = *std::min_element(nearest.begin(), nearest.end()) / spacing;
  for (std::size_t k = 0; k < surface.size(); k += 10) {
    double best = 1e30;
    for (const auto& s : samples) best = std::min(best, distance(surface[k], s));
    f.worst_gap = std::max(f.worst_gap, best / spacing);
  }
  std::printf("samples %zu: area ratio %.4f, local spacing within %.1f %% over %d patches, nearest median %.3f "
              "min %.3f, widest gap %.3f spacings\n",
              samples.size(), f.area_ratio, 100 * f.worst_local, f.patches, f.median_nearest, f.min_nearest,
              f.worst_gap);
  return f;
}

SamplingFigures figures(const mesh::TriangleMesh& m, float spacing, const std::vector<Vec3f>& samples) {
  return figures(m, spacing, samples, [](const Vec3f&) { return true; });
}

/// The gates: spacing^2 of surface per sample within 2 % (the mesh's area matched); the
/// local spacing within 10 % of the requested one everywhere; no two samples closer than the disk
/// radius; no point of the surface farther than one spacing from a sample (no hole for a fluid
/// particle to pass).
void expect_even(const SamplingFigures& f) {
  EXPECT_NEAR(f.area_ratio, 1.0, 0.02);
  EXPECT_GE(f.patches, 8);
  EXPECT_LE(f.worst_local, 0.10);
  EXPECT_GE(f.min_nearest, 0.8 - 1e-5);
  EXPECT_LT(f.worst_gap, 1.0);
}

TEST(MeshSampling, APlaneIsSampledAtTheSpacingWithItsArea) {
  mesh::TriangleMesh square;
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  square.triangles = {{0, 2, 1}, {0, 3, 2}};
  const float spacing = 0.025f;
  const auto samples = sample_surface(square, spacing);
  for (const auto& p : samples) ASSERT_EQ(p.y, 0.0f);
  // Within two spacings of an edge a sampling has no neighbours beyond it and packs denser: the
  // interior is measured.
  const float margin = 2 * spacing;
  expect_even(figures(square, spacing, samples, [&](const Vec3f& p) {
    return p.x > margin && p.x < 1 - margin && p.z > margin && p.z < 1 - margin;
  }));
}

TEST(MeshSampling, ASphereMeshGivesTheAnalyticSphere) {
  const float radius = 0.2f, spacing = 0.02f;
  auto sphere = testing::icosphere(radius, 4, {0.5f, 0.5f, 0.5f});
  mesh::require_closed(sphere, "sphere");
  const auto samples = sample_surface(sphere, spacing);
  // On the sphere within a spacing (the flat faces lie at most R (1 - cos 2.3 deg) inside it).
  double worst = 0;
  for (const auto& p : samples) worst = std::max(worst, std::abs(distance(p, {0.5f, 0.5f, 0.5f}) - radius));
  EXPECT_LT(worst, 0.05 * spacing);
  // As many samples as the analytic sphere's area holds, spread evenly: each octant within 10 %.
  EXPECT_NEAR(static_cast<double>(samples.size()) * spacing * spacing / (4 * std::numbers::pi * radius * radius), 1.0,
              0.03);
  int octant[8] = {};
  for (const auto& p : samples) ++octant[(p.x > 0.5f) + 2 * (p.y > 0.5f) + 4 * (p.z > 0.5f)];
  for (const int c : octant) EXPECT_NEAR(c / (static_cast<double>(samples.size()) / 8.0), 1.0, 0.10);
  expect_even(figures(sphere, spacing, samples));
}

TEST(MeshSampling, TheBunnyIsSampledEvenlyAndTheSameEachTime) {
  const auto bunny = mesh::placed(*mesh::builtin_mesh("bunny"), {{0.03f, 0.03f, 0.03f}, {}, {}});
  const float spacing = 0.01f;
  const auto samples = sample_surface(bunny, spacing);
  EXPECT_EQ(samples, sample_surface(bunny, spacing));
  expect_even(figures(bunny, spacing, samples));
}

}  // namespace
}  // namespace fluidcast::sph
