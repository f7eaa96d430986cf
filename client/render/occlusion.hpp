#pragma once
/// Which triangles of a surface a perspective view cannot show, found on the CPU while the
/// triangles are made, so that the rasteriser (llvmpipe: these same cores, at about 250 ns a
/// triangle on the calling thread) is never given them.
///
/// OcclusionCuller keeps a depth buffer of its own at the viewport's pixel centres (a draw without
/// multisampling shades nothing else). Each triangle offered to keep() is projected with the view's
/// matrix; it is kept when some pixel centre it covers, or nearly covers, is not already covered
/// by a kept triangle nearer by a margin. The pixel centres it covers beyond doubt then take its
/// depth. So a triangle is dropped only where, at every pixel centre it could cover, the GL's
/// depth test would let a kept triangle win: the picture is the same. The same holds for
/// hides_cell(), which drops a whole cell before its triangles are made. Triangles offered near
/// cells first lose most (TriangleSoupBuilder orders its planes so). Threads may offer triangles
/// at once: the depth buffer only ever moves nearer, and a stale read only keeps more.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "surface/field_lattice.hpp"
#include "surface/marching_cubes.hpp"

namespace fluidcast::surface {

/// A GL view: the world-to-clip matrix (column-major, as OpenGL and glm store it; a perspective
/// projection whose clip w is the distance in front of the eye) and the viewport's size in
/// pixels (window coordinates from its lower left corner, pixel centres at half-integers).
struct PixelView {
  std::array<float, 16> view_projection{};
  int width = 0;
  int height = 0;
};

class OcclusionCuller {
 public:
  /// Starts a view: empty depth buffer. `cells` places the cells of hides_cell() (their lowest
  /// corners at origin + (i, j, k) spacing).
  void begin(const PixelView& view, const LatticeGeometry& cells);

  /// True when no pixel centre that cell (i, j, k) projects onto could show it: none lies in its
  /// projection, or a kept triangle is nearer than the whole cell there.
  [[nodiscard]] bool hides_cell(std::uint32_t i, std::uint32_t j, std::uint32_t k) const;

  /// hides_cell() in two steps, so that the projection can be made for a row of cells at once
  /// (four at a time with SSE4.1) before their turns come: the pixel centres a cell's projection
  /// may cover and its nearest depth.
  struct CellTest {
    int x0, x1, y0, y1;      // pixel centres (x0..x1, y0..y1); none when x0 > x1 or y0 > y1
    std::uint32_t behind;    // the bits of the cell's nearest 1 / w, with the depth margin
    bool never_hidden;       // it crosses the near or far plane (or no view began): no claim
  };
  /// The tests of cells (i[c], j, k), c < n, into out[c].
  void cell_tests(const std::uint32_t* i, std::size_t n, std::uint32_t j, std::uint32_t k, CellTest* out) const;
  /// Cells cell_tests() projects at once in this build: 4 where it was compiled with SSE4.1 (the
  /// release and CI presets' -march=x86-64-v2), 1 with the scalar code only. A run of n < 4
  /// cells always takes the scalar code, so n = 1 is the scalar reference of a row.
  static constexpr int row_lanes() {
#if defined(__SSE4_1__)
    return 4;
#else
    return 1;
#endif
  }
  /// hides_cell() for a test cell_tests() made, against the depths kept by now.
  [[nodiscard]] bool hides(const CellTest& test) const;

  /// True when triangle (a, b, c), counter-clockwise seen from the eye, may show at some pixel
  /// centre; its depth is then recorded where it surely covers pixel centres. Safe from several
  /// threads at once.
  bool keep(const EdgeVertex& a, const EdgeVertex& b, const EdgeVertex& c);

  /// The nearest kept depth at pixel (x, y) from the lower left, as 1 / clip w (0: nothing).
  [[nodiscard]] float depth(int x, int y) const;

  /// Where the culler puts a point in window coordinates (pixels from the lower left corner),
  /// false when it lies outside the near and far planes.
  [[nodiscard]] bool window_position(const float position[3], float& x, float& y) const;

  /// How far, per pixel of the viewport's larger side, the culler allows its window coordinates
  /// to differ from the GL's by float rounding (on top of llvmpipe's snapping of vertices to
  /// 1/256 px); the GL test OcclusionCullersProjectionAgreesWithTheGls measures the difference.
  static constexpr float kProjectionRoundingPerPixel = 1e-6f;

 private:
  struct Projected {
    float x, y, inverse_w;
  };
  [[nodiscard]] bool project(const float position[3], Projected& out) const;
  // Pixels in tiles of 4 x 4, one cache line each: a cell's or triangle's few pixels share one or
  // two. Pixel (x, y) is row_of(y)[in_row(x)].
  [[nodiscard]] std::atomic<std::uint32_t>* row_of(int y) const {
    return depth_.get() + 16 * static_cast<std::size_t>(y >> 2) * tiles_x_ + 4 * static_cast<std::size_t>(y & 3);
  }
  [[nodiscard]] static std::size_t in_row(int x) { return 16 * static_cast<std::size_t>(x >> 2) + static_cast<std::size_t>(x & 3); }
  // From pixel x to pixel x + 1 of a row: the next in its tile, or the first of the next tile's row.
  [[nodiscard]] static std::size_t next_in_row(int x) { return (x & 3) == 3 ? 13 : 1; }

  PixelView view_;
  bool ready_ = false;
  float half_width_ = 0, half_height_ = 0;  // of the viewport, in pixels
  float may_spare_ = 0;  // how far the GL's window-space vertices may lie from ours, in x and in y
  std::array<std::array<float, 4>, 4> rows_{};  // the matrix's rows: clip = rows_ . (x, y, z, 1)
  // Clip coordinates of the centre of cell (i, j, k): base_ + i step_[0] + j step_[1] + k step_[2],
  // and the most any of its corners differs from them, per clip coordinate.
  std::array<float, 4> base_{};
  std::array<std::array<float, 4>, 3> step_{};
  std::array<float, 4> reach_{};
  std::array<float, 2> plane_reach_{};  // of w + z and of w - z
  // Per pixel: the nearest kept depth as the bits of 1 / w (positive floats order as integers).
  std::size_t tiles_x_ = 0;
  std::size_t capacity_ = 0;
  std::unique_ptr<std::atomic<std::uint32_t>[]> depth_;
};

}  // namespace fluidcast::surface
