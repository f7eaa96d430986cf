#include "scene/scene.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fluidcast::embedded {
extern const unsigned char scene_dam_break[];
extern const std::size_t scene_dam_break_size;
extern const unsigned char scene_hydrostatic[];
extern const std::size_t scene_hydrostatic_size;
extern const unsigned char scene_drop[];
extern const std::size_t scene_drop_size;
extern const unsigned char scene_seed_box[];
extern const std::size_t scene_seed_box_size;
extern const unsigned char scene_large_dam_break[];
extern const std::size_t scene_large_dam_break_size;
extern const unsigned char scene_bunny_pour[];
extern const std::size_t scene_bunny_pour_size;
extern const unsigned char scene_milk_bunny[];
extern const std::size_t scene_milk_bunny_size;
extern const unsigned char scene_mucus_bunny[];
extern const std::size_t scene_mucus_bunny_size;
extern const unsigned char scene_slime_bunny[];
extern const std::size_t scene_slime_bunny_size;
}  // namespace fluidcast::embedded

namespace fluidcast::scene {

namespace {

using nlohmann::json;

struct BuiltinScene {
  const char* name;
  const unsigned char* bytes;
  std::size_t size;
};

const std::vector<BuiltinScene>& builtin_scenes() {
  static const std::vector<BuiltinScene> scenes = {
      {"dam_break", embedded::scene_dam_break, embedded::scene_dam_break_size},
      {"hydrostatic", embedded::scene_hydrostatic, embedded::scene_hydrostatic_size},
      {"drop", embedded::scene_drop, embedded::scene_drop_size},
      {"seed_box", embedded::scene_seed_box, embedded::scene_seed_box_size},
      {"large_dam_break", embedded::scene_large_dam_break, embedded::scene_large_dam_break_size},
      {"bunny_pour", embedded::scene_bunny_pour, embedded::scene_bunny_pour_size},
      {"milk_bunny", embedded::scene_milk_bunny, embedded::scene_milk_bunny_size},
      {"mucus_bunny", embedded::scene_mucus_bunny, embedded::scene_mucus_bunny_size},
      {"slime_bunny", embedded::scene_slime_bunny, embedded::scene_slime_bunny_size},
  };
  return scenes;
}

std::string describe(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

/// Reads one JSON object strictly: every key it holds must be consumed, types are checked, and
/// every error names the source and the JSON pointer.
class ObjectReader {
 public:
  ObjectReader(const json& object, std::string_view source, std::string path)
      : object_(object), source_(source), path_(std::move(path)) {
    if (!object_.is_object()) fail("", "must be an object (got " + describe(object_) + ")");
  }

  [[noreturn]] void fail(std::string_view key, const std::string& problem) const {
    throw SceneError(source_, key.empty() ? path_ : path_ + "/" + std::string(key), problem);
  }

  [[nodiscard]] std::string child_path(std::string_view key) const {
    return path_ + "/" + std::string(key);
  }

  [[nodiscard]] const json* find(std::string_view key) {
    seen_.insert(std::string(key));
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  /// A finite number; `check` returns an empty string when the value is allowed.
  void number(std::string_view key, float& out,
              const std::function<std::string(double)>& check = {}) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_number()) fail(key, "must be a number (got " + describe(*value) + ")");
    const double v = value->get<double>();
    if (!std::isfinite(v) || std::abs(v) > 1e30) fail(key, "must be a finite number");
    if (check) {
      const std::string problem = check(v);
      if (!problem.empty()) fail(key, problem + " (got " + describe(*value) + ")");
    }
    out = static_cast<float>(v);
  }

  void positive(std::string_view key, float& out) {
    number(key, out, [](double v) { return v > 0 ? "" : "must be > 0"; });
  }
  void non_negative(std::string_view key, float& out) {
    number(key, out, [](double v) { return v >= 0 ? "" : "must be >= 0"; });
  }
  void unit_interval(std::string_view key, float& out) {
    number(key, out, [](double v) { return v >= 0 && v <= 1 ? "" : "must be in [0, 1]"; });
  }

  void count(std::string_view key, std::size_t& out) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_number_integer() || value->get<double>() < 1)
      fail(key, "must be a positive integer (got " + describe(*value) + ")");
    out = value->get<std::size_t>();
  }

