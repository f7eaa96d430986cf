#include "render/metaball_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <string_view>

#include <glm/gtc/type_ptr.hpp>
#include <spdlog/spdlog.h>

#include "render/compute_field.hpp"
#include "surface/marching_cubes_table.hpp"
#include "render/render_util.hpp"

namespace fluidcast::embedded {
extern const unsigned char shader_field_functions[];
extern const unsigned char shader_marching_cubes[];
extern const unsigned char shader_marching_cubes_emit[];
extern const unsigned char shader_marching_cubes_comp[];
extern const unsigned char shader_surface_compute_vert[];
extern const unsigned char shader_surface_accelerated_vert[];
extern const unsigned char shader_surface_accelerated_geom[];
extern const unsigned char shader_surface_seed_vert[];
extern const unsigned char shader_surface_seed_geom[];
extern const unsigned char shader_surface_frag[];
extern const unsigned char shader_box_vert[];
extern const unsigned char shader_box_frag[];
}  // namespace fluidcast::embedded

namespace fluidcast::render {

namespace {

const std::string& version_header() {
  static const std::string header = "#version 450 core\n#define MAX_VERTICES " +
                                    std::to_string(3 * surface::kMaxTrianglesPerCube) + "\n";
  return header;
}


}  // namespace

bool parse_pipeline(const std::string& name, Pipeline& out) {
  if (name == "accelerated") {
    out = Pipeline::accelerated;
  } else if (name == "seed") {
    out = Pipeline::seed;
  } else {
    return false;
  }
  return true;
}

bool parse_marching_cubes_stage(const std::string& name, MarchingCubesStage& out) {
  return parse_by_name(name,
                       {MarchingCubesStage::automatic, MarchingCubesStage::geometry_shader, MarchingCubesStage::compute_shader,
                        MarchingCubesStage::cpu},
                       marching_cubes_stage_name, out);
}

const char* marching_cubes_stage_name(MarchingCubesStage stage) {
  switch (stage) {
    case MarchingCubesStage::geometry_shader: return "geometry";
    case MarchingCubesStage::compute_shader: return "compute";
    case MarchingCubesStage::cpu: return "cpu";
    default: return "auto";
  }
}

bool parse_field_pass(const std::string& name, FieldPass& out) {
  return parse_by_name(name, {FieldPass::cpu, FieldPass::compute}, field_pass_name, out);
}

const char* field_pass_name(FieldPass pass) { return pass == FieldPass::compute ? "compute" : "cpu"; }

bool parse_occlusion_culling(const std::string& name, OcclusionCulling& out) {
  return parse_by_name(name, {OcclusionCulling::automatic, OcclusionCulling::on, OcclusionCulling::off},
                       occlusion_culling_name, out);
}

const char* occlusion_culling_name(OcclusionCulling culling) {
  switch (culling) {
    case OcclusionCulling::on: return "on";
    case OcclusionCulling::off: return "off";
    default: return "auto";
  }
}

std::unique_ptr<MetaballRenderer> MetaballRenderer::create(std::string& error) {
  using gl::ShaderStage;
  const std::string_view header = version_header();
  const std::vector<const char*> varyings{"world_position", "world_normal"};
  auto accelerated = gl::Program::build(
      {ShaderStage{GL_VERTEX_SHADER, "surface_accelerated.vert", {header, shader_text(embedded::shader_surface_accelerated_vert)}},
       ShaderStage{GL_GEOMETRY_SHADER, "marching_cubes.glsl + marching_cubes_emit.glsl + surface_accelerated.geom",
                   {header, shader_text(embedded::shader_marching_cubes), shader_text(embedded::shader_marching_cubes_emit),
                    shader_text(embedded::shader_surface_accelerated_geom)}},
       ShaderStage{GL_FRAGMENT_SHADER, "surface.frag", {header, shader_text(embedded::shader_surface_frag)}}},
      varyings);
  if (!accelerated.program) {
    error = accelerated.error;
    return nullptr;
  }
  auto seed = gl::Program::build(
      {ShaderStage{GL_VERTEX_SHADER, "surface_seed.vert", {header, shader_text(embedded::shader_surface_seed_vert)}},
       ShaderStage{GL_GEOMETRY_SHADER, "field_functions.glsl + marching_cubes.glsl + marching_cubes_emit.glsl + surface_seed.geom",
                   {header, shader_text(embedded::shader_field_functions), shader_text(embedded::shader_marching_cubes),
                    shader_text(embedded::shader_marching_cubes_emit), shader_text(embedded::shader_surface_seed_geom)}},
       ShaderStage{GL_FRAGMENT_SHADER, "surface.frag", {header, shader_text(embedded::shader_surface_frag)}}},
      varyings);
  if (!seed.program) {
    error = seed.error;
    return nullptr;
  }
  auto box = gl::Program::build(
      {ShaderStage{GL_VERTEX_SHADER, "box.vert", {header, shader_text(embedded::shader_box_vert)}},
       ShaderStage{GL_FRAGMENT_SHADER, "box.frag", {header, shader_text(embedded::shader_box_frag)}}});
  if (!box.program) {
    error = box.error;
    return nullptr;
  }
  auto marching_cubes = gl::Program::build({ShaderStage{
      GL_COMPUTE_SHADER, "marching_cubes.glsl + marching_cubes.comp",
      {header, shader_text(embedded::shader_marching_cubes), shader_text(embedded::shader_marching_cubes_comp)}}});
  if (!marching_cubes.program) {
    error = marching_cubes.error;
    return nullptr;
  }
  auto mesh = gl::Program::build(
      {ShaderStage{GL_VERTEX_SHADER, "surface_compute.vert", {header, shader_text(embedded::shader_surface_compute_vert)}},
       ShaderStage{GL_FRAGMENT_SHADER, "surface.frag", {header, shader_text(embedded::shader_surface_frag)}}});
  if (!mesh.program) {
    error = mesh.error;
    return nullptr;
  }
  auto compute = ComputeField::create(header, error);
  if (!compute) return nullptr;
  const auto* renderer_name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string_view name = renderer_name != nullptr ? renderer_name : "";
  const bool software = name.find("llvmpipe") != std::string_view::npos || name.find("softpipe") != std::string_view::npos;
  auto obstacles = ObstacleMeshes::create(error);
  if (!obstacles) return nullptr;
  std::unique_ptr<MetaballRenderer> self(new MetaballRenderer(
      std::move(*accelerated.program), std::move(*seed.program), std::move(*box.program),
      std::move(*marching_cubes.program), std::move(*mesh.program), software, std::move(compute)));
  self->obstacles_ = std::move(obstacles);
  return self;
}

MetaballRenderer::MetaballRenderer(gl::Program accelerated, gl::Program seed, gl::Program box,
                                   gl::Program marching_cubes, gl::Program mesh, bool software_renderer,
                                   std::unique_ptr<ComputeField> compute)
    : accelerated_program_(std::move(accelerated)),
      seed_program_(std::move(seed)),
      box_program_(std::move(box)),
      marching_cubes_program_(std::move(marching_cubes)),
      mesh_program_(std::move(mesh)),
      software_renderer_(software_renderer),
      compute_field_(std::move(compute)) {
  const auto texels = surface::marching_cubes_table_texels();
  glTextureStorage2D(table_texture_.name(), 1, GL_RG32UI, 256, 1);
  glTextureSubImage2D(table_texture_.name(), 0, 0, 0, 256, 1, GL_RG_INTEGER, GL_UNSIGNED_INT, texels.data());
  for (GLuint t : {table_texture_.name()}) {
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  glVertexArrayVertexBuffer(cell_vao_.name(), 0, cell_buffer_.name(), 0, sizeof(std::uint32_t));
  glVertexArrayAttribIFormat(cell_vao_.name(), 0, 1, GL_UNSIGNED_INT, 0);
  glVertexArrayAttribBinding(cell_vao_.name(), 0, 0);
  glEnableVertexArrayAttrib(cell_vao_.name(), 0);
  for (GLuint attribute : {0u, 1u}) {
    glVertexArrayAttribFormat(mesh_vao_.name(), attribute, 3, GL_FLOAT, GL_FALSE, attribute * 3 * sizeof(float));
    glVertexArrayAttribBinding(mesh_vao_.name(), attribute, 0);
    glEnableVertexArrayAttrib(mesh_vao_.name(), attribute);
  }
  glNamedRenderbufferStorage(capture_colour_.name(), GL_RGBA8, 1, 1);
  glNamedFramebufferRenderbuffer(capture_framebuffer_.name(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, capture_colour_.name());
}

MetaballRenderer::~MetaballRenderer() = default;

Material material_of(const std::optional<FluidLookData>& look) {
  Material m;
  if (!look) return m;
  m.colour = {look->colour.x, look->colour.y, look->colour.z};
  m.reflectivity = look->reflectivity;
  return m;
}

void MetaballRenderer::set_scene(const SceneInfoData& scene) {
  scene_ = scene;
  obstacles_->set_scene(scene);
  settings_.material = material_of(scene.material);
  settings_.iso_level = scene.iso_level;
  settings_.field.kind = to_field_kind(scene.field_function);
  if (scene.field_radius_scale > 0) settings_.field.radius_scale = scene.field_radius_scale;
}

void MetaballRenderer::update(const wire::Frame& frame) {
  const auto start = std::chrono::steady_clock::now();
  stats_ = FrameStats{};
  stats_.sequence = frame.sequence();
  metaball_texture_.upload(frame);
  decode_particles(frame, particles_);
  metaballs_.resize(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    metaballs_[i] = {particles_[i].x(), particles_[i].y(), particles_[i].z(), particles_[i].radius()};
  }
  stats_.particles = particles_.size();
  stats_.upload_ms = ms_since(start);
  has_frame_ = true;
  refresh();
}

MarchingCubesStage MetaballRenderer::marching_cubes_stage() const {
  if (settings_.marching_cubes != MarchingCubesStage::automatic) return settings_.marching_cubes;
  return software_renderer_ ? MarchingCubesStage::cpu : MarchingCubesStage::geometry_shader;
}

bool MetaballRenderer::uses_mesh_buffer() const {
  // The compute and cpu stages place each cell's triangles with the CPU's per-cell counts, so they
  // need the CPU field pass; after the compute field pass the geometry shader draws the GPU's cell list.
  const MarchingCubesStage stage = marching_cubes_stage();
  return settings_.pipeline == Pipeline::accelerated && field_pass_in_use_ == FieldPass::cpu &&
         (stage == MarchingCubesStage::compute_shader || stage == MarchingCubesStage::cpu);
}

void MetaballRenderer::prepare_surface() {
  if (uses_mesh_buffer()) {  // each once per frame (or when the stage was switched since it came)
    if (marching_cubes_stage() == MarchingCubesStage::cpu) {
      if (!soup_current_) run_cpu_marching_cubes();
    } else if (!mesh_current_) {
      run_marching_cubes();
    }
  } else if (settings_.pipeline == Pipeline::accelerated && field_pass_in_use_ == FieldPass::cpu) {
    ensure_field_texture();
  }
}

void MetaballRenderer::refresh() {
  if (!has_frame_) return;
  mesh_current_ = false;
  soup_current_ = false;
  soup_written_ = false;
  stats_.marching_cubes_ms = 0;
  if (settings_.pipeline == Pipeline::accelerated && settings_.field_pass == FieldPass::compute) {
    compute_field_on_gpu();
  } else if (settings_.pipeline == Pipeline::accelerated) {
    compute_field();
    prepare_surface();
  } else {
    stats_.field_ms = 0;
    stats_.cells_ms = 0;
    stats_.active_cells = 0;
  }
}

void MetaballRenderer::reserve_mesh(std::size_t vertices, bool mapped) {
  if (vertices <= mesh_capacity_ && mapped == (mesh_mapping_ != nullptr)) return;
  mesh_in_use_.wait();
  mesh_capacity_ = std::max<std::size_t>(vertices + vertices / 4, 3 * 1024);
  mesh_buffer_ = gl::Buffer();  // deleting a buffer unmaps it
  mesh_mapping_ = nullptr;
  const auto bytes = static_cast<GLsizeiptr>(mesh_capacity_ * sizeof(CapturedVertex));
  // The cpu stage writes the vertices straight into a persistent, coherent mapping: no copy, and
  // no fresh pages to fault in every frame (at 10k balls and 128^3 the list is 62 MB).
  const GLbitfield map_flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
  glNamedBufferStorage(mesh_buffer_.name(), bytes, nullptr, mapped ? map_flags : 0);
  if (mapped) mesh_mapping_ = glMapNamedBufferRange(mesh_buffer_.name(), 0, bytes, map_flags);
  glVertexArrayVertexBuffer(mesh_vao_.name(), 0, mesh_buffer_.name(), 0, sizeof(CapturedVertex));
}

void MetaballRenderer::run_cpu_marching_cubes() {
  const auto start = std::chrono::steady_clock::now();
  mesh_vertices_ = soup_.prepare(lattice_, settings_.iso_level, cell_finder_);
  soup_current_ = true;
  soup_written_ = false;
  soup_prepare_ms_ = ms_since(start);
  stats_.marching_cubes_ms = soup_prepare_ms_;
}

void MetaballRenderer::write_cpu_mesh(const std::optional<CullView>& view) {
  // Occlusion culling reasons about pixel centres: a multisampled framebuffer shades other points.
  bool occlusion = false;
  if (view.has_value() && settings_.occlusion_culling != OcclusionCulling::off) {
    GLint samples = 0;
    glGetIntegerv(GL_SAMPLES, &samples);
    const double pixels = static_cast<double>(view->width) * static_cast<double>(view->height);
    occlusion = samples <= 1 && (settings_.occlusion_culling == OcclusionCulling::on ||
                                 static_cast<double>(mesh_vertices_ / 3) >= kAutoCullTrianglesPerPixel * pixels);
  }
  stats_.occlusion_culled = occlusion;
  if (soup_written_ && written_view_ == view && written_occlusion_ == occlusion) return;  // a redraw from the same place
  const auto start = std::chrono::steady_clock::now();
  reserve_mesh(mesh_vertices_, true);
  const float eye_position[3] = {view ? view->eye.x : 0.0f, view ? view->eye.y : 0.0f, view ? view->eye.z : 0.0f};
  const float* culled_for = view ? eye_position : nullptr;
  surface::OcclusionCuller* hidden = nullptr;
  if (occlusion) {
    surface::PixelView pixels;
    std::copy_n(glm::value_ptr(view->view_projection), 16, pixels.view_projection.begin());
    pixels.width = view->width;
    pixels.height = view->height;
    occlusion_.begin(pixels, lattice_.geometry());
    hidden = &occlusion_;
  }
  const std::vector<surface::TriangleSoupBuilder::Range>* ranges = nullptr;
  if (mesh_mapping_ == nullptr) {  // the GL could not map it: one copy instead
    std::vector<surface::SoupVertex> vertices(mesh_vertices_);
    ranges = &soup_.write(vertices.data(), culled_for, hidden);
    mesh_in_use_.wait();
    glNamedBufferSubData(mesh_buffer_.name(), 0, static_cast<GLsizeiptr>(vertices.size() * sizeof(CapturedVertex)),
                         vertices.data());
  } else {
    mesh_in_use_.wait();  // the last draw from this buffer is done before it is overwritten
    ranges = &soup_.write(static_cast<surface::SoupVertex*>(mesh_mapping_), culled_for, hidden);
  }
  mesh_ranges_ = *ranges;
  mesh_current_ = false;  // the compute stage's mesh, if any, is overwritten
  soup_written_ = true;
  written_view_ = view;
  written_occlusion_ = occlusion;
  stats_.marching_cubes_ms = soup_prepare_ms_ + ms_since(start);
}

void MetaballRenderer::run_marching_cubes() {
  ensure_field_texture();
  const auto start = std::chrono::steady_clock::now();
  // Each active cell's first vertex: a prefix sum of its triangles (the order the geometry
  // shader would emit them in).
  const auto cases = cell_finder_.cases();
  first_vertices_.resize(cases.size());
  std::uint32_t vertices = 0;
  for (std::size_t cell = 0; cell < cases.size(); ++cell) {
    first_vertices_[cell] = vertices;
    vertices += 3u * surface::kMarchingCubesTable.triangle_count[cases[cell]];
  }
  mesh_vertices_ = vertices;
  reserve_mesh(mesh_vertices_, false);
  soup_written_ = false;
  mesh_ranges_.assign(1, {0, mesh_vertices_});
  // A fresh store each frame on purpose (here and for the cell list): updating these buffers in
  // place with glNamedBufferSubData into a grow-only store made llvmpipe's next draw cost up to
  // ~28 ms more CPU on the calling thread (100 balls, 80^3: 4 -> 32 ms).
  glNamedBufferData(first_vertex_buffer_.name(), static_cast<GLsizeiptr>(first_vertices_.size() * sizeof(std::uint32_t)),
                    first_vertices_.empty() ? nullptr : first_vertices_.data(), GL_STREAM_DRAW);
  if (!cell_finder_.cells().empty()) {
    const gl::Program& program = marching_cubes_program_;
    program.use();
    glUniform1f(program.uniform("iso_level"), settings_.iso_level);
    glBindTextureUnit(0, table_texture_.name());
    glUniform1i(program.uniform("triangle_table"), 0);
    glBindTextureUnit(1, field_texture_.name());
    glUniform1i(program.uniform("field_texture"), 1);
    const auto p = lattice_.points();
    const auto o = lattice_.origin();
    glUniform3i(program.uniform("lattice_points"), p[0], p[1], p[2]);
    glUniform3f(program.uniform("lattice_origin"), o[0], o[1], o[2]);
    glUniform1f(program.uniform("lattice_spacing"), lattice_.spacing());
    glUniform1ui(program.uniform("cell_count"), static_cast<GLuint>(cell_finder_.cells().size()));
    glUniform1ui(program.uniform("vertex_capacity"), static_cast<GLuint>(mesh_capacity_));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, cell_buffer_.name());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, first_vertex_buffer_.name());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, mesh_buffer_.name());
    glDispatchCompute(static_cast<GLuint>((cell_finder_.cells().size() + 63) / 64), 1, 1);
    glMemoryBarrier(GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    for (GLuint binding : {0u, 1u, 2u}) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, 0);
    glFinish();  // so the figure is the stage's own time
  }
  mesh_current_ = true;
  stats_.marching_cubes_ms = ms_since(start);
}

