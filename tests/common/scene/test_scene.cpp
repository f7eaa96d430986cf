// Scene files: every built-in scene parses and equals its file in scenes/; bad input of every
// kind is rejected with the source name and the JSON path.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "scene/scene.hpp"

namespace fluidcast::scene {
namespace {

using ::testing::HasSubstr;

const char* kMinimal = R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] } })";

std::string error_of(const std::string& json, const std::string& source = "scenes/x.json") {
  try {
    (void)parse_scene(json, source);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scene, MinimalSceneHasDocumentedDefaults) {
  const Scene s = parse_scene(kMinimal, "minimal.json");
  EXPECT_EQ(s.name, "minimal.json");
  EXPECT_EQ(s.domain.max, (Vec3f{1, 1, 1}));
  EXPECT_FLOAT_EQ(s.particle_spacing, 0.02f);
  EXPECT_FLOAT_EQ(s.support_factor, 2.0f);
  EXPECT_FLOAT_EQ(s.physics.rest_density, 1000.0f);
  EXPECT_FLOAT_EQ(s.physics.gravity.y, -9.81f);
  EXPECT_EQ(s.physics.equation_of_state, EquationOfState::Tait);
  EXPECT_EQ(s.boundary.model, BoundaryModel::BouncingBox);
  EXPECT_FLOAT_EQ(s.frame_rate, 60.0f);
  EXPECT_EQ(s.render.field_function, wire::FieldFunction::Compact);
  EXPECT_TRUE(s.blocks.empty());
  EXPECT_TRUE(generate_particles(s).positions.empty());
}

TEST(Scene, BuiltinScenesParseAndMatchTheirFiles) {
  const auto names = builtin_scene_names();
  ASSERT_GE(names.size(), 5u);
  EXPECT_NE(std::find(names.begin(), names.end(), kDefaultSceneName), names.end());
  for (const auto& name : names) {
    const Scene builtin = load_scene(name);
    const std::string path = std::string(FLUIDCAST_SOURCE_DIR) + "/scenes/" + name + ".json";
    Scene from_file = load_scene(path);
    EXPECT_EQ(builtin.name, name);
    EXPECT_EQ(from_file, builtin) << name;
    EXPECT_FALSE(generate_particles(builtin).positions.empty()) << name;
  }
}

TEST(Scene, ShippedScenesHaveTheirShapes) {
  const Scene dam = load_scene("dam_break");
  ASSERT_EQ(dam.blocks.size(), 1u);
  const Box3f column = dam.blocks[0].box;
  EXPECT_FLOAT_EQ(column.max.y - column.min.y, 2 * (column.max.x - column.min.x));  // a x 2a
  EXPECT_GE(generate_particles(load_scene("large_dam_break")).positions.size(), 100'000u);
  const auto seed = generate_particles(load_scene("seed_box"));
  EXPECT_NEAR(static_cast<double>(seed.positions.size()), 100.0, 10.0);
  const Scene seed_scene = load_scene("seed_box");
  EXPECT_FLOAT_EQ(seed_scene.support_radius(), 0.1f);
  EXPECT_FLOAT_EQ(seed_scene.physics.stiffness, 20.0f);
  EXPECT_EQ(load_scene("drop").spheres.size(), 1u);
}

TEST(Scene, FillsBlocksOnTheLatticeAndSpheresInsideTheirRadius) {
  const Scene s = parse_scene(R"({
    "domain": { "min": [0, 0, 0], "max": [1, 1, 1] },
    "particle_spacing": 0.1,
    "fluid": {
      "blocks": [ { "min": [0, 0, 0], "max": [0.3, 0.2, 0.1], "velocity": [1, 2, 3] } ],
      "spheres": [ { "centre": [0.5, 0.5, 0.5], "radius": 0.1 } ],
      "particles": [ { "position": [0.9, 0.9, 0.9] } ]
    }
  })", "fill.json");
  const auto p = generate_particles(s);
  ASSERT_EQ(p.positions.size(), 3u * 2u * 1u + 7u + 1u);  // block, sphere (centre + 6), explicit
  EXPECT_FLOAT_EQ(p.positions[0].x, 0.05f);
  EXPECT_FLOAT_EQ(p.positions[5].x, 0.25f);
  EXPECT_FLOAT_EQ(p.positions[5].y, 0.15f);
  EXPECT_EQ(p.velocities[0], (Vec3f{1, 2, 3}));
  EXPECT_EQ(p.positions.back(), (Vec3f{0.9f, 0.9f, 0.9f}));
}

TEST(Scene, ErrorsNameTheFileAndTheJsonPath) {
  EXPECT_EQ(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "physics": { "rest_density": -1 } })"),
            "scenes/x.json: /physics/rest_density: must be > 0 (got -1)");
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "particle_spacing": 0 })"),
              HasSubstr("scenes/x.json: /particle_spacing: must be > 0"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "particle_spacing": "big" })"),
              HasSubstr("/particle_spacing: must be a number"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "physcs": {} })"),
              HasSubstr("scenes/x.json: /physcs: unknown key"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "physics": { "viscosty": 1 } })"),
              HasSubstr("/physics/viscosty: unknown key"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1, 1] } })"),
              HasSubstr("/domain/max: must be an array of 3 numbers"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1, "a", 1] } })"),
              HasSubstr("/domain/max/1: must be a finite number"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1, -1, 1] } })"),
              HasSubstr("/domain/max: must be greater than min"));
  EXPECT_THAT(error_of(R"({ "particle_spacing": 0.1 })"), HasSubstr("scenes/x.json: /domain: is required"));
  EXPECT_THAT(error_of(R"([1, 2])"), HasSubstr("scenes/x.json: /: must be an object"));
  EXPECT_THAT(error_of(R"({ "domain": )"), HasSubstr("scenes/x.json: /domain: is not valid JSON"));
  EXPECT_THAT(error_of(R"([1, )"), HasSubstr("scenes/x.json: /: is not valid JSON"));
  // A number no double holds: the parser's own error, with the file and the field it was in.
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "physics": { "viscosity": 1e999 } })"),
              HasSubstr("scenes/x.json: /physics/viscosity: holds a number out of range"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] },
                           "fluid": { "blocks": [ { "min": [0,0,0], "max": [0.5,0.5,0.5] },
                                                  { "min": [0.5,0,0], "max": [1.5,0.5,0.5] } ] } })"),
              HasSubstr("/fluid/blocks/1: fluid block lies outside the domain"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] },
                           "fluid": { "spheres": [ { "centre": [0.95, 0.5, 0.5], "radius": 0.1 } ] } })"),
              HasSubstr("/fluid/spheres/0: fluid sphere lies outside the domain"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] },
                           "fluid": { "particles": [ { "position": [2, 0, 0] } ] } })"),
              HasSubstr("/fluid/particles/0/position: lies outside the domain"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "max_particles": 100,
                           "particle_spacing": 0.05,
                           "fluid": { "blocks": [ { "min": [0,0,0], "max": [1,1,1] } ] } })"),
              HasSubstr("scenes/x.json: /fluid/blocks/0: makes more than max_particles = 100"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "physics": { "equation_of_state": "steam" } })"),
              HasSubstr("/physics/equation_of_state: must be one of ideal_gas, tait (got \"steam\")"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "boundary": { "restitution": 2 } })"),
              HasSubstr("/boundary/restitution: must be in [0, 1]"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "boundary": { "clearance": 0.5 } })"),
              HasSubstr("/boundary/clearance: must be in [0, 0.4] particle spacings"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "frame_rate": 0 })"),
              HasSubstr("/frame_rate: must be in (0, 10000]"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [100,100,100] }, "particle_spacing": 0.001 })"),
              HasSubstr("/particle_spacing: too small for the domain"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "max_particles": 1.5 })"),
              HasSubstr("/max_particles: must be a positive integer"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "render": { "field_function": 3 } })"),
              HasSubstr("/render/field_function: must be one of"));
}

