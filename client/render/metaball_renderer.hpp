#pragma once
/// Draws a frame's particles as a metaball surface. Two pipelines:
///  - accelerated (default): the field is evaluated once per lattice point over the particles'
///    bounding box (compact support) with its gradient into an RGBA32F 3D texture, and only the
///    active cells (sign change) are drawn, as GL_POINTS, through the marching-cubes geometry
///    shader (gradient normals), or meshed once per frame by a compute shader or on the CPU into a
///    vertex buffer (MarchingCubesStage below). The field pass runs on the CPU (OpenMP; surface::FieldLattice,
///    uploaded, cells listed on the CPU) or in compute shaders (ComputeField: bins from the CPU,
///    field, gradient and cell compaction on the GPU, drawn with glDrawArraysIndirect);
///  - seed (the report's single pass): one point per cell of the whole grid, the geometry shader
///    sums the field of every particle (from the metaball texture) at each of the 8 corners.
/// Both shade with Phong and draw the domain's box outline. Needs a current GL 4.5 context;
/// knows nothing of windows.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gl/gl_object.hpp"
#include "gl/program.hpp"
#include "protocol/messages.hpp"
#include "render/obstacle_meshes.hpp"
#include "render/camera.hpp"
#include "render/metaball_texture.hpp"
#include "surface/active_cells.hpp"
#include "surface/field_lattice.hpp"
#include "render/triangle_soup.hpp"

namespace fluidcast::render {

/// Which way the surface is built.
enum class Pipeline { accelerated, seed };

/// Parses "accelerated" or "seed"; false when unknown.
[[nodiscard]] bool parse_pipeline(const std::string& name, Pipeline& out);

/// Where the accelerated pipeline runs marching cubes:
///  - geometry: in the geometry shader, on every draw;
///  - compute: in a compute shader once per frame, into a vertex buffer that every draw reuses;
///  - cpu: on the CPU once per frame (surface::TriangleSoupBuilder: each crossed edge's vertex
///    computed once, OpenMP), written straight into a mapped vertex buffer.
/// All three give the same triangles in the same order. `automatic` takes the one measured
/// fastest on the renderer (docs/performance/render.md): cpu on llvmpipe and softpipe, where the
/// "GPU" is these same cores and the geometry stage runs on one thread, geometry elsewhere. The
/// compute and cpu stages need the CPU field pass (they place each cell's triangles with the CPU's
/// per-cell counts); with the compute field pass the geometry shader runs.
enum class MarchingCubesStage { automatic, geometry_shader, compute_shader, cpu };

/// Parses "auto", "geometry", "compute" or "cpu"; false when unknown.
[[nodiscard]] bool parse_marching_cubes_stage(const std::string& name, MarchingCubesStage& out);
/// The name parse_marching_cubes_stage accepts.
[[nodiscard]] const char* marching_cubes_stage_name(MarchingCubesStage stage);

/// Where the accelerated pipeline evaluates its field and lists its active cells.
enum class FieldPass { cpu, compute };

/// Whether the cpu stage leaves out the triangles the camera cannot see (surface::OcclusionCuller:
/// behind nearer ones at every pixel centre they cover), which the picture does not need. The
/// test costs about as much as drawing the triangles it drops when they are few and large, so
/// `automatic` culls only where the frame has at least kAutoCullTrianglesPerPixel triangles per
/// pixel of the viewport (measured crossover on llvmpipe: docs/performance/render.md). Never into
/// a multisampled framebuffer, whose samples are not the pixel centres.
enum class OcclusionCulling { automatic, on, off };
inline constexpr double kAutoCullTrianglesPerPixel = 0.25;

/// Parses "auto", "on" or "off"; false when unknown.
[[nodiscard]] bool parse_occlusion_culling(const std::string& name, OcclusionCulling& out);
/// The name parse_occlusion_culling accepts.
[[nodiscard]] const char* occlusion_culling_name(OcclusionCulling culling);

/// Parses "cpu" or "compute"; false when unknown.
[[nodiscard]] bool parse_field_pass(const std::string& name, FieldPass& out);
/// The name parse_field_pass accepts.
[[nodiscard]] const char* field_pass_name(FieldPass pass);

class ComputeField;

/// Surface material for Phong shading.
struct Material {
  glm::vec3 colour{0.16f, 0.46f, 0.86f};
  float ambient = 0.18f;
  float specular = 0.55f;
  float shininess = 48.0f;
  /// Schlick's R0: the share of a sky gradient reflected at normal incidence, rising to all of it
  /// at grazing angles (Fresnel); 0 reflects nothing.
  float reflectivity = 0.0f;
};

/// The material a scene's look asks for (colour and reflectivity; the rest as the defaults), or
/// the default water when it has none.
Material material_of(const std::optional<FluidLookData>& look);

/// What the user may change while running.
struct RenderSettings {
  Pipeline pipeline = Pipeline::accelerated;
  MarchingCubesStage marching_cubes = MarchingCubesStage::automatic;
  /// The accelerated pipeline's field pass (the faster one on llvmpipe: docs/performance/render.md).
  FieldPass field_pass = FieldPass::cpu;
  /// Cells along the domain's longest side.
  int grid = 80;
  float iso_level = 0.25f;
  surface::FieldFunction field;
  bool wireframe = false;
  bool draw_box = true;
  /// Skips rasterisation (benchmarks: the marching-cubes cost alone).
  bool rasterizer_discard = false;
  /// The cpu stage's occlusion culling (see OcclusionCulling).
  OcclusionCulling occlusion_culling = OcclusionCulling::automatic;
  Material material;
  glm::vec3 background{0.07f, 0.08f, 0.10f};
};

/// Per-frame figures (milliseconds of wall time on the calling thread; draw includes glFinish).
struct FrameStats {
  std::uint64_t sequence = 0;
  std::size_t particles = 0;
  std::size_t active_cells = 0;
  std::size_t triangles = 0;
  /// Triangles sent to the rasteriser by the last draw: the cpu stage's front-facing, visible
  /// ones; the other stages' every triangle (the GL culls their back faces itself).
  std::size_t drawn_triangles = 0;
  /// Whether the cpu stage's last write culled by occlusion.
  bool occlusion_culled = false;
  double upload_ms = 0;
  double field_ms = 0;
  double cells_ms = 0;
  /// The compute or cpu stage's marching cubes (for compute: dispatch to finish); 0 with the
  /// geometry stage, whose marching cubes runs inside the draw.
  double marching_cubes_ms = 0;
  double draw_ms = 0;
};

/// The metaball renderer (see the file comment).
class MetaballRenderer {
 public:
  /// Builds the shader programs; nullptr with `error` (file name and driver log) on failure.
  [[nodiscard]] static std::unique_ptr<MetaballRenderer> create(std::string& error);
  ~MetaballRenderer();
  MetaballRenderer(const MetaballRenderer&) = delete;
  MetaballRenderer& operator=(const MetaballRenderer&) = delete;

