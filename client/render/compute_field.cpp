#include "render/compute_field.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "surface/marching_cubes_table.hpp"
#include "render/render_util.hpp"

namespace fluidcast::embedded {
extern const unsigned char shader_field_functions[];
extern const unsigned char shader_field_value_comp[];
extern const unsigned char shader_field_gradient_comp[];
extern const unsigned char shader_active_cells_comp[];
extern const unsigned char shader_active_cells_scan_comp[];
}  // namespace fluidcast::embedded

namespace fluidcast::render {

namespace {

constexpr int kRowsPerGroup = 4;      // field_value.comp's work group: kSegmentPoints x 4 points
constexpr int kGradientGroup = 8;     // field_gradient.comp's work group: 8 x 8 points
constexpr int kCellRowsPerGroup = 64;  // active_cells.comp's work group: 64 rows of cells

static_assert(sizeof(surface::Metaball) == 4 * sizeof(float), "a Metaball is one std430 vec4");

GLuint groups(int items, int per_group) { return static_cast<GLuint>((items + per_group - 1) / per_group); }

/// Uploads `data` into `buffer` (at least 4 bytes, so an empty list still binds).
template <typename T>
void upload(const gl::Buffer& buffer, const std::vector<T>& data) {
  static const std::uint32_t zero = 0;
  const auto bytes = static_cast<GLsizeiptr>(data.size() * sizeof(T));
  glNamedBufferData(buffer.name(), std::max<GLsizeiptr>(bytes, 4), nullptr, GL_STREAM_DRAW);
  glNamedBufferSubData(buffer.name(), 0, bytes > 0 ? bytes : 4, bytes > 0 ? static_cast<const void*>(data.data()) : &zero);
}

/// The draw command's initial state: no vertices, one instance, no triangles.
constexpr std::array<std::uint32_t, 5> kEmptyDrawCommand{0, 1, 0, 0, 0};

}  // namespace

std::unique_ptr<ComputeField> ComputeField::create(std::string_view version_header, std::string& error) {
  using gl::ShaderStage;
  const std::string field_defines = "#define FIELD_SEGMENT " + std::to_string(kSegmentPoints) +
                                    "\n#define FIELD_ROWS_PER_GROUP " + std::to_string(kRowsPerGroup) + "\n";
  const std::string_view scatter_define = "#define ACTIVE_CELLS_SCATTER\n";
  struct Stage {
    std::string file_name;
    std::vector<std::string_view> sources;
  };
  const std::array<Stage, 5> stages{{
      {"field_functions.glsl + field_value.comp",
       {version_header, field_defines, shader_text(embedded::shader_field_functions), shader_text(embedded::shader_field_value_comp)}},
      {"field_gradient.comp", {version_header, shader_text(embedded::shader_field_gradient_comp)}},
      {"active_cells.comp", {version_header, shader_text(embedded::shader_active_cells_comp)}},
      {"active_cells_scan.comp", {version_header, shader_text(embedded::shader_active_cells_scan_comp)}},
      {"active_cells.comp (ACTIVE_CELLS_SCATTER)",
       {version_header, scatter_define, shader_text(embedded::shader_active_cells_comp)}},
  }};
  std::vector<gl::Program> programs;
  for (const Stage& stage : stages) {
    auto built = gl::Program::build({ShaderStage{GL_COMPUTE_SHADER, stage.file_name, stage.sources}});
    if (!built.program) {
      error = built.error;
      return nullptr;
    }
    programs.push_back(std::move(*built.program));
  }
  return std::unique_ptr<ComputeField>(new ComputeField(std::move(programs[0]), std::move(programs[1]),
                                                        std::move(programs[2]), std::move(programs[3]),
                                                        std::move(programs[4])));
}

ComputeField::ComputeField(gl::Program value, gl::Program gradient, gl::Program count, gl::Program scan,
                           gl::Program scatter)
    : value_program_(std::move(value)), gradient_program_(std::move(gradient)), count_program_(std::move(count)),
      scan_program_(std::move(scan)), scatter_program_(std::move(scatter)) {
  std::array<std::uint32_t, 256> triangle_counts{};
  for (std::size_t c = 0; c < 256; ++c) triangle_counts[c] = surface::kMarchingCubesTable.triangle_count[c];
  glNamedBufferStorage(triangle_count_buffer_.name(), sizeof triangle_counts, triangle_counts.data(), 0);
  glNamedBufferStorage(draw_command_buffer_.name(), sizeof kEmptyDrawCommand, kEmptyDrawCommand.data(),
                       GL_DYNAMIC_STORAGE_BIT);
  glNamedBufferData(cell_buffer_.name(), 4, nullptr, GL_DYNAMIC_COPY);
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_storage_block_bytes_);
  glGetInteger64v(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texture_buffer_texels_);
  glGetInteger64v(GL_MAX_3D_TEXTURE_SIZE, &max_3d_texture_size_);
  glVertexArrayVertexBuffer(cell_vao_.name(), 0, cell_buffer_.name(), 0, sizeof(std::uint32_t));
  glVertexArrayAttribIFormat(cell_vao_.name(), 0, 1, GL_UNSIGNED_INT, 0);
  glVertexArrayAttribBinding(cell_vao_.name(), 0, 0);
  glEnableVertexArrayAttrib(cell_vao_.name(), 0);
}