void MetaballRenderer::compute_field() {
  auto start = std::chrono::steady_clock::now();
  const surface::Aabb domain{{scene_.domain.min.x, scene_.domain.min.y, scene_.domain.min.z},
                             {scene_.domain.max.x, scene_.domain.max.y, scene_.domain.max.z}};
  lattice_.reset(surface::FieldLattice::covering_geometry(metaballs_, settings_.field, domain, std::max(2, settings_.grid)));
  lattice_.sample(metaballs_, settings_.field);
  field_geometry_ = lattice_.geometry();
  field_pass_in_use_ = FieldPass::cpu;
  field_texture_current_ = false;
  stats_.field_ms = ms_since(start);

  start = std::chrono::steady_clock::now();
  cell_finder_.find(lattice_, settings_.iso_level);
  stats_.triangles = cell_finder_.triangles();
  stats_.active_cells = cell_finder_.cells().size();
  stats_.cells_ms = ms_since(start);
}

void MetaballRenderer::compute_field_on_gpu() {
  auto start = std::chrono::steady_clock::now();
  const surface::Aabb domain{{scene_.domain.min.x, scene_.domain.min.y, scene_.domain.min.z},
                             {scene_.domain.max.x, scene_.domain.max.y, scene_.domain.max.z}};
  lattice_ = surface::FieldLattice();
  cell_finder_.clear();
  field_geometry_ =
      surface::FieldLattice::covering_geometry(metaballs_, settings_.field, domain, std::max(2, settings_.grid));
  double upload_ms = 0;
  if (!compute_field_->evaluate(metaballs_, settings_.field, field_geometry_, upload_ms)) {
    if (!warned_compute_limits_) {
      spdlog::warn("the compute field pass exceeds this GL's buffer limits at {}x{}x{} points; using the CPU pass",
                   field_geometry_.points[0], field_geometry_.points[1], field_geometry_.points[2]);
      warned_compute_limits_ = true;
    }
    compute_field();
    prepare_surface();
    return;
  }
  field_pass_in_use_ = FieldPass::compute;
  stats_.upload_ms += upload_ms;
  stats_.field_ms = ms_since(start) - upload_ms;
  start = std::chrono::steady_clock::now();
  compute_field_->list_active_cells(settings_.iso_level);
  stats_.active_cells = compute_field_->active_cells();
  stats_.triangles = compute_field_->triangles();
  stats_.cells_ms = ms_since(start);
}

