#pragma once
/// A simulation scene as plain structs: what the JSON scene files (docs/scenes.md) describe. The
/// server's solver is built from one, and the scene info sent to viewers is derived from it.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/triangle_mesh.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::scene {

/// An axis-aligned block of fluid filled on a cubic lattice at the scene's particle spacing.
struct FluidBlock {
  Box3f box;
  /// Initial velocity of every particle of the block, m/s.
  Vec3f velocity;
  friend bool operator==(const FluidBlock&, const FluidBlock&) = default;
};

/// A sphere of fluid filled on a cubic lattice centred on `centre`.
struct FluidSphere {
  Vec3f centre;
  float radius = 0.1f;
  Vec3f velocity;
  friend bool operator==(const FluidSphere&, const FluidSphere&) = default;
};

/// One particle placed by hand (tests and special set-ups).
struct ExplicitParticle {
  Vec3f position;
  Vec3f velocity;
  friend bool operator==(const ExplicitParticle&, const ExplicitParticle&) = default;
};

/// Pressure from density.
enum class EquationOfState {
  /// Tait: p = B ((rho/rho0)^gamma - 1), B = rho0 c^2 / gamma (Becker & Teschner 2007).
  Tait,
  /// Ideal gas: p = K (rho - rho0), K = c^2 unless the scene gives a stiffness.
  IdealGas,
};

/// How the domain walls act on the fluid.
enum class BoundaryModel {
  /// Particles leaving the box are put back on the wall; the normal velocity is reflected and
  /// scaled by the restitution, the tangential one by (1 - friction).
  BouncingBox,
  /// Walls sampled with static boundary particles after Akinci et al. 2012 (plus the bouncing box
  /// as a last guard).
  BoundaryParticles,
};

/// The fluid's material and the body force.
/// DFSPH's artificial viscosity alpha when a scene sets none: 0.01, the value DualSPHysics
/// recommends for near-irrotational free-surface flows (its case definitions: "a value of 0.01 is
/// recommended for near irrotational flows"). An incompressible solver needs little: it has no
/// acoustic waves to damp.
inline constexpr float kDfsphArtificialViscosity = 0.01f;
/// WCSPH's when a scene sets none: 0.08, the low end of the range Becker & Teschner 2007 give for
/// their weakly compressible free-surface SPH ("a viscous constant between 0.08 and 0.5"), the
/// model this project's WCSPH follows (Tait equation, c = 10 v_max).
inline constexpr float kWcsphArtificialViscosity = 0.08f;

struct Physics {
  float rest_density = 1000.0f;         ///< kg/m^3
  Vec3f gravity{0.0f, -9.81f, 0.0f};    ///< m/s^2
  EquationOfState equation_of_state = EquationOfState::Tait;
  float tait_exponent = 7.0f;
  /// Numerical speed of sound, m/s; 0 derives 10 x the expected maximum speed (sqrt(2 g H) or the
  /// largest initial speed).
  float speed_of_sound = 0.0f;
  /// Ideal-gas stiffness K in m^2/s^2; 0 uses c^2.
  float stiffness = 0.0f;
  /// Monaghan's artificial viscosity alpha (dimensionless), both solvers' one numerical
  /// dissipation: alpha c h on approaching pairs, c the speed of sound above. Unset (negative),
  /// each solver takes its own published value, the same in every scene
  /// (kDfsphArtificialViscosity, kWcsphArtificialViscosity); no shipped scene sets it. 0 switches
  /// the term off.
  float viscosity = -1.0f;
  /// XSPH velocity smoothing epsilon (Monaghan 1989); 0 switches it off.
  float xsph = 0.0f;
  /// The fluid's own kinematic viscosity nu, m^2/s (water at 20 C: 1.0e-6), in Morris et al.
  /// 1997's form in both solvers (DFSPH may solve it implicitly); 0 switches it off.
  float kinematic_viscosity = 0.0f;
  /// DFSPH: integrate that viscosity implicitly (Weiler et al. 2018: a linear solve per step, no
  /// step limit from it) instead of explicitly (dt <= 0.125 h^2 / nu).
  bool implicit_viscosity = false;
  /// Surface tension gamma of Akinci, Akinci & Teschner 2013 (cohesion plus curvature, m^4/(kg s^2)),
  /// DFSPH only; 0 switches it off.
  float surface_tension = 0.0f;
  /// Their adhesion beta to boundary particles (walls and obstacles), DFSPH only; 0 switches it off.
  float adhesion = 0.0f;
  friend bool operator==(const Physics&, const Physics&) = default;
};

