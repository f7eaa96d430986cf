// Obstacle meshes: OBJ and PLY read to the same triangles, every kind of broken mesh refused with
// the file named, placement, and the inside test against shapes whose inside is known.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "mesh/triangle_mesh.hpp"
#include "test_meshes.hpp"

namespace fluidcast::mesh {
namespace {

using testing::cube_obj;
using testing::icosphere;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const MeshError& e) {
    return e.what();
  }
  return "";
}

TriangleMesh closed(TriangleMesh m) {
  require_closed(m, "test");
  return m;
}

TEST(TriangleMesh, ObjCubeHasTheCubesAreaVolumeAndTriangles) {
  auto cube = parse_obj(cube_obj(), "cube.obj");
  EXPECT_EQ(cube.vertices.size(), 8u);
  EXPECT_EQ(cube.triangles.size(), 12u);
  require_closed(cube, "cube.obj");
  EXPECT_NEAR(cube.area(), 6.0, 1e-9);
  EXPECT_NEAR(cube.signed_volume(), 1.0, 1e-9);
  const Box3f b = cube.bounds();
  EXPECT_EQ(b.min, (Vec3f{0, 0, 0}));
  EXPECT_EQ(b.max, (Vec3f{1, 1, 1}));
}

/// The cube as PLY, in each of the three encodings, with an extra vertex property (a colour) and
/// an extra element that the reader must skip.
std::string cube_ply(const std::string& format) {
  const auto cube = closed(parse_obj(cube_obj(), "cube.obj"));
  std::string s = "ply\nformat " + format + " 1.0\ncomment made by the test\nelement vertex 8\n"
                  "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                  "element face 12\nproperty list uchar int vertex_indices\n"
                  "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  const bool big = format == "binary_big_endian";
  const auto put = [&](const void* p, std::size_t n) {
    std::string bytes(static_cast<const char*>(p), n);
    if (big != (std::endian::native == std::endian::big)) std::reverse(bytes.begin(), bytes.end());
    s += bytes;
  };
  if (format == "ascii") {
    for (const auto& v : cube.vertices)
      s += std::to_string(v.x) + " " + std::to_string(v.y) + " " + std::to_string(v.z) + " 255\n";
    for (const auto& t : cube.triangles)
      s += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
    s += "0 1\n";
    return s;
  }
  for (const auto& v : cube.vertices) {
    put(&v.x, 4);
    put(&v.y, 4);
    put(&v.z, 4);
    s += '\xff';
  }
  for (const auto& t : cube.triangles) {
    s += '\x03';
    for (const auto i : t) {
      const auto k = static_cast<std::int32_t>(i);
      put(&k, 4);
    }
  }
  const std::int32_t e[2] = {0, 1};
  put(&e[0], 4);
  put(&e[1], 4);
  return s;
}

TEST(TriangleMesh, PlyInEveryEncodingReadsTheSameCubeAsObj) {
  const auto expected = closed(parse_obj(cube_obj(), "cube.obj"));
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    const auto cube = parse_ply(cube_ply(format), "cube.ply");
    EXPECT_EQ(cube, expected);
  }
}