  void boolean(std::string_view key, bool& out) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_boolean()) fail(key, "must be true or false (got " + describe(*value) + ")");
    out = value->get<bool>();
  }

  void string(std::string_view key, std::string& out) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_string()) fail(key, "must be a string (got " + describe(*value) + ")");
    out = value->get<std::string>();
  }

  template <class Enum>
  void choice(std::string_view key, Enum& out, const std::map<std::string, Enum>& names) {
    const json* value = find(key);
    if (value == nullptr) return;
    std::string allowed;
    for (const auto& [name, e] : names) allowed += (allowed.empty() ? "" : ", ") + name;
    if (!value->is_string()) fail(key, "must be one of " + allowed + " (got " + describe(*value) + ")");
    const auto it = names.find(value->get<std::string>());
    if (it == names.end()) fail(key, "must be one of " + allowed + " (got " + describe(*value) + ")");
    out = it->second;
  }

  void vec3(std::string_view key, Vec3f& out) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_array() || value->size() != 3)
      fail(key, "must be an array of 3 numbers (got " + describe(*value) + ")");
    float* components[3] = {&out.x, &out.y, &out.z};
    for (std::size_t i = 0; i < 3; ++i) {
      const json& c = (*value)[i];
      if (!c.is_number() || !std::isfinite(c.get<double>()) || std::abs(c.get<double>()) > 1e30)
        fail(std::string(key) + "/" + std::to_string(i), "must be a finite number (got " + describe(c) + ")");
      *components[i] = c.get<float>();
    }
  }

  void required(std::string_view key) {
    if (object_.find(key) == object_.end()) fail(key, "is required");
  }

  /// Rejects keys that no reader asked for (typos would otherwise be silently ignored).
  void finish() const {
    for (const auto& [key, value] : object_.items()) {
      if (!seen_.contains(key)) fail(key, "unknown key");
    }
  }

 private:
  const json& object_;
  std::string_view source_;
  std::string path_;
  std::set<std::string, std::less<>> seen_;
};

void read_box(ObjectReader& parent, std::string_view key, Box3f& box, std::string_view source) {
  const json* value = parent.find(key);
  if (value == nullptr) return;
  ObjectReader reader(*value, source, parent.child_path(key));
  reader.required("min");
  reader.required("max");
  reader.vec3("min", box.min);
  reader.vec3("max", box.max);
  reader.finish();
  if (!(box.min.x < box.max.x && box.min.y < box.max.y && box.min.z < box.max.z))
    reader.fail("max", "must be greater than min in every component");
}

template <class Item>
void read_array(ObjectReader& parent, std::string_view key, std::vector<Item>& out,
                std::string_view source,
                const std::function<Item(ObjectReader&)>& read_item) {
  const json* value = parent.find(key);
  if (value == nullptr) return;
  if (!value->is_array()) parent.fail(key, "must be an array (got " + describe(*value) + ")");
  out.clear();
  for (std::size_t i = 0; i < value->size(); ++i) {
    ObjectReader reader((*value)[i], source, parent.child_path(key) + "/" + std::to_string(i));
    out.push_back(read_item(reader));
    reader.finish();
  }
}

bool inside(const Box3f& box, const Vec3f& p) {
  return p.x >= box.min.x && p.x <= box.max.x && p.y >= box.min.y && p.y <= box.max.y &&
         p.z >= box.min.z && p.z <= box.max.z;
}