void ComputeField::build_bins(std::span<const surface::Metaball> balls, const surface::FieldFunction& field) {
  const auto pts = geometry_.points;
  const auto org = geometry_.origin;
  const float h = geometry_.spacing;
  segments_per_row_ = (pts[0] + kSegmentPoints - 1) / kSegmentPoints;
  const std::size_t bins = static_cast<std::size_t>(segments_per_row_) * static_cast<std::size_t>(pts[1]) *
                           static_cast<std::size_t>(pts[2]);
  // The z planes each ball's support reaches, as FieldLattice::sample buckets them.
  plane_balls_.resize(static_cast<std::size_t>(pts[2]));
  for (auto& plane : plane_balls_) plane.clear();
  for (std::size_t bi = 0; bi < balls.size(); ++bi) {
    const float r = field.support_radius(balls[bi].radius);
    const int k0 = std::max(0, static_cast<int>(std::ceil((balls[bi].z - r - org[2]) / h)));
    const int k1 = std::min(pts[2] - 1, static_cast<int>(std::floor((balls[bi].z + r - org[2]) / h)));
    for (int k = k0; k <= k1; ++k) plane_balls_[static_cast<std::size_t>(k)].push_back(static_cast<std::uint32_t>(bi));
  }
  // Visits the bins of plane k each of its balls reaches, with splat_plane's tests and ranges.
  const auto for_each_bin = [&](int k, auto&& visit) {
    const float z = org[2] + static_cast<float>(k) * h;
    for (std::uint32_t bi : plane_balls_[static_cast<std::size_t>(k)]) {
      const surface::Metaball& b = balls[bi];
      const float r = field.support_radius(b.radius);
      const float r2 = r * r;
      const float dz = z - b.z;
      if (dz * dz >= r2) continue;
      const int j0 = std::max(0, static_cast<int>(std::ceil((b.y - r - org[1]) / h)));
      const int j1 = std::min(pts[1] - 1, static_cast<int>(std::floor((b.y + r - org[1]) / h)));
      const int i0 = std::max(0, static_cast<int>(std::ceil((b.x - r - org[0]) / h)));
      const int i1 = std::min(pts[0] - 1, static_cast<int>(std::floor((b.x + r - org[0]) / h)));
      if (i0 > i1) continue;
      for (int j = j0; j <= j1; ++j) {
        const float dy = org[1] + static_cast<float>(j) * h - b.y;
        if (dy * dy + dz * dz >= r2) continue;
        const std::size_t row = static_cast<std::size_t>(segments_per_row_) *
                                (static_cast<std::size_t>(j) + static_cast<std::size_t>(pts[1]) * static_cast<std::size_t>(k));
        for (int s = i0 / kSegmentPoints; s <= i1 / kSegmentPoints; ++s) visit(row + static_cast<std::size_t>(s), bi);
      }
    }
  };
  // Counting sort, stable in ball order: count per bin, scan, fill. Plane k's bins are
  // contiguous and only plane k's thread touches them.
  bin_start_.assign(bins + 1, 0);
  const int nz = pts[2];
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < nz; ++k) for_each_bin(k, [&](std::size_t bin, std::uint32_t) { ++bin_start_[bin + 1]; });
  for (std::size_t b = 0; b < bins; ++b) bin_start_[b + 1] += bin_start_[b];
  bin_ball_.resize(bin_start_[bins]);
  std::vector<std::uint32_t>& cursor = bin_cursor_;
  cursor.assign(bin_start_.begin(), bin_start_.end() - 1);
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < nz; ++k) for_each_bin(k, [&](std::size_t bin, std::uint32_t bi) { bin_ball_[cursor[bin]++] = bi; });
}