  /// Takes the domain, field function and iso level of a scene (the settings keep them).
  void set_scene(const SceneInfoData& scene);
  [[nodiscard]] RenderSettings& settings() { return settings_; }
  /// The lattice's spacing for the scene's domain at the grid setting: its longest side over
  /// the grid (both pipelines).
  [[nodiscard]] float grid_spacing() const;
  [[nodiscard]] const SceneInfoData& scene() const { return scene_; }

  /// Uploads a frame and (accelerated) evaluates its field and active cells.
  void update(const wire::Frame& frame);
  /// Recomputes the field and cells of the last frame (after a settings change).
  void refresh();
  /// Makes what a draw for this view needs (the cpu stage's mesh for the camera); draw() does it
  /// when not done. Separate so that benchmarks can time it apart from the GL's work. Call it with
  /// the framebuffer to be drawn into bound.
  void prepare_view(const OrbitCamera& camera, int width, int height);
  /// Clears the bound framebuffer and draws the surface and box for `camera`.
  void draw(const OrbitCamera& camera, int width, int height);
  /// The triangles of the current frame as the GPU made them (the geometry shader's through
  /// transform feedback, or the compute stage's vertex buffer), three vertices (position,
  /// normal) per triangle.
  using CapturedVertex = surface::EdgeVertex;
  [[nodiscard]] std::vector<CapturedVertex> capture_triangles();

  [[nodiscard]] const FrameStats& stats() const { return stats_; }
  /// The marching-cubes stage the settings resolve to on this renderer.
  [[nodiscard]] MarchingCubesStage marching_cubes_stage() const;
  /// The CPU field pass's lattice of the current frame (empty after the compute pass).
  [[nodiscard]] const surface::FieldLattice& lattice() const { return lattice_; }
  /// Where the current frame's field lattice lies (either field pass).
  [[nodiscard]] const surface::LatticeGeometry& field_geometry() const { return field_geometry_; }
  /// The field texture's texels of the current lattice (value, gradient; x fastest), read back.
  [[nodiscard]] std::vector<float> read_field_texels();
  /// The active cells' linear indices of the current frame (read back after the compute pass).
  [[nodiscard]] std::vector<std::uint32_t> read_active_cells() const;
  /// The last frame's particles as metaballs (dequantised when q16).
  [[nodiscard]] const std::vector<surface::Metaball>& metaballs() const { return metaballs_; }