void read_fluid(ObjectReader& root, Scene& scene, std::string_view source) {
  const json* value = root.find("fluid");
  if (value == nullptr) return;
  ObjectReader fluid(*value, source, root.child_path("fluid"));
  read_array<FluidBlock>(fluid, "blocks", scene.blocks, source, [&](ObjectReader& r) {
    FluidBlock block;
    r.required("min");
    r.required("max");
    r.vec3("min", block.box.min);
    r.vec3("max", block.box.max);
    r.vec3("velocity", block.velocity);
    if (!(block.box.min.x < block.box.max.x && block.box.min.y < block.box.max.y &&
          block.box.min.z < block.box.max.z))
      r.fail("max", "must be greater than min in every component");
    if (!inside(scene.domain, block.box.min) || !inside(scene.domain, block.box.max))
      r.fail("", "fluid block lies outside the domain");
    return block;
  });
  read_array<FluidSphere>(fluid, "spheres", scene.spheres, source, [&](ObjectReader& r) {
    FluidSphere sphere;
    r.required("centre");
    r.required("radius");
    r.vec3("centre", sphere.centre);
    r.positive("radius", sphere.radius);
    r.vec3("velocity", sphere.velocity);
    const Vec3f lo{sphere.centre.x - sphere.radius, sphere.centre.y - sphere.radius,
                   sphere.centre.z - sphere.radius};
    const Vec3f hi{sphere.centre.x + sphere.radius, sphere.centre.y + sphere.radius,
                   sphere.centre.z + sphere.radius};
    if (!inside(scene.domain, lo) || !inside(scene.domain, hi))
      r.fail("", "fluid sphere lies outside the domain");
    return sphere;
  });
  read_array<ExplicitParticle>(fluid, "particles", scene.particles, source, [&](ObjectReader& r) {
    ExplicitParticle particle;
    r.required("position");
    r.vec3("position", particle.position);
    r.vec3("velocity", particle.velocity);
    if (!inside(scene.domain, particle.position)) r.fail("position", "lies outside the domain");
    return particle;
  });
  fluid.finish();
}

void read_physics(ObjectReader& root, Physics& physics, std::string_view source) {
  const json* value = root.find("physics");
  if (value == nullptr) return;
  ObjectReader r(*value, source, root.child_path("physics"));
  r.positive("rest_density", physics.rest_density);
  r.vec3("gravity", physics.gravity);
  r.choice("equation_of_state", physics.equation_of_state,
           {{"tait", EquationOfState::Tait}, {"ideal_gas", EquationOfState::IdealGas}});
  r.number("tait_exponent", physics.tait_exponent,
           [](double v) { return v >= 1 && v <= 10 ? "" : "must be in [1, 10]"; });
  r.non_negative("speed_of_sound", physics.speed_of_sound);
  r.non_negative("stiffness", physics.stiffness);
  r.number("viscosity", physics.viscosity,
           [](double v) { return v >= 0 && v <= 10 ? "" : "must be in [0, 10]"; });
  r.unit_interval("xsph", physics.xsph);
  r.number("kinematic_viscosity", physics.kinematic_viscosity,
           [](double v) { return v >= 0 && v <= 1 ? "" : "must be in [0, 1] m^2/s"; });
  r.choice("viscosity_solver", physics.implicit_viscosity, {{"explicit", false}, {"implicit", true}});
  r.number("surface_tension", physics.surface_tension,
           [](double v) { return v >= 0 && v <= 100 ? "" : "must be in [0, 100]"; });
  r.number("adhesion", physics.adhesion, [](double v) { return v >= 0 && v <= 1000 ? "" : "must be in [0, 1000]"; });
  r.finish();
}

void read_boundary(ObjectReader& root, Boundary& boundary, std::string_view source) {
  const json* value = root.find("boundary");
  if (value == nullptr) return;
  ObjectReader r(*value, source, root.child_path("boundary"));
  r.choice("model", boundary.model,
           {{"bouncing_box", BoundaryModel::BouncingBox},
            {"boundary_particles", BoundaryModel::BoundaryParticles}});
  r.unit_interval("restitution", boundary.restitution);
  r.unit_interval("friction", boundary.friction);
  r.number("clearance", boundary.clearance,
           [](double v) { return v >= 0 && v <= 0.4 ? "" : "must be in [0, 0.4] particle spacings"; });
  r.finish();
}

void read_time_stepping(ObjectReader& root, TimeStepping& ts, std::string_view source) {
  const json* value = root.find("time_stepping");
  if (value == nullptr) return;
  ObjectReader r(*value, source, root.child_path("time_stepping"));
  r.number("cfl_number", ts.cfl_number,
           [](double v) { return v > 0 && v <= 1 ? "" : "must be in (0, 1]"; });
  r.number("force_factor", ts.force_factor,
           [](double v) { return v > 0 && v <= 1 ? "" : "must be in (0, 1]"; });
  r.non_negative("max_time_step", ts.max_time_step);
  r.non_negative("speed_limit", ts.speed_limit);
  r.finish();
}