TEST(Scene, LoadSceneNamesMissingFiles) {
  try {
    (void)load_scene("/nonexistent/dir/scene.json");
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/scene.json"));
    EXPECT_THAT(e.what(), HasSubstr("dam_break"));  // lists the built-in names
  }
}

TEST(Scene, LoadSceneReadsAFileAndNamesItInErrors) {
  const auto path = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test_scene_bad.json";
  {
    std::ofstream out(path);
    out << R"({ "domain": { "min": [0,0,0], "max": [1,1,1] }, "time_stepping": { "cfl_number": 3 } })";
  }
  try {
    (void)load_scene(path.string());
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ": /time_stepping/cfl_number: must be in (0, 1]"));
  }
  std::filesystem::remove(path);
}

TEST(Scene, SceneInfoCarriesTheRenderHints) {
  const Scene s = load_scene("seed_box");
  const SceneInfoData info = scene_info(s, 100);
  EXPECT_EQ(info.particle_count, 100u);
  EXPECT_EQ(info.scene_name, "seed_box");
  EXPECT_FLOAT_EQ(info.particle_radius, s.render.particle_radius);
  EXPECT_FLOAT_EQ(info.iso_level, s.render.iso_level);
  EXPECT_EQ(info.domain, s.domain);
}

}  // namespace
}  // namespace fluidcast::scene

