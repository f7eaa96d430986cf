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
  EXPECT_THAT(error_of(R"({ "domain": )"), HasSubstr("scenes/x.json: /: is not valid JSON"));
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