void read_dfsph(ObjectReader& root, DfsphSettings& d, std::string_view source) {
  const json* value = root.find("dfsph");
  if (value == nullptr) return;
  ObjectReader r(*value, source, root.child_path("dfsph"));
  r.number("cfl_number", d.cfl_number,
           [](double v) { return v > 0 && v <= 2 ? "" : "must be in (0, 2]"; });
  r.number("min_time_step", d.min_time_step,
           [](double v) { return v >= 1e-7 && v <= 1 ? "" : "must be in [1e-7, 1] s"; });
  r.non_negative("max_time_step", d.max_time_step);
  r.number("max_density_error", d.max_density_error,
           [](double v) { return v > 0 && v <= 10 ? "" : "must be in (0, 10] percent"; });
  r.number("max_divergence_error", d.max_divergence_error,
           [](double v) { return v > 0 && v <= 1000 ? "" : "must be in (0, 1000] percent per second"; });
  r.number("over_pressure_weight", d.over_pressure_weight,
           [](double v) { return v >= 0 && v <= 1 ? "" : "must be in [0, 1]"; });
  r.count("min_iterations", d.min_iterations);
  r.count("max_iterations", d.max_iterations);
  if (d.max_iterations > 100000) r.fail("max_iterations", "must be at most 100000");
  if (d.min_iterations > d.max_iterations)
    r.fail("min_iterations", "must not exceed max_iterations (" + std::to_string(d.max_iterations) + ")");
  r.boolean("divergence_solve", d.divergence_solve);
  r.boolean("warm_start", d.warm_start);
  r.number("chebyshev_rho", d.chebyshev_rho,
           [](double v) { return v >= 0 && v < 0.999 ? "" : "must be in [0, 0.999)"; });
  r.boolean("hydrostatic_start", d.hydrostatic_start);
  r.boolean("nonlinear_prediction", d.nonlinear_prediction);
  r.boolean("step_error_control", d.step_error_control);
  r.finish();
  if (d.max_time_step > 0 && d.max_time_step < d.min_time_step)
    throw SceneError(source, root.child_path("dfsph") + "/max_time_step",
                     "must be 0 or at least min_time_step");
}

void read_render(ObjectReader& root, RenderHints& render, std::string_view source) {
  const json* value = root.find("render");
  if (value == nullptr) return;
  ObjectReader r(*value, source, root.child_path("render"));
  r.non_negative("particle_radius", render.particle_radius);
  r.choice("field_function", render.field_function,
           {{"compact", wire::FieldFunction::Compact},
            {"inverse_square", wire::FieldFunction::InverseSquare},
            {"inverse_linear", wire::FieldFunction::InverseLinear}});
  r.positive("iso_level", render.iso_level);
  r.positive("field_radius_scale", render.field_radius_scale);
  r.finish();
}

std::string point_text(const Vec3f& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", static_cast<double>(p.x), static_cast<double>(p.y),
                static_cast<double>(p.z));
  return text;
}

void read_obstacles(ObjectReader& root, Scene& scene, std::string_view source, std::string_view base_directory) {
  read_array<Obstacle>(root, "obstacles", scene.obstacles, source, [&](ObjectReader& r) {
    Obstacle o;
    r.required("mesh");
    r.string("mesh", o.mesh);
    if (const json* scale = r.find("scale"); scale != nullptr && scale->is_number()) {
      float uniform = 1.0f;
      r.number("scale", uniform, [](double v) { return v != 0 ? "" : "must not be 0"; });
      o.placement.scale = {uniform, uniform, uniform};
    } else {
      r.vec3("scale", o.placement.scale);
      if (o.placement.scale.x == 0 || o.placement.scale.y == 0 || o.placement.scale.z == 0)
        r.fail("scale", "must not be 0 in any component");
    }
    r.vec3("rotation", o.placement.rotation_degrees);
    r.vec3("translation", o.placement.translation);
    mesh::TriangleMesh triangles;
    try {
      if (const auto* builtin = mesh::builtin_mesh(o.mesh)) {
        triangles = *builtin;
      } else {
        std::filesystem::path path(o.mesh);
        if (path.is_relative() && !base_directory.empty()) path = std::filesystem::path(base_directory) / path;
        triangles = mesh::load_mesh_file(path.string());
        mesh::require_closed(triangles, path.string());
      }
    } catch (const mesh::MeshError& e) {
      std::string names;
      for (const auto& n : mesh::builtin_mesh_names()) names += (names.empty() ? "" : ", ") + n;
      r.fail("mesh", std::string(e.what()) + " (built-in meshes: " + names + ")");
    }
    o.triangles = mesh::placed(triangles, o.placement);
    const Box3f b = o.triangles.bounds();
    if (!inside(scene.domain, b.min) || !inside(scene.domain, b.max))
      r.fail("", "the placed mesh (from " + point_text(b.min) + " to " + point_text(b.max) + ") leaves the domain");
    // The solver samples the surface at the fluid's spacing (100 candidates a sample): bound it.
    const double samples = o.triangles.area() / (static_cast<double>(scene.particle_spacing) * scene.particle_spacing);
    if (samples > static_cast<double>(kMaxObstacleSamples))
      r.fail("", "the placed mesh's surface (" + std::to_string(o.triangles.area()) + " m^2) would take about " +
                     std::to_string(static_cast<long long>(samples)) + " boundary particles at particle_spacing " +
                     std::to_string(scene.particle_spacing) + ", more than " + std::to_string(kMaxObstacleSamples) +
                     ": scale it down or use a coarser spacing");
    return o;
  });
}