/// The wall model and its coefficients.
struct Boundary {
  BoundaryModel model = BoundaryModel::BouncingBox;
  float restitution = 0.0f;  ///< in [0, 1]
  float friction = 0.0f;     ///< in [0, 1]
  /// DFSPH with wall particles: the closest a fluid particle's centre may come to a wall's face,
  /// in particle spacings, in [0, 0.4]; 0 switches the clearance constraint off.
  float clearance = 0.1f;
  friend bool operator==(const Boundary&, const Boundary&) = default;
};

/// The adaptive time step: dt = min(cfl h / (c + v_max), force_factor sqrt(h / a_max), max_dt).
struct TimeStepping {
  float cfl_number = 0.4f;
  float force_factor = 0.25f;
  /// Largest substep, s; 0 means one output interval.
  float max_time_step = 0.0f;
  /// Safety clamp on particle speed, m/s; 0 means the speed of sound.
  float speed_limit = 0.0f;
  friend bool operator==(const TimeStepping&, const TimeStepping&) = default;
};

/// Which pressure solver steps the fluid.
enum class SolverKind {
  /// Weakly compressible SPH (Becker & Teschner 2007): explicit, the step set by a speed of sound.
  Wcsph,
  /// Divergence-free SPH (Bender & Koschier 2015/2017): implicit pressure, the step set by the
  /// flow speed (CFL on the particle diameter).
  Dfsph,
};

/// The settings of the DFSPH solver (`"dfsph"` object): its CFL step, error targets and
/// iteration limits.
struct DfsphSettings {
  /// dt = cfl_number x particle spacing / v_max, within [min_time_step, max_time_step].
  float cfl_number = 0.4f;
  /// Smallest substep, s (a frame then needs at most (1 / frame_rate) / min_time_step steps).
  float min_time_step = 1.0e-4f;
  /// Largest substep, s; 0 means one output interval.
  float max_time_step = 0.005f;
  /// Target of the constant-density solve: mean compression max(rho*/rho0 - 1, 0), percent.
  float max_density_error = 0.01f;
  /// Target of the divergence solve, percent: the mean compression the remaining divergence
  /// would cause over one step, dt max(D(rho/rho0)/Dt, 0) (SPlisHSPlasH's measure of its
  /// "maxErrorV"; 0.1 % per step).
  float max_divergence_error = 0.1f;
  /// Share of the over-pressure counted in the density solve's error, in [0, 1]: where the
  /// predicted density is below rho0 but the particle still carries pressure, that pressure is too
  /// high by up to the expansion (the complementarity residual min(rho0 - rho*, kappa dt^2 /
  /// alpha)). 0 counts compression alone (SPlisHSPlasH's criterion), under which a solve may stop
  /// with the fluid pushed apart; 1 asks for the whole complementarity residual.
  float over_pressure_weight = 0.0f;
  /// Iteration bounds of the density solve (the divergence solve runs at least one).
  std::size_t min_iterations = 2;
  std::size_t max_iterations = 100;
  /// Runs the divergence solve after every position update (off: constant density only).
  bool divergence_solve = true;
  /// Starts each solve from a part of the previous step's pressure (warm start).
  bool warm_start = true;
  /// Chebyshev acceleration of both solves' Jacobi iteration (Wang 2015): the estimated spectral
  /// radius rho of the iteration, in [0, 0.999); 0 is plain Jacobi. Acts from the 5th iteration
  /// of a solve on, so a solve that converges sooner is unchanged.
  float chebyshev_rho = 0.95f;
  /// Starts the density solve's pressure from hydrostatics, k = |g| d (d the depth below the top
  /// particle of the particle's contiguous column standing on the domain's floor; fluid not
  /// standing on it starts from zero), and the wall particles beside it from theirs, instead of
  /// from zero. A Jacobi solve passes pressure down about a layer an
  /// iteration: an 80-layer column's first solve from zero spent the 1,000-iteration limit and the
  /// column threw itself up.
  bool hydrostatic_start = true;
  /// Adds to the density solve's linear predictions, rho + dt D(rho)/Dt and the walls' clearance
  /// share, the compression they miss: the kernel sums at the predicted positions x + dt v less
  /// the linear prediction (where positive), for fluid and wall particles, measured after the
  /// warm start, every 10 iterations and once the solve has converged. Off: the linear
  /// prediction alone (Bender & Koschier 2017). On the dam break it lowers the compression the
  /// fluid is left with after each step from 0.013 % to 0.002 % for about 30 % more time per
  /// simulated second and holds every wall case, but the dam break's 40-layer column at rest
  /// blows up in its fourth frame under it, so no scene ships with it (docs/scenes.md).
  bool nonlinear_prediction = false;
  /// Shortens the step after one whose realized compression (the fluid's density from the kernel
  /// at the new positions) exceeded the solve's linear prediction of it by more than
  /// max_density_error: that remainder grows as dt^2, so the next step is at most dt max(0.2,
  /// 0.9 sqrt(target / remainder)), the usual step-size controller (Hairer, Norsett & Wanner,
  /// Solving ODEs I, II.4), never under half the CFL step; below the target the limit lifts by
  /// 1.5x a step. Needs boundary particles (off with the bouncing box). On in the dam break
  /// (docs/scenes.md).
  bool step_error_control = false;
  friend bool operator==(const DfsphSettings&, const DfsphSettings&) = default;
};