namespace fluidcast::scene {
namespace {

const char* kObstacleScene = R"({
  "domain": { "min": [0, 0, 0], "max": [1, 1, 1] },
  "particle_spacing": 0.05,
  "fluid": { "blocks": [ { "min": [0, 0, 0], "max": [1, 0.5, 1] } ] },
  "boundary": { "model": "boundary_particles" },
  "obstacles": [ { "mesh": "bunny", "scale": 0.04, "rotation": [0, 90, 0], "translation": [0.5, 0.001, 0.5] } ]
})";

TEST(Scene, ObstaclesArePlacedAndTheFluidInsideThemLeftOut) {
  const Scene s = parse_scene(kObstacleScene, "bunny.json");
  ASSERT_EQ(s.obstacles.size(), 1u);
  const auto& o = s.obstacles[0];
  EXPECT_EQ(o.mesh, "bunny");
  EXPECT_EQ(o.placement.scale, (Vec3f{0.04f, 0.04f, 0.04f}));
  EXPECT_EQ(o.placement.rotation_degrees, (Vec3f{0, 90, 0}));
  EXPECT_EQ(o.triangles, mesh::placed(*mesh::builtin_mesh("bunny"), o.placement));
  // 20 x 10 x 20 lattice points, less those inside the bunny (0.39 m tall: its lower part is in
  // the block).
  const auto particles = generate_particles(s);
  const mesh::InsideTest inside(o.triangles);
  std::size_t removed = 20 * 10 * 20 - particles.positions.size();
  EXPECT_GT(removed, 50u);
  for (const auto& p : particles.positions) ASSERT_FALSE(inside.contains(p));
  // The same block without the obstacle keeps every point.
  std::size_t inside_before = 0;
  Scene without = s;
  without.obstacles.clear();
  for (const auto& p : generate_particles(without).positions) inside_before += inside.contains(p) ? 1 : 0;
  EXPECT_EQ(inside_before, removed);
  // Viewers get the placed mesh to draw.
  const auto info = scene_info(s, particles.positions.size());
  ASSERT_EQ(info.obstacles.size(), 1u);
  EXPECT_EQ(info.obstacles[0].positions.size(), 3 * o.triangles.vertices.size());
  EXPECT_EQ(info.obstacles[0].indices.size(), 3 * o.triangles.triangles.size());
  EXPECT_EQ(info.obstacles[0].positions[3], o.triangles.vertices[1].x);
}

TEST(Scene, ObstacleMeshFilesAreReadBesideTheSceneFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("fluidcast_obstacle_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "box.obj") << "v 0.2 0 0.2\nv 0.4 0 0.2\nv 0.4 0.2 0.2\nv 0.2 0.2 0.2\n"
                                               "v 0.2 0 0.4\nv 0.4 0 0.4\nv 0.4 0.2 0.4\nv 0.2 0.2 0.4\n"
                                               "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";
  std::ofstream(dir / "open.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto write = [&](const std::string& mesh_key) {
    std::ofstream(dir / "s.json") << R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] },
      "boundary": { "model": "boundary_particles" }, "obstacles": [ { "mesh": ")" << mesh_key << R"(" } ] })";
    return (dir / "s.json").string();
  };
  const Scene s = load_scene(write("meshes/box.obj"));
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_NEAR(s.obstacles[0].triangles.area(), 6 * 0.04, 1e-6);
  const auto error = [&](const std::string& key) {
    try {
      (void)load_scene(write(key));
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("meshes/missing.obj"), HasSubstr("/obstacles/0/mesh: "));
  EXPECT_THAT(error("meshes/missing.obj"), HasSubstr("missing.obj: cannot open the file (built-in meshes: bunny)"));
  EXPECT_THAT(error("open.obj"), HasSubstr("open.obj: is not a closed surface"));
  EXPECT_THAT(error("teapot"), HasSubstr("teapot: not a mesh file this program reads"));
  std::filesystem::remove_all(dir);
}