void read_material(ObjectReader& root, Scene& scene, std::string_view source) {
  const json* value = root.find("material");
  if (value == nullptr) return;
  ObjectReader r(*value, source, root.child_path("material"));
  FluidLookData look;
  r.string("name", look.name);
  r.vec3("colour", look.colour);
  for (const float c : {look.colour.x, look.colour.y, look.colour.z})
    if (c < 0 || c > 1) r.fail("colour", "must have every component in [0, 1] (linear RGB)");
  r.unit_interval("reflectivity", look.reflectivity);
  r.number("absorption", look.absorption,
           [](double v) { return v >= 0 && v <= 1e6 ? "" : "must be in [0, 1e6] per metre"; });
  r.finish();
  scene.material = look;
}

/// Lattice points of a block: min + (i + 1/2) dx while inside, so the block's extent is exact
/// when it is a multiple of the spacing.
void fill_block(const FluidBlock& block, float spacing, InitialParticles& out,
                std::size_t limit, std::string_view name, std::size_t index) {
  const auto cells = [&](float lo, float hi) {
    return static_cast<std::size_t>(std::max(1.0, std::floor((hi - lo) / spacing + 1e-4)));
  };
  const std::size_t nx = cells(block.box.min.x, block.box.max.x);
  const std::size_t ny = cells(block.box.min.y, block.box.max.y);
  const std::size_t nz = cells(block.box.min.z, block.box.max.z);
  if (nx * ny * nz > limit - std::min(limit, out.positions.size()))
    throw SceneError(name, "/fluid/blocks/" + std::to_string(index),
                     "makes more than max_particles = " + std::to_string(limit) + " particles");
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        out.positions.push_back({block.box.min.x + (static_cast<float>(i) + 0.5f) * spacing,
                                 block.box.min.y + (static_cast<float>(j) + 0.5f) * spacing,
                                 block.box.min.z + (static_cast<float>(k) + 0.5f) * spacing});
        out.velocities.push_back(block.velocity);
      }
}

void fill_sphere(const FluidSphere& sphere, float spacing, InitialParticles& out,
                 std::size_t limit, std::string_view name, std::size_t index) {
  const int n = static_cast<int>(std::floor(sphere.radius / spacing));
  const float r2 = sphere.radius * sphere.radius;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const float dx = static_cast<float>(i) * spacing;
        const float dy = static_cast<float>(j) * spacing;
        const float dz = static_cast<float>(k) * spacing;
        if (dx * dx + dy * dy + dz * dz > r2) continue;
        if (out.positions.size() >= limit)
          throw SceneError(name, "/fluid/spheres/" + std::to_string(index),
                           "makes more than max_particles = " + std::to_string(limit) + " particles");
        out.positions.push_back({sphere.centre.x + dx, sphere.centre.y + dy, sphere.centre.z + dz});
        out.velocities.push_back(sphere.velocity);
      }
}

}  // namespace