std::vector<float> MetaballRenderer::read_field_texels() {
  const auto p = field_geometry_.points;
  std::vector<float> texels;
  if (!has_frame_ || field_geometry_.empty()) return texels;
  if (field_pass_in_use_ == FieldPass::cpu) ensure_field_texture();
  texels.resize(4 * static_cast<std::size_t>(p[0]) * static_cast<std::size_t>(p[1]) * static_cast<std::size_t>(p[2]));
  const GLuint texture = field_pass_in_use_ == FieldPass::compute ? compute_field_->texture() : field_texture_.name();
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glGetTextureSubImage(texture, 0, 0, 0, 0, p[0], p[1], p[2], GL_RGBA, GL_FLOAT,
                       static_cast<GLsizei>(texels.size() * sizeof(float)), texels.data());
  return texels;
}

std::vector<std::uint32_t> MetaballRenderer::read_active_cells() const {
  if (field_pass_in_use_ == FieldPass::compute) return compute_field_->read_active_cells();
  const auto cells = cell_finder_.cells();
  return {cells.begin(), cells.end()};
}

void MetaballRenderer::ensure_field_texture() {
  if (field_texture_current_) return;
  const auto start = std::chrono::steady_clock::now();
  // Value and gradient per lattice point (RGBA32F): the geometry shader then reads 8 texels per
  // cell instead of 8 + 48 for central differences of its own.
  const auto pts = lattice_.points();
  field_texels_.resize(lattice_.values().size() * 4);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < pts[2]; ++k) {
    const bool k_face = k == 0 || k == pts[2] - 1;
    const float* v = lattice_.values().data();
    const std::size_t sy = static_cast<std::size_t>(pts[0]);
    const std::size_t sz = sy * static_cast<std::size_t>(pts[1]);
    for (int j = 0; j < pts[1]; ++j) {
      const bool j_face = j == 0 || j == pts[1] - 1;
      for (int i = 0; i < pts[0]; ++i) {
        const std::size_t at = lattice_.index(i, j, k);
        float* texel = field_texels_.data() + 4 * at;
        texel[0] = v[at];
        if (k_face || j_face || i == 0 || i == pts[0] - 1) {
          const auto g = lattice_.gradient(i, j, k);  // one-sided on the faces
          texel[1] = g[0];
          texel[2] = g[1];
          texel[3] = g[2];
        } else {  // the same central differences as FieldLattice::gradient
          texel[1] = (v[at + 1] - v[at - 1]) / (2.0f * lattice_.spacing());
          texel[2] = (v[at + sy] - v[at - sy]) / (2.0f * lattice_.spacing());
          texel[3] = (v[at + sz] - v[at - sz]) / (2.0f * lattice_.spacing());
        }
      }
    }
  }
  stats_.field_ms += ms_since(start);
  upload_field();
  field_texture_current_ = true;
}

