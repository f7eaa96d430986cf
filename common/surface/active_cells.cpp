#include "surface/active_cells.hpp"

#include <algorithm>
#include <bit>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {

namespace {

// Bits of `count` (<= 64) values from `v`: bit b set when v[b] >= iso (false for NaN, as in
// cell_case).
std::uint64_t inside_bits(const float* v, std::size_t count, float iso) {
  std::uint64_t word = 0;
  std::size_t b = 0;
#if defined(__SSE2__)
  const __m128 level = _mm_set1_ps(iso);
  for (; b + 4 <= count; b += 4) {
    const auto bits = static_cast<unsigned>(_mm_movemask_ps(_mm_cmpge_ps(_mm_loadu_ps(v + b), level)));
    word |= static_cast<std::uint64_t>(bits) << b;
  }
#endif
  for (; b < count; ++b) word |= static_cast<std::uint64_t>(v[b] >= iso ? 1 : 0) << b;
  return word;
}

// Bits w .. w + 63 of a row shifted down by one: bit t is the point t + 1's.
std::uint64_t next_point(const std::uint64_t* row, std::size_t w) { return (row[w] >> 1) | (row[w + 1] << 63); }

}  // namespace

void ActiveCellFinder::find(const FieldLattice& lattice, float iso_level) {
  clear();
  const auto p = lattice.points();
  if (lattice.empty() || p[0] < 2 || p[1] < 2 || p[2] < 2) return;
  const auto p0 = static_cast<std::size_t>(p[0]), p1 = static_cast<std::size_t>(p[1]), p2 = static_cast<std::size_t>(p[2]);
  const std::size_t cx = p0 - 1, cy = p1 - 1, cz = p2 - 1;
  const std::size_t point_words = (p0 + 63) / 64;
  const std::size_t stride = point_words + 1;  // a zero word after each row: next_point reads one past
  const std::size_t cell_words = (cx + 63) / 64;
  const std::size_t last_bits = cx - 64 * (cell_words - 1);  // cells in the last word: 1..64
  const std::uint64_t last_mask = last_bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << last_bits) - 1;
  const std::size_t rows = p1 * p2;
  inside_.resize(rows * stride);
  plane_first_.assign(cz + 1, 0);
  plane_triangles_.assign(cz + 1, 0);
  row_first_.resize(rows + 1);
  const float* values = lattice.values().data();
  std::uint64_t* const inside = inside_.data();

  // Calls on_word(w, active, corners) for each word w of cell row (j, k): bit t of `active` set
  // when cell 64 w + t is active, and corners[c] the word of corner c's inside bits.
  const auto visit_words = [&](std::size_t j, std::size_t k, auto&& on_word) {
    const std::uint64_t* a = inside + (j + p1 * k) * stride;  // corners 0, 1
    const std::uint64_t* b = a + stride;                      // corners 2, 3: j + 1
    const std::uint64_t* c = a + p1 * stride;                 // corners 4, 5: k + 1
    const std::uint64_t* d = c + stride;                      // corners 6, 7
    for (std::size_t w = 0; w < cell_words; ++w) {
      const std::uint64_t corners[8] = {a[w], next_point(a, w), b[w], next_point(b, w),
                                        c[w], next_point(c, w), d[w], next_point(d, w)};
      std::uint64_t any = 0, all = ~std::uint64_t{0};
      for (const std::uint64_t word : corners) {
        any |= word;
        all &= word;
      }
      const std::uint64_t active = any & ~all & (w + 1 == cell_words ? last_mask : ~std::uint64_t{0});
      on_word(w, active, corners);
    }
  };
  // Visits the active cells of cell row (j, k) in ascending i with their cases.
  const auto visit_row = [&](std::size_t j, std::size_t k, auto&& on_cell) {
    visit_words(j, k, [&](std::size_t w, std::uint64_t active, const std::uint64_t(&corners)[8]) {
      while (active != 0) {
        const auto t = static_cast<unsigned>(std::countr_zero(active));
        active &= active - 1;
        unsigned cube_case = 0;
        for (unsigned corner = 0; corner < 8; ++corner) cube_case |= static_cast<unsigned>((corners[corner] >> t) & 1u) << corner;
        on_cell(64 * w + t, cube_case);
      }
    });
  };

#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (std::size_t r = 0; r < rows; ++r) {
      const float* v = values + r * p0;
      std::uint64_t* out = inside + r * stride;
      for (std::size_t w = 0; w < point_words; ++w) {
        out[w] = inside_bits(v + 64 * w, std::min<std::size_t>(64, p0 - 64 * w), iso_level);
      }
      out[point_words] = 0;
    }
    // Count each plane's cells, place the planes, then fill them in.
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < cz; ++k) {
      std::size_t count = 0;
      for (std::size_t j = 0; j < cy; ++j) {
        visit_words(j, k, [&](std::size_t, std::uint64_t active, const std::uint64_t(&)[8]) {
          count += static_cast<std::size_t>(std::popcount(active));
        });
      }
      plane_first_[k + 1] = count;
    }
#pragma omp single
    {
      for (std::size_t k = 0; k < cz; ++k) plane_first_[k + 1] += plane_first_[k];
      cells_.resize(plane_first_[cz]);
      cases_.resize(plane_first_[cz]);
      corner_points_.resize(plane_first_[cz]);
      // The rows of the last plane of points hold no cell's corner 0.
      std::fill(row_first_.begin() + static_cast<std::ptrdiff_t>(p1 * cz), row_first_.end(),
                static_cast<std::uint32_t>(plane_first_[cz]));
    }
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < cz; ++k) {
      std::size_t at = plane_first_[k];
      std::size_t plane_triangles = 0;
      for (std::size_t j = 0; j < cy; ++j) {
        const auto row_cell = static_cast<std::uint32_t>(cx * (j + cy * k));
        const auto row_point = static_cast<std::uint32_t>(p0 * (j + p1 * k));
        row_first_[j + p1 * k] = static_cast<std::uint32_t>(at);
        visit_row(j, k, [&](std::size_t i, unsigned cube_case) {
          cells_[at] = row_cell + static_cast<std::uint32_t>(i);
          cases_[at] = static_cast<std::uint8_t>(cube_case);
          corner_points_[at] = row_point + static_cast<std::uint32_t>(i);
          plane_triangles += kMarchingCubesTable.triangle_count[cube_case];
          ++at;
        });
      }
      row_first_[cy + p1 * k] = static_cast<std::uint32_t>(at);  // the plane's last row of points
      plane_triangles_[k + 1] = plane_triangles;
    }
#pragma omp single
    for (std::size_t k = 0; k < cz; ++k) plane_triangles_[k + 1] += plane_triangles_[k];
  }
}

}  // namespace fluidcast::surface
