// Kernel invariants (Müller et al. 2003 kernels): normalisation, zero mean gradient, positivity,
// compact support, and the analytic gradient against a finite difference of W.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sph/kernels.hpp"

namespace fluidcast::sph {
namespace {

// 4 pi int_0^h W(r) r^2 dr by composite Simpson in double.
template <class W>
double radial_integral(W&& w, double h, int intervals = 20000) {
  const double step = h / intervals;
  double sum = 0.0;
  for (int k = 0; k <= intervals; ++k) {
    const double r = k * step;
    const double weight = (k == 0 || k == intervals) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    sum += weight * w(r) * r * r;
  }
  return 4.0 * std::numbers::pi * sum * step / 3.0;
}

class KernelTest : public ::testing::TestWithParam<float> {};

TEST_P(KernelTest, Poly6IntegratesToOne) {
  const Kernels k(GetParam());
  const double integral = radial_integral(
      [&](double r) { return k.poly6(static_cast<float>(r * r)); }, GetParam());
  EXPECT_NEAR(integral, 1.0, 1e-3);
}

TEST_P(KernelTest, SpikyIntegratesToOne) {
  const Kernels k(GetParam());
  const double integral =
      radial_integral([&](double r) { return k.spiky(static_cast<float>(r)); }, GetParam());
  EXPECT_NEAR(integral, 1.0, 1e-3);
}

TEST_P(KernelTest, NonNegativeAndZeroAtAndBeyondSupport) {
  const float h = GetParam();
  const Kernels k(h);
  for (int i = 0; i <= 1000; ++i) {
    const float r = h * static_cast<float>(i) / 1000.0f;
    EXPECT_GE(k.poly6(r * r), 0.0f);
    EXPECT_GE(k.spiky(r), 0.0f);
    EXPECT_GE(k.viscosity_laplacian(r), 0.0f);
  }
  for (const float r : {h, std::nextafter(h, 2 * h), 1.5f * h, 10.0f * h}) {
    EXPECT_EQ(k.poly6(r * r), 0.0f) << r;
    EXPECT_EQ(k.spiky(r), 0.0f) << r;
    EXPECT_EQ(k.poly6_gradient_factor(r * r), 0.0f) << r;
    EXPECT_EQ(k.spiky_gradient_factor(r), 0.0f) << r;
    EXPECT_EQ(k.viscosity_laplacian(r), 0.0f) << r;
  }
  EXPECT_GT(k.poly6(0.0f), 0.0f);
  EXPECT_EQ(k.spiky_gradient_factor(0.0f), 0.0f);  // no direction at r = 0
}

// Midpoint quadrature over the cube [-h, h]^3: int grad W = 0 and int x . grad W = -3 int W = -3
// (integration by parts); the second fails if the gradient's normalisation is wrong.
TEST_P(KernelTest, GradientIntegrals) {
  const float h = GetParam();
  const Kernels k(h);
  const int n = 80;
  const double cell = 2.0 * h / n;
  double gx = 0, gy = 0, gz = 0, div_poly6 = 0, div_spiky = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        // Offset the lattice so that the quadrature is not trivially symmetric.
        const double x = -h + (a + 0.37) * cell, y = -h + (b + 0.61) * cell, z = -h + (c + 0.29) * cell;
        const auto r2 = static_cast<float>(x * x + y * y + z * z);
        const double fp = k.poly6_gradient_factor(r2);
        const double fs = k.spiky_gradient_factor(std::sqrt(r2));
        gx += fs * x;
        gy += fs * y;
        gz += fs * z;
        div_poly6 += fp * (x * x + y * y + z * z);
        div_spiky += fs * (x * x + y * y + z * z);
      }
  const double volume = cell * cell * cell;
  // Scale: |grad W| ~ 1/h^4, so compare against 1/h.
  EXPECT_NEAR(gx * volume * h, 0.0, 2e-2);
  EXPECT_NEAR(gy * volume * h, 0.0, 2e-2);
  EXPECT_NEAR(gz * volume * h, 0.0, 2e-2);
  EXPECT_NEAR(div_poly6 * volume, -3.0, 1e-2);
  EXPECT_NEAR(div_spiky * volume, -3.0, 2e-2);
}

TEST_P(KernelTest, GradientMatchesFiniteDifference) {
  const float h = GetParam();
  const Kernels k(h);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-h, h);
  int checked = 0;
  while (checked < 200) {
    const float x = coord(rng), y = coord(rng), z = coord(rng);
    const float r = std::sqrt(x * x + y * y + z * z);
    if (r < 0.05f * h || r > 0.95f * h) continue;
    ++checked;
    const double step = 1e-3 * h;
    const auto poly6_at = [&](double px, double py, double pz) {
      return static_cast<double>(k.poly6(static_cast<float>(px * px + py * py + pz * pz)));
    };
    const auto spiky_at = [&](double px, double py, double pz) {
      return static_cast<double>(k.spiky(static_cast<float>(std::sqrt(px * px + py * py + pz * pz))));
    };
    const double dpx = (poly6_at(x + step, y, z) - poly6_at(x - step, y, z)) / (2 * step);
    const double dpy = (poly6_at(x, y + step, z) - poly6_at(x, y - step, z)) / (2 * step);
    const double dsx = (spiky_at(x + step, y, z) - spiky_at(x - step, y, z)) / (2 * step);
    const double dsz = (spiky_at(x, y, z + step) - spiky_at(x, y, z - step)) / (2 * step);
    const double fp = k.poly6_gradient_factor(r * r);
    const double fs = k.spiky_gradient_factor(r);
    const double scale_p = std::abs(k.poly6_gradient_factor(0.0f)) * h;
    const double scale_s = std::abs(k.spiky_gradient_factor(0.5f * h)) * h;
    EXPECT_NEAR(fp * x, dpx, 2e-3 * scale_p);
    EXPECT_NEAR(fp * y, dpy, 2e-3 * scale_p);
    EXPECT_NEAR(fs * x, dsx, 2e-3 * scale_s);
    EXPECT_NEAR(fs * z, dsz, 2e-3 * scale_s);
  }
}

INSTANTIATE_TEST_SUITE_P(SupportRadii, KernelTest, ::testing::Values(0.04f, 1.0f, 0.2f));

}  // namespace
}  // namespace fluidcast::sph
