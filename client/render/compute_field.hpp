#pragma once
/// The accelerated pipeline's field pass on the GPU: the same lattice, values, gradients and
/// active-cell list as the CPU pass (FieldLattice::sample + the renderer's cell listing), made by
/// compute shaders so the CPU never sees the field.
///
///  1. CPU: bins. A bin is a segment of kSegmentPoints points of one lattice row (j, k); it lists,
///     ascending, the balls whose support reaches the row there (a counting sort, OpenMP over z
///     planes). Uploaded with the balls; the shaders read them, and the values, through buffer
///     textures (llvmpipe gathers texels 8 lanes at a time but loads SSBO words lane by lane).
///  2. field_value.comp: each point sums its bin's balls in that order — the terms and the order
///     of FieldLattice::sample's splatting — into an SSBO of values (outer layer zero).
///  3. field_gradient.comp: value + FieldLattice::gradient's differences into the RGBA32F 3D
///     texture the geometry shader reads.
///  4. active_cells.comp (count), active_cells_scan.comp (one work group), active_cells.comp
///     (scatter): an order-preserving compaction of the active cells into a vertex buffer and a
///     glDrawArraysIndirect command whose count the GPU writes (the triangles are counted too).
/// The counts are read back (20 bytes) for the frame's stats; that read waits for the GPU.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gl/gl_object.hpp"
#include "gl/program.hpp"
#include "surface/field_lattice.hpp"

namespace fluidcast::render {

/// Compute-shader field pass (see the file comment). Needs a current GL 4.5 context.
class ComputeField {
 public:
  /// Lattice points per bin along x (also the field shader's work-group width).
  static constexpr int kSegmentPoints = 16;

  /// Builds the compute programs; nullptr with `error` (file name and driver log) on failure.
  /// `version_header` is the renderer's `#version` line and defines.
  [[nodiscard]] static std::unique_ptr<ComputeField> create(std::string_view version_header, std::string& error);

  /// Whether the device's buffer and texture limits hold a lattice of `geometry` (llvmpipe:
  /// 128 MiB per SSBO, i.e. 32 M points, about a 320^3 lattice).
  [[nodiscard]] bool fits(const surface::LatticeGeometry& geometry) const;
  /// Evaluates the field of `balls` at the points of `geometry` into texture(); `upload_ms` is
  /// the part spent uploading balls and bins (the rest: binning and the dispatches). Waits for
  /// the GPU to finish, so the caller's timing is the pass's. False, with nothing done, when the
  /// lattice or the bins exceed the device's limits (the caller falls back to the CPU pass).
  [[nodiscard]] bool evaluate(std::span<const surface::Metaball> balls, const surface::FieldFunction& field,
                              const surface::LatticeGeometry& geometry, double& upload_ms);
  /// Lists the active cells of the evaluated field at `iso_level` for draw_active_cells() and
  /// reads back their count and the triangles they make.
  void list_active_cells(float iso_level);

  /// RGBA32F 3D texture: value and gradient per lattice point (at least the lattice's size).
  [[nodiscard]] GLuint texture() const { return field_texture_.name(); }
  [[nodiscard]] std::size_t active_cells() const { return active_cells_; }
  [[nodiscard]] std::size_t triangles() const { return triangles_; }
  /// Draws one GL_POINTS vertex per active cell (attribute 0: the cell's linear index) with the
  /// GPU-written count; the caller has bound the marching-cubes program.
  void draw_active_cells() const;
  /// The active cells' linear indices, read back (tests).
  [[nodiscard]] std::vector<std::uint32_t> read_active_cells() const;

 private:
  ComputeField(gl::Program value, gl::Program gradient, gl::Program count, gl::Program scan, gl::Program scatter);
  void build_bins(std::span<const surface::Metaball> balls, const surface::FieldFunction& field);

  gl::Program value_program_;
  gl::Program gradient_program_;
  gl::Program count_program_;
  gl::Program scan_program_;
  gl::Program scatter_program_;
  gl::Buffer ball_buffer_;
  gl::Buffer bin_start_buffer_;
  gl::Buffer bin_ball_buffer_;
  gl::Buffer value_buffer_;
  gl::Buffer row_cells_buffer_;
  gl::Buffer cell_buffer_;
  gl::Buffer triangle_count_buffer_;
  gl::Buffer draw_command_buffer_;
  gl::VertexArray cell_vao_;
  gl::Texture field_texture_{GL_TEXTURE_3D};
  gl::Texture ball_texture_{GL_TEXTURE_BUFFER};
  gl::Texture bin_start_texture_{GL_TEXTURE_BUFFER};
  gl::Texture bin_ball_texture_{GL_TEXTURE_BUFFER};
  gl::Texture value_texture_{GL_TEXTURE_BUFFER};
  GLint64 max_storage_block_bytes_ = 0;
  GLint64 max_texture_buffer_texels_ = 0;
  GLint64 max_3d_texture_size_ = 0;
  std::array<int, 3> texture_capacity_{0, 0, 0};
  std::size_t value_capacity_ = 0;
  std::size_t cell_capacity_ = 0;
  std::size_t row_capacity_ = 0;

  surface::LatticeGeometry geometry_;
  int segments_per_row_ = 0;
  std::vector<std::vector<std::uint32_t>> plane_balls_;
  std::vector<std::uint32_t> bin_start_;
  std::vector<std::uint32_t> bin_ball_;
  std::vector<std::uint32_t> bin_cursor_;
  std::size_t active_cells_ = 0;
  std::size_t triangles_ = 0;
};

}  // namespace fluidcast::render