TEST(Scene, BadObstaclesAreRefusedWithTheirPath) {
  const auto with = [](const std::string& obstacle, const std::string& boundary = "boundary_particles") {
    return R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] }, "boundary": { "model": ")" + boundary +
           R"(" }, "obstacles": [ )" + obstacle + " ] }";
  };
  EXPECT_THAT(error_of(with(R"({ "scale": 0.03 })")), HasSubstr("/obstacles/0/mesh: is required"));
  EXPECT_THAT(error_of(with(R"({ "mesh": "bunny", "scale": 0 })")), HasSubstr("/obstacles/0/scale: must not be 0"));
  EXPECT_THAT(error_of(with(R"({ "mesh": "bunny", "scale": [1, 0, 1] })")), HasSubstr("/obstacles/0/scale"));
  EXPECT_THAT(error_of(with(R"({ "mesh": "bunny", "scale": 0.03, "translation": [0.5, 0.01, 0.5], "sclae": 1 })")), HasSubstr("/obstacles/0/sclae: unknown key"));
  // A surface that would take more boundary particles than the sampler may hold.
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] }, "particle_spacing": 0.001,
                          "boundary": { "model": "boundary_particles" },
                          "obstacles": [ { "mesh": "bunny", "scale": 0.09, "translation": [0.5, 0.01, 0.5] } ] })"),
              HasSubstr("boundary particles at particle_spacing 0.001000, more than 400000"));
  // The bunny as scanned is ten units across: far outside a 1 m domain.
  EXPECT_THAT(error_of(with(R"({ "mesh": "bunny" })")), HasSubstr("/obstacles/0: the placed mesh (from (-4.958, -0.003, -3.730) to (4.949, 9.655, 3.811)) leaves the domain"));
  EXPECT_THAT(error_of(with(R"({ "mesh": "bunny", "scale": 0.03, "translation": [0.5, 0.01, 0.5] })", "bouncing_box")),
              HasSubstr("/obstacles: obstacles are sampled into boundary particles"));
  EXPECT_THAT(error_of(R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] }, "obstacles": {} })"),
              HasSubstr("/obstacles: must be an array"));
}

TEST(Scene, SurfaceTensionAndAdhesionNeedTheSolverAndWallsThatHaveThem) {
  const auto with = [](const std::string& physics, const std::string& rest) {
    return R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] }, "physics": )" + physics + rest + " }";
  };
  // Both solvers have surface tension and adhesion (sph/forces/); the implicit viscosity is DFSPH's.
  EXPECT_FLOAT_EQ(parse_scene(with(R"({ "surface_tension": 1 })", ""), "x.json").physics.surface_tension, 1.0f);
  EXPECT_THAT(error_of(with(R"({ "kinematic_viscosity": 0.01, "viscosity_solver": "implicit" })", "")),
              HasSubstr("/physics/viscosity_solver: the implicit viscosity is solved between DFSPH's"));
  EXPECT_THAT(error_of(with(R"({ "adhesion": 5 })", "")),
              HasSubstr("/physics/adhesion: adhesion pulls fluid towards boundary particles"));
  EXPECT_THAT(error_of(with(R"({ "adhesion": 5 })", R"(, "solver": "dfsph")")),
              HasSubstr("/physics/adhesion: adhesion pulls fluid towards boundary particles"));
  EXPECT_THAT(error_of(with(R"({ "surface_tension": -1 })", R"(, "solver": "dfsph")")),
              HasSubstr("/physics/surface_tension: must be in [0, 100]"));
  const Scene s = parse_scene(with(R"({ "surface_tension": 0.5, "adhesion": 20 })",
                                   R"(, "solver": "dfsph", "boundary": { "model": "boundary_particles" })"),
                              "x.json");
  EXPECT_FLOAT_EQ(s.physics.surface_tension, 0.5f);
  EXPECT_FLOAT_EQ(s.physics.adhesion, 20.0f);
  EXPECT_FALSE(s.physics.implicit_viscosity);
  EXPECT_TRUE(load_scene("slime_bunny").physics.implicit_viscosity);
  EXPECT_THAT(error_of(with(R"({ "viscosity_solver": "magic" })", "")),
              HasSubstr("/physics/viscosity_solver: must be one of explicit, implicit"));
}

TEST(Scene, AMaterialsLookReachesTheSceneInfo) {
  const std::string base = R"({ "domain": { "min": [0, 0, 0], "max": [1, 1, 1] }, "material": )";
  const Scene s = parse_scene(base + R"({ "name": "milk", "colour": [0.95, 0.94, 0.9], "reflectivity": 0.05,
                                            "absorption": 800 } })", "milk.json");
  ASSERT_TRUE(s.material.has_value());
  EXPECT_EQ(s.material->name, "milk");
  EXPECT_EQ(scene_info(s, 0).material, s.material);
  EXPECT_FALSE(parse_scene(kMinimal, "x.json").material.has_value());
  EXPECT_FALSE(scene_info(parse_scene(kMinimal, "x.json"), 0).material.has_value());
  EXPECT_THAT(error_of(base + R"({ "colour": [1.5, 0, 0] } })"), HasSubstr("/material/colour: must have every component"));
  EXPECT_THAT(error_of(base + R"({ "reflectivity": 2 } })"), HasSubstr("/material/reflectivity: must be in [0, 1]"));
  EXPECT_THAT(error_of(base + R"({ "absorption": -1 } })"), HasSubstr("/material/absorption: must be in [0, 1e6]"));
  EXPECT_THAT(error_of(base + R"({ "color": [1, 1, 1] } })"), HasSubstr("/material/color: unknown key"));
}

}  // namespace
}  // namespace fluidcast::scene
