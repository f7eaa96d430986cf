#include "render/occlusion.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace fluidcast::surface {

namespace {

// How far the GL's window-space vertices may lie from ours, in pixels, in x and in y: llvmpipe
// snaps each to the nearest 1/256 px (FIXED_ORDER 8 in lp_rast.h), at most 1/512 px away, and our
// projection differs from its vertex shader's by float rounding, a few units in the last place of
// the normalised coordinates, which the viewport scales: kProjectionRoundingPerPixel of its larger
// side (0.00064 px at 640 wide), twice the largest difference the GL test measures, covers that and
// the rounding of our own edge functions.
constexpr float kSnap = 1.0f / 512.0f;
// Relative depth margin: a triangle is hidden at a pixel only behind one nearer by this much
// (far above float rounding and a 24-bit depth buffer's step at the camera's distances).
constexpr float kDepthMargin = 1e-4f;

// Clip-space point inside the near and far planes (else the GL clips it: no claim is made).
bool inside_depth_range(float z, float w) { return w > 0 && z >= -w && z <= w; }

void atomic_max(std::atomic<std::uint32_t>& slot, std::uint32_t value) {
  std::uint32_t old = slot.load(std::memory_order_relaxed);
  while (old < value && !slot.compare_exchange_weak(old, value, std::memory_order_relaxed)) {
  }
}

}  // namespace

void OcclusionCuller::begin(const PixelView& view, const LatticeGeometry& cells) {
  view_ = view;
  ready_ = view.width > 0 && view.height > 0;
  if (!ready_) return;
  for (std::size_t r = 0; r < 4; ++r) {
    for (std::size_t c = 0; c < 4; ++c) rows_[r][c] = view.view_projection[c * 4 + r];
  }
  const float h = cells.spacing;
  for (std::size_t r = 0; r < 4; ++r) {
    for (std::size_t a = 0; a < 3; ++a) step_[a][r] = h * rows_[r][a];
    base_[r] = rows_[r][0] * cells.origin[0] + rows_[r][1] * cells.origin[1] + rows_[r][2] * cells.origin[2] + rows_[r][3] +
               0.5f * (step_[0][r] + step_[1][r] + step_[2][r]);
    reach_[r] = 0.5f * (std::abs(step_[0][r]) + std::abs(step_[1][r]) + std::abs(step_[2][r])) * (1.0f + 1e-5f);
  }
  // The near and far planes: w + z >= 0 and w - z >= 0 at every corner.
  for (std::size_t s = 0; s < 2; ++s) {
    const float sign = s == 0 ? 1.0f : -1.0f;
    float reach = 0;
    for (std::size_t a = 0; a < 3; ++a) reach += std::abs(step_[a][3] + sign * step_[a][2]);
    plane_reach_[s] = 0.5f * reach * (1.0f + 1e-5f);
  }
  may_spare_ = kSnap + kProjectionRoundingPerPixel * static_cast<float>(std::max(view.width, view.height));
  half_width_ = 0.5f * static_cast<float>(view.width);
  half_height_ = 0.5f * static_cast<float>(view.height);
  tiles_x_ = static_cast<std::size_t>((view.width + 3) / 4);
  const std::size_t pixels = 16 * tiles_x_ * static_cast<std::size_t>((view.height + 3) / 4);
  if (capacity_ < pixels) {
    depth_ = std::make_unique<std::atomic<std::uint32_t>[]>(pixels);
    capacity_ = pixels;
  }
  for (std::size_t p = 0; p < pixels; ++p) depth_[p].store(0, std::memory_order_relaxed);
}

bool OcclusionCuller::project(const float position[3], Projected& out) const {
  alignas(16) float clip[4];
#if defined(__SSE2__)
  // The four rows at once, one per lane, with the scalar expression's operations in its order.
  const float* m = view_.view_projection.data();  // column-major: column c at m + 4 c
  const __m128 sum = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(m), _mm_set1_ps(position[0])),
                                                      _mm_mul_ps(_mm_loadu_ps(m + 4), _mm_set1_ps(position[1]))),
                                           _mm_mul_ps(_mm_loadu_ps(m + 8), _mm_set1_ps(position[2]))),
                                _mm_loadu_ps(m + 12));
  _mm_store_ps(clip, sum);