SceneError::SceneError(std::string_view source, std::string_view json_path,
                       std::string_view problem)
    : std::runtime_error(std::string(source) + ": " +
                         (json_path.empty() ? std::string("/") : std::string(json_path)) + ": " +
                         std::string(problem)) {}

namespace {
/// `carve`: leave out the fluid inside obstacles (not needed when only counting: the particle
/// limit is checked on the blocks before any is left out).
InitialParticles generate_particles_from(const Scene& scene, std::string_view name, bool carve = true);
}  // namespace

Scene parse_scene(std::string_view json_text, std::string_view source_name, std::string_view base_directory) {
  json document;
  // The keys open where the parser is (keys[d - 1]: the key read at depth d), so that an error
  // the parser raises inside a value (a number too large for a double) names its field.
  std::vector<std::string> keys;
  const json::parser_callback_t track = [&keys](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && depth > 0) {
      keys.resize(static_cast<std::size_t>(depth));
      keys.back() = parsed.get<std::string>();
    } else if (event == json::parse_event_t::object_end) {
      keys.resize(std::min(keys.size(), static_cast<std::size_t>(std::max(depth, 0))));
    }
    return true;
  };
  const auto field = [&keys] {
    std::string path;
    for (const auto& k : keys) path += "/" + k;  // a JSON pointer, as SceneError's other paths
    return path;
  };
  try {
    document = json::parse(json_text.begin(), json_text.end(), track);
  } catch (const json::parse_error& e) {
    throw SceneError(source_name, field(), std::string("is not valid JSON: ") + e.what());
  } catch (const json::out_of_range& e) {
    // nlohmann's "number overflow parsing '1e999'": a number no double holds.
    throw SceneError(source_name, field(), std::string("holds a number out of range: ") + e.what());
  }
  Scene scene;
  ObjectReader root(document, source_name, "");
  root.string("name", scene.name);
  root.required("domain");
  read_box(root, "domain", scene.domain, source_name);
  root.positive("particle_spacing", scene.particle_spacing);
  root.number("support_factor", scene.support_factor,
              [](double v) { return v >= 1 && v <= 4 ? "" : "must be in [1, 4]"; });
  root.count("max_particles", scene.max_particles);
  root.number("frame_rate", scene.frame_rate,
              [](double v) { return v > 0 && v <= 10000 ? "" : "must be in (0, 10000]"; });
  read_fluid(root, scene, source_name);
  read_physics(root, scene.physics, source_name);
  read_boundary(root, scene.boundary, source_name);
  read_obstacles(root, scene, source_name, base_directory);
  root.choice("solver", scene.solver, {{"wcsph", SolverKind::Wcsph}, {"dfsph", SolverKind::Dfsph}});
  read_time_stepping(root, scene.time_stepping, source_name);
  read_dfsph(root, scene.dfsph, source_name);
  read_render(root, scene.render, source_name);
  read_material(root, scene, source_name);
  root.finish();
  if (scene.physics.implicit_viscosity && scene.solver != SolverKind::Dfsph)
    throw SceneError(source_name, "/physics/viscosity_solver",
                     "the implicit viscosity is solved between DFSPH's force and pressure stages: it needs "
                     "\"solver\": \"dfsph\" (WCSPH integrates its viscosity explicitly; use \"explicit\")");
  if (scene.physics.adhesion > 0 && scene.boundary.model != BoundaryModel::BoundaryParticles)
    throw SceneError(source_name, "/physics/adhesion",
                     "adhesion pulls fluid towards boundary particles: it needs \"boundary\": {\"model\": "
                     "\"boundary_particles\"}");
  if (!scene.obstacles.empty() && scene.boundary.model != BoundaryModel::BoundaryParticles)
    throw SceneError(source_name, "/obstacles",
                     "obstacles are sampled into boundary particles: they need \"boundary\": {\"model\": "
                     "\"boundary_particles\"}");

  // The neighbour grid covers the domain with cells of one support radius: keep it bounded.
  const double h = scene.support_radius();
  const double cells = std::ceil((scene.domain.max.x - scene.domain.min.x) / h + 3) *
                       std::ceil((scene.domain.max.y - scene.domain.min.y) / h + 3) *
                       std::ceil((scene.domain.max.z - scene.domain.min.z) / h + 3);
  if (cells > 64.0 * 1024 * 1024)
    throw SceneError(source_name, "/particle_spacing",
                     "too small for the domain: the neighbour grid would have " +
                         std::to_string(static_cast<long long>(cells)) + " cells (limit 2^26)");
  if (scene.name.empty()) scene.name = std::string(source_name);
  // Counting here rejects scenes with too many particles at load time, naming the block.
  (void)generate_particles_from(scene, source_name, false);
  return scene;
}