bool ComputeField::fits(const surface::LatticeGeometry& geometry) const {
  const auto p = geometry.points;
  const auto points = static_cast<GLint64>(p[0]) * p[1] * p[2];
  return points <= max_texture_buffer_texels_ && points * 4 <= max_storage_block_bytes_ &&
         std::max({p[0], p[1], p[2]}) <= max_3d_texture_size_;
}

bool ComputeField::evaluate(std::span<const surface::Metaball> balls, const surface::FieldFunction& field,
                            const surface::LatticeGeometry& geometry, double& upload_ms) {
  upload_ms = 0;
  active_cells_ = 0;
  triangles_ = 0;
  if (!fits(geometry) || static_cast<GLint64>(balls.size()) > max_texture_buffer_texels_) return false;
  geometry_ = geometry;
  if (geometry_.empty()) return true;
  const auto p = geometry_.points;
  build_bins(balls, field);
  if (static_cast<GLint64>(bin_start_.size()) > max_texture_buffer_texels_ ||
      static_cast<GLint64>(bin_ball_.size()) > max_texture_buffer_texels_) {
    geometry_ = {};
    return false;
  }

  const auto upload_start = std::chrono::steady_clock::now();
  const auto ball_bytes = static_cast<GLsizeiptr>(balls.size_bytes());
  glNamedBufferData(ball_buffer_.name(), std::max<GLsizeiptr>(ball_bytes, 16), nullptr, GL_STREAM_DRAW);
  if (ball_bytes > 0) glNamedBufferSubData(ball_buffer_.name(), 0, ball_bytes, balls.data());
  upload(bin_start_buffer_, bin_start_);
  upload(bin_ball_buffer_, bin_ball_);
  upload_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - upload_start).count();

  const std::size_t points = static_cast<std::size_t>(p[0]) * static_cast<std::size_t>(p[1]) * static_cast<std::size_t>(p[2]);
  if (points > value_capacity_) {
    value_capacity_ = points;
    glNamedBufferData(value_buffer_.name(), static_cast<GLsizeiptr>(points * sizeof(float)), nullptr, GL_DYNAMIC_COPY);
  }
  if (p[0] > texture_capacity_[0] || p[1] > texture_capacity_[1] || p[2] > texture_capacity_[2]) {
    for (std::size_t a = 0; a < 3; ++a) texture_capacity_[a] = std::max(texture_capacity_[a], p[a]);
    field_texture_ = gl::Texture(GL_TEXTURE_3D);
    glTextureStorage3D(field_texture_.name(), 1, GL_RGBA32F, texture_capacity_[0], texture_capacity_[1],
                       texture_capacity_[2]);
    glTextureParameteri(field_texture_.name(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(field_texture_.name(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }

  glTextureBuffer(ball_texture_.name(), GL_RGBA32F, ball_buffer_.name());
  glTextureBuffer(bin_start_texture_.name(), GL_R32UI, bin_start_buffer_.name());
  glTextureBuffer(bin_ball_texture_.name(), GL_R32UI, bin_ball_buffer_.name());
  glTextureBuffer(value_texture_.name(), GL_R32F, value_buffer_.name());
  glBindTextureUnit(0, value_texture_.name());
  glBindTextureUnit(1, ball_texture_.name());
  glBindTextureUnit(2, bin_start_texture_.name());
  glBindTextureUnit(3, bin_ball_texture_.name());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, value_buffer_.name());
  value_program_.use();
  glUniform1i(value_program_.uniform("ball_texture"), 1);
  glUniform1i(value_program_.uniform("bin_start_texture"), 2);
  glUniform1i(value_program_.uniform("bin_ball_texture"), 3);
  glUniform3i(value_program_.uniform("lattice_points"), p[0], p[1], p[2]);
  glUniform3f(value_program_.uniform("lattice_origin"), geometry_.origin[0], geometry_.origin[1], geometry_.origin[2]);
  glUniform1f(value_program_.uniform("lattice_spacing"), geometry_.spacing);
  glUniform1i(value_program_.uniform("segments_per_row"), segments_per_row_);
  glUniform1i(value_program_.uniform("field_kind"), static_cast<GLint>(field.kind));
  glUniform1f(value_program_.uniform("field_support_scale"), field.support_radius(1.0f));
  glDispatchCompute(static_cast<GLuint>(segments_per_row_), groups(p[1], kRowsPerGroup), static_cast<GLuint>(p[2]));
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);  // SSBO writes, read back through the buffer texture

  gradient_program_.use();
  glUniform1i(gradient_program_.uniform("value_texture"), 0);
  glUniform3i(gradient_program_.uniform("lattice_points"), p[0], p[1], p[2]);
  glUniform1f(gradient_program_.uniform("lattice_spacing"), geometry_.spacing);
  glBindImageTexture(0, field_texture_.name(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glDispatchCompute(groups(p[0], kGradientGroup), groups(p[1], kGradientGroup), static_cast<GLuint>(p[2]));
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  glBindImageTexture(0, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glUseProgram(0);
  glFinish();
  return true;
}

void ComputeField::list_active_cells(float iso_level) {
  active_cells_ = 0;
  triangles_ = 0;
  glNamedBufferSubData(draw_command_buffer_.name(), 0, sizeof kEmptyDrawCommand, kEmptyDrawCommand.data());
  const auto p = geometry_.points;
  if (geometry_.empty() || p[0] < 2 || p[1] < 2 || p[2] < 2) return;
  const std::array<int, 3> c{p[0] - 1, p[1] - 1, p[2] - 1};
  const int rows = c[1] * c[2];
  const std::size_t cells = static_cast<std::size_t>(c[0]) * static_cast<std::size_t>(rows);
  if (cells > cell_capacity_) {  // the worst case, so the GPU never needs to tell the CPU first
    cell_capacity_ = cells;
    glNamedBufferData(cell_buffer_.name(), static_cast<GLsizeiptr>(cells * sizeof(std::uint32_t)), nullptr, GL_DYNAMIC_COPY);
  }
  if (static_cast<std::size_t>(rows) > row_capacity_) {
    row_capacity_ = static_cast<std::size_t>(rows);
    glNamedBufferData(row_cells_buffer_.name(), static_cast<GLsizeiptr>(row_capacity_ * sizeof(std::uint32_t)), nullptr,
                      GL_DYNAMIC_COPY);
  }
  glBindTextureUnit(0, value_texture_.name());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, row_cells_buffer_.name());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, cell_buffer_.name());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, triangle_count_buffer_.name());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, draw_command_buffer_.name());
  for (const gl::Program* program : {&count_program_, &scatter_program_}) {
    program->use();
    glUniform3i(program->uniform("lattice_points"), p[0], p[1], p[2]);
    glUniform1f(program->uniform("iso_level"), iso_level);
    glUniform1i(program->uniform("value_texture"), 0);
  }
  count_program_.use();
  glDispatchCompute(groups(rows, kCellRowsPerGroup), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  scan_program_.use();
  glUniform1ui(scan_program_.uniform("rows"), static_cast<GLuint>(rows));
  glDispatchCompute(1, 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  scatter_program_.use();
  glDispatchCompute(groups(rows, kCellRowsPerGroup), 1, 1);
  glMemoryBarrier(GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_COMMAND_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
  glUseProgram(0);
  std::array<std::uint32_t, 5> command{};
  glGetNamedBufferSubData(draw_command_buffer_.name(), 0, sizeof command, command.data());
  active_cells_ = command[0];
  triangles_ = command[4];
}

void ComputeField::draw_active_cells() const {
  if (active_cells_ == 0) return;
  glBindVertexArray(cell_vao_.name());
  glBindBuffer(GL_DRAW_INDIRECT_BUFFER, draw_command_buffer_.name());
  glDrawArraysIndirect(GL_POINTS, nullptr);
  glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
}

std::vector<std::uint32_t> ComputeField::read_active_cells() const {
  std::vector<std::uint32_t> cells(active_cells_);
  if (!cells.empty()) {
    glGetNamedBufferSubData(cell_buffer_.name(), 0, static_cast<GLsizeiptr>(cells.size() * sizeof(std::uint32_t)),
                            cells.data());
  }
  return cells;
}

}  // namespace fluidcast::render