#else
  for (std::size_t r = 0; r < 4; ++r) {
    clip[r] = rows_[r][0] * position[0] + rows_[r][1] * position[1] + rows_[r][2] * position[2] + rows_[r][3];
  }
#endif
  if (!inside_depth_range(clip[2], clip[3])) return false;
  out.inverse_w = 1.0f / clip[3];
  out.x = (clip[0] * out.inverse_w + 1.0f) * half_width_;
  out.y = (clip[1] * out.inverse_w + 1.0f) * half_height_;
  return true;
}

bool OcclusionCuller::hides_cell(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
  CellTest test{};
  cell_tests(&i, 1, j, k, &test);
  return hides(test);
}

void OcclusionCuller::cell_tests(const std::uint32_t* i, std::size_t n, std::uint32_t j, std::uint32_t k,
                                 CellTest* out) const {
  constexpr CellTest kNoClaim{0, -1, 0, -1, 0, true};
  if (!ready_) {
    std::fill(out, out + n, kNoClaim);
    return;
  }
  const float fj = static_cast<float>(j), fk = static_cast<float>(k);
  // The centre's clip coordinates, less the part that changes with i.
  float row[4];
  for (std::size_t r = 0; r < 4; ++r) row[r] = fj * step_[1][r] + fk * step_[2][r];
  std::size_t c = 0;
#if defined(__SSE4_1__)
  // Four cells at once, each lane the scalar expressions below in their order.
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), half_pixel = _mm_set1_ps(0.5f);
  const __m128 spare = _mm_set1_ps(may_spare_), margin = _mm_set1_ps(1.0f + kDepthMargin);
  const __m128 sign = _mm_set1_ps(-0.0f);
  const __m128i last_x = _mm_set1_epi32(view_.width - 1), last_y = _mm_set1_epi32(view_.height - 1);
  for (; c + 4 <= n; c += 4) {
    const __m128 fi = _mm_cvtepi32_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(i + c)));  // i < 2^31
    __m128 centre[4];
    for (std::size_t r = 0; r < 4; ++r) {
      centre[r] = _mm_add_ps(_mm_add_ps(_mm_set1_ps(base_[r]), _mm_mul_ps(fi, _mm_set1_ps(step_[0][r]))), _mm_set1_ps(row[r]));
    }
    const __m128 w_low = _mm_sub_ps(centre[3], _mm_set1_ps(reach_[3]));
    const __m128 claim = _mm_and_ps(
        _mm_cmpgt_ps(w_low, zero),
        _mm_and_ps(_mm_cmpnlt_ps(_mm_add_ps(centre[3], centre[2]), _mm_set1_ps(plane_reach_[0])),
                   _mm_cmpnlt_ps(_mm_sub_ps(centre[3], centre[2]), _mm_set1_ps(plane_reach_[1]))));
    const __m128 inv_w = _mm_div_ps(one, centre[3]), inv_low = _mm_div_ps(one, w_low);
    const __m128 x = _mm_mul_ps(centre[0], inv_w), y = _mm_mul_ps(centre[1], inv_w);
    const __m128 rx = _mm_mul_ps(_mm_add_ps(_mm_set1_ps(reach_[0]), _mm_mul_ps(_mm_andnot_ps(sign, x), _mm_set1_ps(reach_[3]))), inv_low);
    const __m128 ry = _mm_mul_ps(_mm_add_ps(_mm_set1_ps(reach_[1]), _mm_mul_ps(_mm_andnot_ps(sign, y), _mm_set1_ps(reach_[3]))), inv_low);
    const auto low = [&](__m128 at, __m128 reach, float scale) {
      return _mm_cvttps_epi32(_mm_ceil_ps(_mm_sub_ps(
          _mm_sub_ps(_mm_mul_ps(_mm_add_ps(_mm_sub_ps(at, reach), one), _mm_set1_ps(scale)), half_pixel), spare)));
    };
    const auto high = [&](__m128 at, __m128 reach, float scale) {
      return _mm_cvttps_epi32(_mm_floor_ps(_mm_add_ps(
          _mm_sub_ps(_mm_mul_ps(_mm_add_ps(_mm_add_ps(at, reach), one), _mm_set1_ps(scale)), half_pixel), spare)));
    };
    alignas(16) std::int32_t x0[4], x1[4], y0[4], y1[4];
    alignas(16) std::uint32_t behind[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(x0), _mm_max_epi32(_mm_setzero_si128(), low(x, rx, half_width_)));
    _mm_store_si128(reinterpret_cast<__m128i*>(x1), _mm_min_epi32(last_x, high(x, rx, half_width_)));
    _mm_store_si128(reinterpret_cast<__m128i*>(y0), _mm_max_epi32(_mm_setzero_si128(), low(y, ry, half_height_)));
    _mm_store_si128(reinterpret_cast<__m128i*>(y1), _mm_min_epi32(last_y, high(y, ry, half_height_)));
    _mm_store_si128(reinterpret_cast<__m128i*>(behind), _mm_castps_si128(_mm_mul_ps(inv_low, margin)));
    const int claims = _mm_movemask_ps(claim);
    for (std::size_t l = 0; l < 4; ++l) {
      out[c + l] = ((claims >> l) & 1) != 0 ? CellTest{x0[l], x1[l], y0[l], y1[l], behind[l], false} : kNoClaim;
    }
  }