/// How viewers should draw the particles as metaballs.
struct RenderHints {
  /// Metaball radius, m; 0 means the particle spacing.
  float particle_radius = 0.0f;
  wire::FieldFunction field_function = wire::FieldFunction::Compact;
  float iso_level = 0.25f;
  float field_radius_scale = 1.41421356f;
  friend bool operator==(const RenderHints&, const RenderHints&) = default;
};

/// The most boundary particles one obstacle's surface may take (its area / spacing^2): the
/// sampler holds 100 candidates per sample while it works (16 bytes each).
inline constexpr std::size_t kMaxObstacleSamples = 400'000;

/// A static obstacle: a closed triangle mesh placed in the domain, sampled by the solver into
/// boundary particles on its surface. Fluid the scene's blocks and spheres would put inside it is
/// left out.
struct Obstacle {
  /// The mesh as the scene names it: a built-in mesh ("bunny") or an .obj / .ply file.
  std::string mesh;
  mesh::Placement placement;
  /// The mesh in the domain's coordinates, read, checked and placed when the scene loads.
  mesh::TriangleMesh triangles;
  friend bool operator==(const Obstacle&, const Obstacle&) = default;
};

/// Everything the solver and the viewers need to know about one simulation.
struct Scene {
  std::string name;
  Box3f domain;
  /// Lattice spacing of the fluid particles, m.
  float particle_spacing = 0.02f;
  /// Kernel support radius / particle spacing (2 gives about 30 neighbours).
  float support_factor = 2.0f;
  std::vector<FluidBlock> blocks;
  std::vector<FluidSphere> spheres;
  std::vector<ExplicitParticle> particles;
  std::vector<Obstacle> obstacles;
  Physics physics;
  Boundary boundary;
  SolverKind solver = SolverKind::Wcsph;
  /// WCSPH's time step (ignored by DFSPH).
  TimeStepping time_stepping;
  /// DFSPH's time step, error targets and iteration limits (ignored by WCSPH).
  DfsphSettings dfsph;
  /// Output frames per simulated second, Hz.
  float frame_rate = 60.0f;
  RenderHints render;
  /// The fluid's look for the viewers (`"material"`); absent: their default water.
  std::optional<FluidLookData> material;
  /// Largest fluid particle count the scene may create.
  std::size_t max_particles = 2'000'000;
  friend bool operator==(const Scene&, const Scene&) = default;

  /// Kernel support radius, m.
  [[nodiscard]] float support_radius() const { return support_factor * particle_spacing; }
};

/// A scene file or value that cannot be used; the message names the source and the JSON path.
class SceneError : public std::runtime_error {
 public:
  /// `source`: file or built-in name; `json_path`: JSON pointer ("/physics/rest_density").
  SceneError(std::string_view source, std::string_view json_path, std::string_view problem);
};

/// Parses a scene from JSON text; `source_name` is used in error messages, and an obstacle's
/// relative mesh path is read from `base_directory` (the scene file's folder). Throws SceneError.
Scene parse_scene(std::string_view json_text, std::string_view source_name, std::string_view base_directory = "");

/// Loads a scene from a file path, or a built-in scene by name ("dam_break"). Throws SceneError.
Scene load_scene(const std::string& file_or_builtin_name);

/// The names of the scenes compiled into the binary.
std::vector<std::string> builtin_scene_names();

/// The built-in default scene.
inline constexpr const char* kDefaultSceneName = "dam_break";

/// Fluid particle positions and velocities generated from blocks, spheres and explicit
/// particles, in that order (deterministic). Throws SceneError past `max_particles`.
struct InitialParticles {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> velocities;
};

/// Fills the scene's blocks and spheres on the lattice and appends its explicit particles.
InitialParticles generate_particles(const Scene& scene);

/// The scene info a server sends to viewers for this scene.
SceneInfoData scene_info(const Scene& scene, std::size_t particle_count);

}  // namespace fluidcast::scene