void MetaballRenderer::upload_field() {
  const auto start = std::chrono::steady_clock::now();
  const auto p = lattice_.points();
  if (!lattice_.empty()) {
    if (p[0] > field_capacity_[0] || p[1] > field_capacity_[1] || p[2] > field_capacity_[2]) {
      for (std::size_t a = 0; a < 3; ++a) field_capacity_[a] = std::max(field_capacity_[a], p[a]);
      field_texture_ = gl::Texture(GL_TEXTURE_3D);
      glTextureStorage3D(field_texture_.name(), 1, GL_RGBA32F, field_capacity_[0], field_capacity_[1], field_capacity_[2]);
      glTextureParameteri(field_texture_.name(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTextureParameteri(field_texture_.name(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage3D(field_texture_.name(), 0, 0, 0, 0, p[0], p[1], p[2], GL_RGBA, GL_FLOAT, field_texels_.data());
  }
  const auto cells = cell_finder_.cells();
  glNamedBufferData(cell_buffer_.name(), static_cast<GLsizeiptr>(cells.size() * sizeof(std::uint32_t)),
                    cells.empty() ? nullptr : cells.data(), GL_STREAM_DRAW);
  stats_.upload_ms += ms_since(start);
}

float MetaballRenderer::grid_spacing() const {
  const Box3f& d = scene_.domain;
  return std::max({d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z}) /
         static_cast<float>(std::max(2, settings_.grid));
}

std::array<int, 3> MetaballRenderer::seed_cells() const {
  const Box3f& d = scene_.domain;
  const std::array<float, 3> extent{d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z};
  const float h = grid_spacing();
  std::array<int, 3> cells{};
  for (std::size_t a = 0; a < 3; ++a) cells[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / h - 1e-4f)));
  return cells;
}

void MetaballRenderer::bind_common(const gl::Program& program, const glm::mat4& view_projection) {
  program.use();
  glUniformMatrix4fv(program.uniform("view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform1f(program.uniform("iso_level"), settings_.iso_level);
  glBindTextureUnit(0, table_texture_.name());
  glUniform1i(program.uniform("triangle_table"), 0);
  if (&program == &mesh_program_) return;
  if (&program == &accelerated_program_) {
    const bool compute = field_pass_in_use_ == FieldPass::compute;
    glBindTextureUnit(1, compute ? compute_field_->texture() : field_texture_.name());
    glUniform1i(program.uniform("field_texture"), 1);
    const auto p = field_geometry_.points;
    const auto o = field_geometry_.origin;
    glUniform3i(program.uniform("lattice_points"), p[0], p[1], p[2]);
    glUniform3f(program.uniform("lattice_origin"), o[0], o[1], o[2]);
    glUniform1f(program.uniform("lattice_spacing"), field_geometry_.spacing);
  } else {
    const auto cells = seed_cells();
    const Box3f& d = scene_.domain;
    glBindTextureUnit(2, metaball_texture_.texture());
    glUniform1i(program.uniform("metaball_texture"), 2);
    glUniform1i(program.uniform("metaball_count"), static_cast<GLint>(metaball_texture_.count()));
    glUniform1i(program.uniform("metaball_width"), metaball_texture_.width());
    glUniform1i(program.uniform("metaball_q16"), metaball_texture_.q16() ? 1 : 0);
    const Box3f& qb = metaball_texture_.q16_box();
    glUniform3f(program.uniform("q16_box_min"), qb.min.x, qb.min.y, qb.min.z);
    glUniform3f(program.uniform("q16_box_size"), qb.max.x - qb.min.x, qb.max.y - qb.min.y, qb.max.z - qb.min.z);
    glUniform1f(program.uniform("q16_radius_scale"), metaball_texture_.q16_radius_scale());
    glUniform3i(program.uniform("grid_cells"), cells[0], cells[1], cells[2]);
    glUniform3f(program.uniform("grid_origin"), d.min.x, d.min.y, d.min.z);
    glUniform1f(program.uniform("grid_spacing"), grid_spacing());
    glUniform1i(program.uniform("field_kind"), static_cast<GLint>(settings_.field.kind));
    glUniform1f(program.uniform("field_support_scale"), settings_.field.support_radius(1.0f));
  }
}

void MetaballRenderer::draw_surface_geometry() {
  if (uses_mesh_buffer()) {
    glBindVertexArray(mesh_vao_.name());
    // In pieces, each flushed: llvmpipe then rasterises one piece on its threads while the
    // calling thread shades and bins the next, where one draw would bin everything first.
    const std::size_t piece = 3 * kDrawPieceTriangles;
    std::size_t unflushed = 0, drawn = 0;
    for (const auto& range : mesh_ranges_) {
      for (std::size_t first = range.first; first < range.first + range.count; first += piece) {
        const std::size_t count = std::min(piece, range.first + range.count - first);
        glDrawArrays(GL_TRIANGLES, static_cast<GLint>(first), static_cast<GLsizei>(count));
        unflushed += count;
        drawn += count;
        if (software_renderer_ && unflushed >= piece) {
          glFlush();
          unflushed = 0;
        }
      }
    }
    stats_.drawn_triangles = drawn / 3;
    mesh_in_use_.set();
  } else if (settings_.pipeline == Pipeline::accelerated && field_pass_in_use_ == FieldPass::compute) {
    compute_field_->draw_active_cells();  // the count is the GPU's (glDrawArraysIndirect)
  } else if (settings_.pipeline == Pipeline::accelerated) {
    if (cell_finder_.cells().empty()) return;
    glBindVertexArray(cell_vao_.name());
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(cell_finder_.cells().size()));
  } else {
    if (metaball_texture_.count() == 0) return;
    const auto cells = seed_cells();
    glBindVertexArray(empty_vao_.name());
    glDrawArrays(GL_POINTS, 0, cells[0] * cells[1] * cells[2]);
  }
}

// The camera's world-to-clip matrix for a viewport of width x height.
static glm::mat4 view_projection_of(const OrbitCamera& camera, int width, int height) {
  return camera.projection(static_cast<float>(width) / static_cast<float>(std::max(1, height))) * camera.view();
}

void MetaballRenderer::prepare_view(const OrbitCamera& camera, int width, int height) {
  if (!has_frame_) return;
  prepare_surface();
  // The cpu stage writes only the triangles that face the camera (the rest would be culled) and
  // may show, unless every edge is to be seen.
  if (uses_mesh_buffer() && marching_cubes_stage() == MarchingCubesStage::cpu) {
    write_cpu_mesh(settings_.wireframe ? std::nullopt
                                       : std::optional<CullView>(CullView{camera.position(),
                                                                          view_projection_of(camera, width, height), width,
                                                                          height}));
  }
}

void MetaballRenderer::draw(const OrbitCamera& camera, int width, int height) {
  prepare_view(camera, width, height);  // nothing to do when already prepared for this view
  const glm::mat4 view_projection = view_projection_of(camera, width, height);
  const auto start = std::chrono::steady_clock::now();
  glViewport(0, 0, width, height);
  glClearColor(settings_.background.r, settings_.background.g, settings_.background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  const glm::vec3 scene_light = glm::normalize(glm::vec3(0.4f, 1.0f, 0.6f));
  obstacles_->draw(view_projection, camera.position(), scene_light);
  if (has_frame_) {
    const gl::Program& program = uses_mesh_buffer()                       ? mesh_program_
                                 : settings_.pipeline == Pipeline::accelerated ? accelerated_program_
                                                                               : seed_program_;
    bind_common(program, view_projection);
    const glm::vec3 eye = camera.position();
    const glm::vec3 light = glm::normalize(glm::vec3(0.4f, 1.0f, 0.6f));
    glUniform3f(program.uniform("camera_position"), eye.x, eye.y, eye.z);
    glUniform3f(program.uniform("light_direction"), light.x, light.y, light.z);
    const Material& m = settings_.material;
    glUniform3f(program.uniform("material_colour"), m.colour.r, m.colour.g, m.colour.b);
    glUniform1f(program.uniform("material_ambient"), m.ambient);
    glUniform1f(program.uniform("material_specular"), m.specular);
    glUniform1f(program.uniform("material_shininess"), m.shininess);
    glUniform1f(program.uniform("reflectivity"), m.reflectivity);
    glUniform1i(program.uniform("wireframe"), settings_.wireframe ? 1 : 0);
    glPolygonMode(GL_FRONT_AND_BACK, settings_.wireframe ? GL_LINE : GL_FILL);
    if (settings_.rasterizer_discard) glEnable(GL_RASTERIZER_DISCARD);
    // The accelerated surface is closed (the lattice's outer layer is zero) and every triangle
    // is counter-clockwise seen from outside, so back faces are hidden anyway: culling them
    // halves the triangles rasterised and shaded. The seed pipeline's surface is open where it
    // meets the domain, and a wireframe shows every edge.
    const bool cull = settings_.pipeline == Pipeline::accelerated && !settings_.wireframe;
    if (cull) glEnable(GL_CULL_FACE);
    const bool count_primitives = settings_.pipeline == Pipeline::seed;
    stats_.drawn_triangles = stats_.triangles;  // the mesh buffer's draw counts its own
    if (count_primitives) glBeginQuery(GL_PRIMITIVES_GENERATED, primitives_query_.name());
    draw_surface_geometry();
    if (count_primitives) glEndQuery(GL_PRIMITIVES_GENERATED);
    if (settings_.rasterizer_discard) glDisable(GL_RASTERIZER_DISCARD);
    if (cull) glDisable(GL_CULL_FACE);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    if (count_primitives) {
      GLuint64 primitives = 0;
      glGetQueryObjectui64v(primitives_query_.name(), GL_QUERY_RESULT, &primitives);
      stats_.triangles = static_cast<std::size_t>(primitives);
      stats_.drawn_triangles = stats_.triangles;
    }
  }
  if (settings_.draw_box) draw_box_outline(box_program_, view_projection, scene_.domain, empty_vao_.name());
  glBindVertexArray(0);
  glFinish();
  stats_.draw_ms = ms_since(start);
}

std::vector<MetaballRenderer::CapturedVertex> MetaballRenderer::capture_triangles() {
  std::vector<CapturedVertex> out;
  if (!has_frame_) return out;
  prepare_surface();
  if (uses_mesh_buffer()) {
    if (marching_cubes_stage() == MarchingCubesStage::cpu) write_cpu_mesh(std::nullopt);  // every triangle
    out.resize(mesh_vertices_);
    if (!out.empty())
      glGetNamedBufferSubData(mesh_buffer_.name(), 0, static_cast<GLsizeiptr>(out.size() * sizeof(CapturedVertex)), out.data());
    return out;
  }
  const gl::Program& program = settings_.pipeline == Pipeline::accelerated ? accelerated_program_ : seed_program_;
  GLint previous_framebuffer = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, capture_framebuffer_.name());
  bind_common(program, glm::mat4(1.0f));
  glEnable(GL_RASTERIZER_DISCARD);
  // Count first (the seed pipeline has no CPU count), then capture into a buffer of that size.
  glBeginQuery(GL_PRIMITIVES_GENERATED, primitives_query_.name());
  draw_surface_geometry();
  glEndQuery(GL_PRIMITIVES_GENERATED);
  GLuint64 primitives = 0;
  glGetQueryObjectui64v(primitives_query_.name(), GL_QUERY_RESULT, &primitives);
  if (primitives > 0) {
    const auto bytes = static_cast<GLsizeiptr>(primitives * 3 * sizeof(CapturedVertex));
    glNamedBufferData(feedback_buffer_.name(), bytes, nullptr, GL_STREAM_READ);
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, feedback_buffer_.name());
    glBeginTransformFeedback(GL_TRIANGLES);
    draw_surface_geometry();
    glEndTransformFeedback();
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0);
    out.resize(static_cast<std::size_t>(primitives) * 3);
    glGetNamedBufferSubData(feedback_buffer_.name(), 0, bytes, out.data());
  }
  glDisable(GL_RASTERIZER_DISCARD);
  glBindVertexArray(0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
  return out;
}

}  // namespace fluidcast::render