#endif
  for (; c < n; ++c) {
    const float fi = static_cast<float>(i[c]);
    float centre[4];
    for (std::size_t r = 0; r < 4; ++r) centre[r] = (base_[r] + fi * step_[0][r]) + row[r];
    // Every corner has w >= w_low, and lies between the near and far planes.
    const float w_low = centre[3] - reach_[3];
    if (!(w_low > 0) || centre[3] + centre[2] < plane_reach_[0] || centre[3] - centre[2] < plane_reach_[1]) {
      out[c] = kNoClaim;
      continue;
    }
    // A corner (X + dX) / (W + dW) differs from the centre's X / W by (dX W - X dW) / (W (W + dW)),
    // at most (reach_x + |X / W| reach_w) / w_low: two divisions instead of one per corner.
    const float inv_w = 1.0f / centre[3], inv_low = 1.0f / w_low;
    const float x = centre[0] * inv_w, y = centre[1] * inv_w;
    const float rx = (reach_[0] + std::abs(x) * reach_[3]) * inv_low, ry = (reach_[1] + std::abs(y) * reach_[3]) * inv_low;
    CellTest& t = out[c];
    t.x0 = std::max(0, static_cast<int>(std::ceil((x - rx + 1.0f) * half_width_ - 0.5f - may_spare_)));
    t.x1 = std::min(view_.width - 1, static_cast<int>(std::floor((x + rx + 1.0f) * half_width_ - 0.5f + may_spare_)));
    t.y0 = std::max(0, static_cast<int>(std::ceil((y - ry + 1.0f) * half_height_ - 0.5f - may_spare_)));
    t.y1 = std::min(view_.height - 1, static_cast<int>(std::floor((y + ry + 1.0f) * half_height_ - 0.5f + may_spare_)));
    // The cell's nearest point has 1 / w <= inv_low.
    t.behind = std::bit_cast<std::uint32_t>(inv_low * (1.0f + kDepthMargin));
    t.never_hidden = false;
  }
}

bool OcclusionCuller::hides(const CellTest& test) const {
  if (test.never_hidden) return false;
  for (int py = test.y0; py <= test.y1; ++py) {
    const std::atomic<std::uint32_t>* pixel = row_of(py) + in_row(test.x0);
    for (int px = test.x0; px <= test.x1; pixel += next_in_row(px), ++px) {
      if (pixel->load(std::memory_order_relaxed) <= test.behind) return false;
    }
  }
  return true;  // no pixel centre, or a nearer kept triangle at each one
}

