#include "sph/mesh_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace fluidcast::sph {

namespace {

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed, portable sequence (std::uniform_real_distribution
/// is not specified bit for bit).
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

/// Candidates per kept point, and the disk radius / spacing. Random sequential adsorption saturates
/// slowly; measured on a sphere and on the bunny (tests/sph/test_mesh_sampling.cpp), 100 candidates
/// per point with disks of 0.8 spacing give spacing^2 of surface per point within 2 % (30 per
/// point: 4 % short; 0.835, the saturated value, 10 % short).
constexpr double kCandidatesPerPoint = 100.0;
constexpr double kDiskRadius = 0.8;

}  // namespace

std::vector<Vec3f> sample_surface(const mesh::TriangleMesh& mesh, float spacing) {
  const double s = spacing;
  const double density = kCandidatesPerPoint / (s * s);
  // 16 bytes a candidate: the sampler holds 100 per kept point.
  struct Candidate {
    float x, y, z;
    std::uint32_t key;
  };
  std::vector<Candidate> candidates;
  SplitMix random{0x5eed5eedULL};
  double carry = 0;
  for (const auto& tri : mesh.triangles) {
    const Vec3f& a = mesh.vertices[tri[0]];
    const Vec3f& b = mesh.vertices[tri[1]];
    const Vec3f& c = mesh.vertices[tri[2]];
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
    const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    // The running remainder gives small triangles their share without rounding them all away.
    carry += area * density;
    const auto count = static_cast<std::size_t>(std::floor(carry));
    carry -= static_cast<double>(count);
    for (std::size_t k = 0; k < count; ++k) {
      // Uniform on the triangle: (1 - sqrt(r1)) a + sqrt(r1) (1 - r2) b + sqrt(r1) r2 c.
      const double r1 = std::sqrt(random.uniform()), r2 = random.uniform();
      const double wb = r1 * (1 - r2), wc = r1 * r2;
      candidates.push_back({static_cast<float>(a.x + wb * ux + wc * vx), static_cast<float>(a.y + wb * uy + wc * vy),
                            static_cast<float>(a.z + wb * uz + wc * vz), static_cast<std::uint32_t>(random.next() >> 32)});
    }
  }
  // Visit the candidates in a random order, so that the kept set does not follow the triangles.
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& p, const Candidate& q) { return p.key < q.key; });
  const double r = kDiskRadius * s, r2 = r * r;
  const auto cell = [r](double v) { return static_cast<std::int64_t>(std::floor(v / r)); };
  const auto hash = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<std::uint64_t>(i) * 73856093ULL ^ static_cast<std::uint64_t>(j) * 19349663ULL ^
           static_cast<std::uint64_t>(k) * 83492791ULL;
  };
  // Kept points by cell of size r: a conflict lies in the 27 cells around.
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  std::vector<Vec3f> kept;
  for (const auto& p : candidates) {
    const std::int64_t ci = cell(p.x), cj = cell(p.y), ck = cell(p.z);
    bool free = true;
    for (std::int64_t k = ck - 1; k <= ck + 1 && free; ++k)
      for (std::int64_t j = cj - 1; j <= cj + 1 && free; ++j)
        for (std::int64_t i = ci - 1; i <= ci + 1 && free; ++i) {
          const auto it = cells.find(hash(i, j, k));
          if (it == cells.end()) continue;
          for (const std::uint32_t q : it->second) {
            const double dx = p.x - kept[q].x, dy = p.y - kept[q].y, dz = p.z - kept[q].z;
            if (dx * dx + dy * dy + dz * dz < r2) {
              free = false;
              break;
            }
          }
        }
    if (!free) continue;
    cells[hash(ci, cj, ck)].push_back(static_cast<std::uint32_t>(kept.size()));
    kept.push_back({p.x, p.y, p.z});
  }
  return kept;
}

}  // namespace fluidcast::sph
