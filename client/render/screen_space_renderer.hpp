#pragma once
/// Screen-space fluid rendering (van der Laan, Green & Sainz 2009, "Screen space fluid rendering
/// with curvature flow"; Truong & Yuksel 2018, "A narrow-range filter for screen-space fluid
/// rendering"): no grid and no mesh, so its cost follows the pixels and the particle count, not
/// a bounding box. Per frame:
///  1. particles: every particle a point sprite whose fragments intersect their pixel's ray with
///     the particle's sphere exactly, into two R32F targets: the nearest eye-space depth (depth
///     tested) and the thickness (added up), each chord scaled so that a particle stands for its
///     own volume (a slab of depth D gives D). On llvmpipe the CPU's threads splat them instead
///     (ParticlePass), the same rays and spheres;
///  2. smoothing of the depth, separable (x then y), narrow-range or bilateral, about one particle
///     radius wide at each pixel's depth; after the CPU particle pass the CPU's threads run the
///     same filter (smooth_on_cpu) and upload the result, where llvmpipe's full-screen passes cost
///     about 2 ms each;
///  3. composite into the caller's framebuffer: normals from the smoothed depth's differences,
///     Phong with the metaball pipeline's light and material, Beer-Lambert absorption of the
///     background by the thickness, and the depth buffer written so that the box outline drawn
///     after it is hidden behind the fluid.
/// Spheres are drawn at the radius of a lone metaball's surface for the scene's field function
/// and iso level, so both renderers show an isolated drop at the same size.
/// Needs a current GL 4.5 context; knows nothing of windows.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gl/gl_object.hpp"
#include "gl/program.hpp"
#include "protocol/messages.hpp"
#include "render/obstacle_meshes.hpp"
#include "render/camera.hpp"
#include "render/metaball_renderer.hpp"
#include "render/metaball_texture.hpp"

namespace fluidcast::render {

/// The depth filter of the screen-space renderer.
enum class DepthFilter { narrow_range, bilateral, none };
/// Parses "narrow-range", "bilateral" or "none"; false when unknown.
[[nodiscard]] bool parse_depth_filter(const std::string& name, DepthFilter& out);
[[nodiscard]] const char* depth_filter_name(DepthFilter filter);

/// Where the particle pass (depth and thickness) runs: as point sprites on the GL, or splatted
/// by the CPU's threads and uploaded. `automatic` takes the cpu on llvmpipe and softpipe, whose
/// point sprites cost about 2.7 us each in their single-threaded vertex and setup stages
/// (docs/rendering.md), the GL elsewhere. Both give the same depth and thickness.
enum class ParticlePass { automatic, gl, cpu };

struct ScreenSpaceSettings {
  ParticlePass particle_pass = ParticlePass::automatic;
  DepthFilter filter = DepthFilter::narrow_range;
  /// After the CPU particle pass the smoothing runs on the CPU's threads too (the same filter as
  /// the shader's), unless this is set: then the shader smooths the uploaded depth (tests compare).
  bool smooth_on_gl = false;
  /// Smoothing passes (each an x and a y pass) and their standard deviation in drawn particle
  /// radii. Measured on exact shapes (tests/render/test_screen_space.cpp): a plane of particles
  /// needs about 0.28 radii in all (its normals within 10 degrees), a lone sphere keeps its normals
  /// within 10 degrees only below about 0.3; two passes of 0.2 meet both (8.7 and 5.7 degrees).
  int iterations = 2;
  float sigma_radii = 0.2f;
  /// Widest smoothing half-width, pixels (bounds the cost of close-ups).
  int max_half_width = 12;
  /// Opacity per metre of fluid along the ray (Beer-Lambert): at the default, one particle
  /// spacing of 0.02 m of water lets 37 % of the background through.
  float absorption = 50.0f;
  /// Drawn radius over the lone-ball surface radius (1: as the metaballs show a lone drop).
  float radius_scale = 1.0f;
  bool draw_box = true;
  /// glFinish after each pass, so that stats() times them apart (benchmarks).
  bool timed_passes = false;
  Material material;
  glm::vec3 background{0.07f, 0.08f, 0.10f};
};

/// Per-frame figures, milliseconds of wall time (each pass ends with glFinish only when
/// `timed_passes` is set; draw_ms always covers the whole draw).
struct ScreenSpaceStats {
  std::uint64_t sequence = 0;
  std::size_t particles = 0;
  double upload_ms = 0;
  /// The passes, when timed (ScreenSpaceSettings::timed_passes).
  double particles_ms = 0, smooth_ms = 0, composite_ms = 0;
  double draw_ms = 0;
};

class ScreenSpaceRenderer {
 public:
  /// Builds the programs; nullptr with `error` (file name and driver log) on failure.
  [[nodiscard]] static std::unique_ptr<ScreenSpaceRenderer> create(std::string& error);
  ~ScreenSpaceRenderer();
  ScreenSpaceRenderer(const ScreenSpaceRenderer&) = delete;
  ScreenSpaceRenderer& operator=(const ScreenSpaceRenderer&) = delete;

  /// Takes the domain, field function and iso level of a scene (for the drawn radius).
  void set_scene(const SceneInfoData& scene);
  [[nodiscard]] ScreenSpaceSettings& settings() { return settings_; }
  /// Uploads a frame's particles.
  void update(const wire::Frame& frame);
  /// Clears the bound framebuffer and draws the fluid and the box for `camera`.
  void draw(const OrbitCamera& camera, int width, int height);