bool OcclusionCuller::keep(const EdgeVertex& a, const EdgeVertex& b, const EdgeVertex& c) {
  if (!ready_) return true;
  Projected v[3];
  if (!project(a.position.data(), v[0]) || !project(b.position.data(), v[1]) || !project(c.position.data(), v[2])) {
    return true;  // clipped by the near or far plane: no claim
  }
  // Twice the signed area; counter-clockwise (front-facing, y up) is positive.
  const float area = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (v[1].y - v[0].y);
  if (!(area > 0)) return true;  // edge-on or seen from behind after rounding: leave it to the GL
  const float xmin = std::min({v[0].x, v[1].x, v[2].x}), xmax = std::max({v[0].x, v[1].x, v[2].x});
  const float ymin = std::min({v[0].y, v[1].y, v[2].y}), ymax = std::max({v[0].y, v[1].y, v[2].y});
  const int x0 = std::max(0, static_cast<int>(std::ceil(xmin - 0.5f - may_spare_)));
  const int x1 = std::min(view_.width - 1, static_cast<int>(std::floor(xmax - 0.5f + may_spare_)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(ymin - 0.5f - may_spare_)));
  const int y1 = std::min(view_.height - 1, static_cast<int>(std::floor(ymax - 0.5f + may_spare_)));
  if (x0 > x1 || y0 > y1) return false;  // covers no pixel centre: the GL draws nothing of it
  // Edge e runs from p = v[e] to q = v[e + 1]; its function f_e(P) = (q - p) x (P - p) is
  // positive inside. The GL's vertices lie up to d (may_spare_) from ours in x and in y: p + a,
  // q + b. Its edge function differs from ours by -(q - p) x a + (b - a) x (P - p) - (b - a) x a,
  // at most d L1(e) + 2 d |P - p|_1 + 4 d^2 (L1: |dx| + |dy|), and p may be either end.
  // Outward (may the GL cover P?): the moved triangle lies in ours grown by d in x and y, where
  // f_e >= -d L1(e). Inward (does it surely cover P?): for P in the triangle, the nearer end of e
  // is at most max(L1(e), the shorter other edge's L1) away, the farthest a vertex can be.
  float ex[3], ey[3], length[3], may_spare[3], sure_spare[3];
  for (int e = 0; e < 3; ++e) {
    const Projected& p = v[e];
    const Projected& q = v[(e + 1) % 3];
    ex[e] = q.x - p.x;
    ey[e] = q.y - p.y;
    length[e] = std::abs(ex[e]) + std::abs(ey[e]);
  }
  const float d = may_spare_;
  for (int e = 0; e < 3; ++e) {
    may_spare[e] = d * length[e];
    const float reach = std::max(length[e], std::min(length[(e + 1) % 3], length[(e + 2) % 3]));
    sure_spare[e] = d * (length[e] + 2.0f * reach) + 4.0f * d * d;
  }
  const float inv_area = 1.0f / area;
  bool visible = false;
  for (int y = y0; y <= y1; ++y) {
    const float py = static_cast<float>(y) + 0.5f;
    std::atomic<std::uint32_t>* row = row_of(y);
    for (int x = x0; x <= x1; ++x) {
      const float px = static_cast<float>(x) + 0.5f;
      float f[3];
      bool near_or_in = true, surely_in = true;
      for (int e = 0; e < 3; ++e) {
        f[e] = ex[e] * (py - v[e].y) - ey[e] * (px - v[e].x);
        near_or_in = near_or_in && f[e] >= -may_spare[e];
        surely_in = surely_in && f[e] > sure_spare[e];
      }
      if (!near_or_in) continue;
      // Barycentric weights: edge 1 (v1 -> v2) is opposite v0, and so on.
      const float depth = std::max(0.0f, (f[1] * v[0].inverse_w + f[2] * v[1].inverse_w + f[0] * v[2].inverse_w) * inv_area);
      std::atomic<std::uint32_t>& slot = row[in_row(x)];
      const std::uint32_t held = slot.load(std::memory_order_relaxed);
      if (std::bit_cast<std::uint32_t>(depth * (1.0f + kDepthMargin)) >= held) visible = true;
      if (surely_in) atomic_max(slot, std::bit_cast<std::uint32_t>(depth));
    }
  }
  return visible;
}

bool OcclusionCuller::window_position(const float position[3], float& x, float& y) const {
  Projected p{};
  if (!ready_ || !project(position, p)) return false;
  x = p.x;
  y = p.y;
  return true;
}

float OcclusionCuller::depth(int x, int y) const {
  if (!ready_ || x < 0 || y < 0 || x >= view_.width || y >= view_.height) return 0;
  return std::bit_cast<float>(row_of(y)[in_row(x)].load(std::memory_order_relaxed));
}

}  // namespace fluidcast::surface