Scene load_scene(const std::string& file_or_builtin_name) {
  for (const auto& builtin : builtin_scenes()) {
    if (file_or_builtin_name == builtin.name) {
      const std::string_view text(reinterpret_cast<const char*>(builtin.bytes), builtin.size);
      return parse_scene(text, std::string("built-in scene ") + builtin.name);
    }
  }
  std::ifstream file(file_or_builtin_name, std::ios::binary);
  if (!file) {
    std::string names;
    for (const auto& n : builtin_scene_names()) names += (names.empty() ? "" : ", ") + n;
    throw SceneError(file_or_builtin_name, "",
                     "cannot open the file (and it is not a built-in scene: " + names + ")");
  }
  std::ostringstream text;
  text << file.rdbuf();
  return parse_scene(text.str(), file_or_builtin_name,
                     std::filesystem::path(file_or_builtin_name).parent_path().string());
}

std::vector<std::string> builtin_scene_names() {
  std::vector<std::string> names;
  for (const auto& builtin : builtin_scenes()) names.emplace_back(builtin.name);
  return names;
}

InitialParticles generate_particles(const Scene& scene) {
  return generate_particles_from(scene, scene.name);
}

namespace {
InitialParticles generate_particles_from(const Scene& scene, std::string_view name, bool carve) {
  InitialParticles out;
  for (std::size_t i = 0; i < scene.blocks.size(); ++i)
    fill_block(scene.blocks[i], scene.particle_spacing, out, scene.max_particles, name, i);
  for (std::size_t i = 0; i < scene.spheres.size(); ++i)
    fill_sphere(scene.spheres[i], scene.particle_spacing, out, scene.max_particles, name, i);
  if (scene.particles.size() > scene.max_particles - std::min(scene.max_particles, out.positions.size()))
    throw SceneError(name, "/fluid/particles",
                     "makes more than max_particles = " + std::to_string(scene.max_particles) +
                         " particles");
  for (const auto& p : scene.particles) {
    out.positions.push_back(p.position);
    out.velocities.push_back(p.velocity);
  }
  if (scene.obstacles.empty() || !carve) return out;
  // Fluid inside an obstacle is left out (explicit particles too: a particle inside a solid would
  // be pushed through its surface).
  std::vector<mesh::InsideTest> tests;
  for (const auto& o : scene.obstacles) tests.emplace_back(o.triangles);
  InitialParticles kept;
  for (std::size_t i = 0; i < out.positions.size(); ++i) {
    bool inside_obstacle = false;
    for (const auto& t : tests) inside_obstacle = inside_obstacle || t.contains(out.positions[i]);
    if (inside_obstacle) continue;
    kept.positions.push_back(out.positions[i]);
    kept.velocities.push_back(out.velocities[i]);
  }
  return kept;
}
}  // namespace

SceneInfoData scene_info(const Scene& scene, std::size_t particle_count) {
  SceneInfoData info;
  info.domain = scene.domain;
  info.particle_count = static_cast<std::uint32_t>(particle_count);
  info.particle_radius =
      scene.render.particle_radius > 0 ? scene.render.particle_radius : scene.particle_spacing;
  info.field_function = scene.render.field_function;
  info.iso_level = scene.render.iso_level;
  info.frame_rate = scene.frame_rate;
  info.scene_name = scene.name;
  info.field_radius_scale = scene.render.field_radius_scale;
  info.material = scene.material;
  for (const auto& o : scene.obstacles) {
    ObstacleMeshData mesh;
    for (const auto& v : o.triangles.vertices) mesh.positions.insert(mesh.positions.end(), {v.x, v.y, v.z});
    for (const auto& t : o.triangles.triangles) mesh.indices.insert(mesh.indices.end(), t.begin(), t.end());
    info.obstacles.push_back(std::move(mesh));
  }
  return info;
}

}  // namespace fluidcast::scene