  /// After draw(): per pixel (bottom row first), the eye-space depth (distance along the view
  /// direction, 0 where no fluid) before and after smoothing, and the thickness (metres).
  [[nodiscard]] std::vector<float> read_raw_depth() const;
  [[nodiscard]] std::vector<float> read_smoothed_depth() const;
  [[nodiscard]] std::vector<float> read_thickness() const;
  /// After draw(): the eye-space unit normals the shading used (x, y, z per pixel, bottom row
  /// first; 0 where no fluid).
  [[nodiscard]] std::vector<float> read_normals();
  /// The radius the spheres are drawn at for a particle of radius `r`.
  [[nodiscard]] float drawn_radius(float r) const;
  [[nodiscard]] const ScreenSpaceStats& stats() const { return stats_; }
  /// The particle pass the settings resolve to on this renderer.
  [[nodiscard]] ParticlePass particle_pass() const;

 private:
  struct Programs;
  ScreenSpaceRenderer(std::unique_ptr<Programs> programs, bool software_renderer);
  /// The particle pass on the CPU: depth (nearest, kNoFluid where none) and thickness per pixel,
  /// uploaded into raw_depth_ and thickness_.
  void splat_on_cpu(const glm::mat4& view, const glm::mat4& projection, int width, int height, float drawn, float r);
  /// screen_space_smooth.frag's passes on the CPU's threads, from the CPU pass's raw depth, inside
  /// the scissor; uploads the result into smoothed_ (where llvmpipe spends about 2 ms on each
  /// full-screen pass, these take a fraction of it). Returns the index of the texture it filled.
  int smooth_on_cpu(float world_radius, float pixels_per_metre_at_unit_depth, int width, int height);
  void ensure_targets(int width, int height);
  void run_passes(const OrbitCamera& camera, int width, int height);
  /// Raw depth to kNoFluid, thickness to 0 (the GL particle pass, or no fluid).
  void clear_particle_targets();
  /// A particle's volume (its radius cubed: the spacing) over its drawn sphere's.
  [[nodiscard]] static float volume_ratio(float drawn, float r);
  /// The raw depth where no sphere was drawn (as screen_space_ray.glsl).
  static constexpr float kNoFluid = 1e30f;
  /// The pixels the fluid can cover (x, y, width, height), with a margin; the whole viewport when
  /// the box reaches behind the camera.
  [[nodiscard]] std::array<int, 4> screen_bounds(const glm::mat4& view_projection, int width, int height) const;
  void composite(const OrbitCamera& camera, int width, int height, bool normals);
  [[nodiscard]] std::vector<float> read(GLuint texture, int channels) const;

  std::unique_ptr<Programs> programs_;
  bool software_renderer_ = false;
  ScreenSpaceSettings settings_;
  /// The frame's particles (x, y, z, radius) for the CPU pass, and its buffers.
  std::vector<glm::vec4> centres_;
  std::vector<float> cpu_depth_, cpu_thickness_;
  /// The CPU smoothing's ping-pong buffers (0 where no fluid, as the GL targets).
  std::vector<float> cpu_smoothed_[2];
  /// A particle on screen for the CPU pass: its eye-space centre, |c|^2 - r^2 and the pixels of
  /// its sprite (empty when y0 > y1).
  struct Splat {
    glm::vec3 centre;
    float cc;
    int x0, x1, y0, y1;
  };
  std::vector<Splat> splats_;
  /// The splats by band of rows: band b's are band_members_[band_start_[b] .. band_start_[b + 1]),
  /// in particle order; band_counts_ is the counting sort's scratch (chunks x bands).
  std::vector<std::uint32_t> band_start_, band_members_, band_counts_;
  /// Each pixel's eye-space ray for the CPU pass, for rays_for_.
  std::vector<float> rays_[3];  // x, y, z apart (the splat's rows vectorise)
  glm::mat4 rays_for_{0};
  int rays_width_ = 0, rays_height_ = 0;
  SceneInfoData scene_;
  std::unique_ptr<ObstacleMeshes> obstacles_;
  surface::FieldFunction field_;
  float iso_level_ = 0.25f;
  MetaballTexture particles_;
  ScreenSpaceStats stats_;
  bool has_frame_ = false;
  /// The frame's particle centres' bounding box and largest radius (world): the full-screen
  /// passes run only inside its projection.
  glm::vec3 bounds_min_{0}, bounds_max_{0};
  float max_radius_ = 0;
  OrbitCamera last_camera_;

  int width_ = 0, height_ = 0;
  gl::Framebuffer particle_fbo_, smooth_fbo_[2], normal_fbo_;
  gl::Texture raw_depth_{GL_TEXTURE_2D}, depth_buffer_{GL_TEXTURE_2D}, thickness_{GL_TEXTURE_2D};
  gl::Texture smoothed_[2]{gl::Texture{GL_TEXTURE_2D}, gl::Texture{GL_TEXTURE_2D}};
  gl::Texture normals_{GL_TEXTURE_2D};
  gl::Renderbuffer normal_depth_;
  /// This frame's screen_bounds (x, y, width, height).
  std::array<int, 4> scissor_{0, 0, 0, 0};
  /// Which of smoothed_ holds the final depth (or -1: raw_depth_, no smoothing).
  int smoothed_index_ = -1;
  gl::VertexArray empty_vao_;
};

}  // namespace fluidcast::render