 private:
  MetaballRenderer(gl::Program accelerated, gl::Program seed, gl::Program box, gl::Program marching_cubes,
                   gl::Program mesh, bool software_renderer, std::unique_ptr<ComputeField> compute);
  void compute_field();
  void compute_field_on_gpu();
  void upload_field();
  void ensure_field_texture();
  void run_marching_cubes();
  void run_cpu_marching_cubes();
  // What the cpu stage culls for: a camera and viewport.
  struct CullView {
    glm::vec3 eye;
    glm::mat4 view_projection;
    int width;
    int height;
    bool operator==(const CullView&) const = default;
  };
  // Writes the cpu stage's mesh into mesh_buffer_: the triangles facing the view's eye (and, with
  // occlusion culling, in cells it can see), or all of them.
  void write_cpu_mesh(const std::optional<CullView>& view);
  void reserve_mesh(std::size_t vertices, bool mapped);
  // Makes what the draw of the current settings reads: the mesh buffer or the field texture.
  void prepare_surface();
  // The compute or cpu stage: the draw reads a vertex buffer made once per frame.
  [[nodiscard]] bool uses_mesh_buffer() const;
  void bind_common(const gl::Program& program, const glm::mat4& view_projection);
  void draw_surface_geometry();
  [[nodiscard]] std::array<int, 3> seed_cells() const;

  gl::Program accelerated_program_;
  gl::Program seed_program_;
  gl::Program box_program_;
  gl::Program marching_cubes_program_;
  gl::Program mesh_program_;
  bool software_renderer_ = false;
  gl::Buffer first_vertex_buffer_;
  gl::Buffer mesh_buffer_;
  std::size_t mesh_capacity_ = 0;  // vertices
  std::size_t mesh_vertices_ = 0;
  void* mesh_mapping_ = nullptr;  // mesh_buffer_ stays mapped (persistent) for the cpu stage
  gl::Sync mesh_in_use_;          // after the last draw that read mesh_buffer_
  // What mesh_buffer_ holds: the compute stage's mesh of this frame, or the cpu stage's (soup_,
  // prepared once per frame) written for written_eye_ (culled) or for none (every triangle).
  bool mesh_current_ = false;
  bool soup_current_ = false;
  bool soup_written_ = false;
  std::optional<CullView> written_view_;
  bool written_occlusion_ = false;
  surface::OcclusionCuller occlusion_;  // begun per view
  double soup_prepare_ms_ = 0;
  std::vector<surface::TriangleSoupBuilder::Range> mesh_ranges_;  // the vertices to draw
  // Triangles per draw call of a mesh buffer (docs/performance/render.md).
  static constexpr std::size_t kDrawPieceTriangles = 8192;
  // The field texture and cell buffer hold the current lattice (the cpu stage needs neither).
  bool field_texture_current_ = false;
  gl::VertexArray mesh_vao_;
  gl::Texture table_texture_{GL_TEXTURE_2D};
  gl::Texture field_texture_{GL_TEXTURE_3D};
  std::array<int, 3> field_capacity_{0, 0, 0};
  gl::Buffer cell_buffer_;
  gl::VertexArray cell_vao_;
  gl::VertexArray empty_vao_;
  gl::Buffer feedback_buffer_;
  // A complete 1x1 framebuffer so capture works whatever is bound (surfaceless has none).
  gl::Framebuffer capture_framebuffer_;
  gl::Renderbuffer capture_colour_;
  gl::PrimitivesQuery primitives_query_;
  MetaballTexture metaball_texture_;
  std::unique_ptr<ComputeField> compute_field_;

  RenderSettings settings_;
  SceneInfoData scene_;
  std::unique_ptr<ObstacleMeshes> obstacles_;
  std::vector<wire::Particle> particles_;
  std::vector<surface::Metaball> metaballs_;
  surface::FieldLattice lattice_;
  surface::LatticeGeometry field_geometry_;
  // The pass that made the current field (settings may change before the next refresh).
  FieldPass field_pass_in_use_ = FieldPass::cpu;
  bool warned_compute_limits_ = false;
  surface::ActiveCellFinder cell_finder_;  // the active cells of lattice_ and their cases
  std::vector<float> field_texels_;
  std::vector<std::uint32_t> first_vertices_;
  surface::TriangleSoupBuilder soup_;
  FrameStats stats_;
  bool has_frame_ = false;
};

}  // namespace fluidcast::render