TEST(TriangleMesh, FilesAreReadByExtensionAndBadPathsNamed) {
  const auto dir = std::filesystem::temp_directory_path() / ("fluidcast_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto obj = (dir / "Cube.OBJ").string(), ply = (dir / "cube.ply").string();
  std::ofstream(obj) << cube_obj();
  std::ofstream(ply, std::ios::binary) << cube_ply("binary_little_endian");
  EXPECT_EQ(load_mesh_file(obj), load_mesh_file(ply));

  EXPECT_NE(message_of([&] { load_mesh_file((dir / "missing.obj").string()); }).find("missing.obj: cannot open"),
            std::string::npos);
  EXPECT_NE(message_of([&] { load_mesh_file((dir / "cube.stl").string()); }).find("(.obj or .ply)"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(TriangleMesh, BrokenMeshesAreRefusedNamingTheFileAndTheFault) {
  const auto fault = [](const std::string& text) {
    return message_of([&] {
      auto m = parse_obj(text, "bad.obj");
      require_closed(m, "bad.obj");
    });
  };
  EXPECT_NE(fault("# nothing\nv 0 0 0\n").find("bad.obj: has no triangles"), std::string::npos);
  EXPECT_NE(fault("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").find("vertex 0 is not finite"), std::string::npos);
  EXPECT_NE(fault("v 0 0 0\nv 1 0 0\nf 1 2 3\n").find("bad.obj: line 3: vertex index 3 is out of range"),
            std::string::npos);
  EXPECT_NE(fault("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n").find("line 4: not a vertex index: x"), std::string::npos);
  EXPECT_NE(fault("v 0 0\n").find("line 1: a vertex needs x y z"), std::string::npos);
  EXPECT_NE(fault("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n").find("repeats a vertex"), std::string::npos);
  // The cube without its last face: open, 4 edges on one triangle only.
  std::string open = cube_obj();
  open = open.substr(0, open.rfind("f "));
  EXPECT_NE(fault(open).find("bad.obj: is not a closed surface: 4 edges"), std::string::npos);
  // One face turned the other way: the orientation no longer agrees across its edges.
  std::string flipped = cube_obj();
  flipped.replace(flipped.find("f 1 2 6 5"), 9, "f 5 6 2 1");
  EXPECT_NE(fault(flipped).find("not consistently oriented"), std::string::npos);

  const auto ply_fault = [](const std::string& bytes) { return message_of([&] { parse_ply(bytes, "bad.ply"); }); };
  EXPECT_NE(ply_fault("solid stl\n").find("bad.ply: not a PLY file"), std::string::npos);
  std::string huge = cube_ply("binary_little_endian");
  huge.replace(huge.find("element face 12"), 15, "element face 4000000000");
  EXPECT_NE(ply_fault(huge).find("claims 4000000000 entries"), std::string::npos);
  std::string cut = cube_ply("binary_little_endian");
  cut.resize(cut.size() - 20);
  EXPECT_NE(ply_fault(cut).find("ends inside its data"), std::string::npos);
  std::string no_z = cube_ply("ascii");
  no_z.replace(no_z.find("property float z"), 16, "property float w");
  EXPECT_NE(ply_fault(no_z).find("lacks x, y or z"), std::string::npos);
}

TEST(TriangleMesh, AnInsideOutMeshIsTurnedTheRightWayOut) {
  auto cube = parse_obj(cube_obj(), "cube.obj");
  for (auto& t : cube.triangles) std::swap(t[1], t[2]);
  ASSERT_LT(cube.signed_volume(), 0);
  require_closed(cube, "cube.obj");
  EXPECT_NEAR(cube.signed_volume(), 1.0, 1e-9);
  EXPECT_TRUE(contains(cube, {0.5f, 0.5f, 0.5f}));
}

TEST(TriangleMesh, PlacementScalesRotatesAndTranslatesInThatOrder) {
  const auto cube = closed(parse_obj(cube_obj(), "cube.obj"));
  // Scale x by 2, turn 90 degrees about y (x -> -z), move up by 3.
  const auto p = placed(cube, {{2, 1, 1}, {0, 90, 0}, {0, 3, 0}});
  const Box3f b = p.bounds();
  EXPECT_NEAR(b.min.x, 0, 1e-6);
  EXPECT_NEAR(b.max.x, 1, 1e-6);
  EXPECT_NEAR(b.min.z, -2, 1e-6);
  EXPECT_NEAR(b.max.z, 0, 1e-6);
  EXPECT_NEAR(b.min.y, 3, 1e-6);
  EXPECT_NEAR(p.signed_volume(), 2.0, 1e-5);
  // A mirror keeps the triangles facing outwards.
  const auto mirrored = placed(cube, {{-1, 1, 1}, {}, {}});
  EXPECT_NEAR(mirrored.signed_volume(), 1.0, 1e-6);
}

TEST(TriangleMesh, WindingNumberIsOneInsideAndZeroOutside) {
  const auto sphere = closed(icosphere(0.5f, 3, {1, 1, 1}));
  // Points on rays from the centre: inside below the inscribed radius, outside beyond 0.5.
  const double inscribed = 0.5 * std::cos(std::numbers::pi / 40);  // faces are ~4.5 deg across
  int wrong = 0;
  for (int k = 0; k < 200; ++k) {
    const double theta = std::acos(1 - 2 * (k + 0.5) / 200), phi = k * 2.399963;
    const double dx = std::sin(theta) * std::cos(phi), dy = std::sin(theta) * std::sin(phi), dz = std::cos(theta);
    for (const double r : {0.0, 0.25, 0.97 * inscribed, 0.51, 0.8, 3.0}) {
      const Vec3f p{static_cast<float>(1 + r * dx), static_cast<float>(1 + r * dy), static_cast<float>(1 + r * dz)};
      const double w = winding_number(sphere, p);
      const bool inside = r < 0.5;
      wrong += contains(sphere, p) != inside;
      EXPECT_NEAR(w, inside ? 1.0 : 0.0, 1e-6) << "r = " << r;
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(TriangleMesh, TheBinnedRayTestAgreesWithTheWindingNumber) {
  const TriangleMesh& bunny = *builtin_mesh("bunny");
  const InsideTest test(bunny);
  const Box3f b = bunny.bounds();
  std::uint64_t state = 7;
  const auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>(static_cast<double>(state >> 11) * 0x1.0p-53);
  };
  int inside = 0, disagree = 0;
  for (int k = 0; k < 3000; ++k) {
    // The bounds grown by 10 %, and every tenth point on a vertex's x and z (a grazing ray).
    Vec3f p{b.min.x + (1.2f * uniform() - 0.1f) * (b.max.x - b.min.x), b.min.y + (1.2f * uniform() - 0.1f) * (b.max.y - b.min.y),
            b.min.z + (1.2f * uniform() - 0.1f) * (b.max.z - b.min.z)};
    if (k % 10 == 0) {
      const auto& v = bunny.vertices[static_cast<std::size_t>(k) % bunny.vertices.size()];
      p.x = v.x;
      p.z = v.z;
    }
    const bool expected = contains(bunny, p);
    inside += expected;
    disagree += test.contains(p) != expected;
  }
  EXPECT_EQ(disagree, 0);
  EXPECT_GT(inside, 300);  // the test saw both answers
}

TEST(TriangleMesh, TheShippedBunnyIsClosedAndHoldsItsOwnBody) {
  const TriangleMesh* bunny = builtin_mesh("bunny");
  ASSERT_NE(bunny, nullptr);
  EXPECT_EQ(builtin_mesh("teapot"), nullptr);
  EXPECT_EQ(bunny->triangles.size(), 3674u);
  EXPECT_GT(bunny->signed_volume(), 0);
  const Box3f b = bunny->bounds();
  // Above its bounds and beside it: outside. The centroid of a thick body part (the haunch, the
  // middle of the bounds' lower half) is inside.
  EXPECT_FALSE(contains(*bunny, {0, b.max.y + 1, 0}));
  EXPECT_FALSE(contains(*bunny, {b.max.x + 0.1f, 0.5f * (b.min.y + b.max.y), 0}));
  EXPECT_NEAR(winding_number(*bunny, {0.5f * (b.min.x + b.max.x), b.min.y + 0.3f * (b.max.y - b.min.y),
                                       0.5f * (b.min.z + b.max.z)}),
              1.0, 1e-6);
}

}  // namespace
}  // namespace fluidcast::mesh
