// Which clone of the SPH lane loops (FLUIDCAST_SIMD_CLONES, server/sph/simd_clones.hpp) runs.
// The release build ships target_clones("avx2", "default"); CI runs the solver tests in the
// ASan/UBSan build, so that build must keep the clones, and on a machine with AVX2 the avx2 clone
// must be the one dispatched, or the tests would check code that never ships.
#include <gtest/gtest.h>

#include <cstdio>
#include <string_view>

#include "sph/simd_dispatch.hpp"

namespace fluidcast::sph {
namespace {

// Deliberately not the header's own condition: only the compiler and the target decide whether
// clones are expected, never the sanitizer or the build type.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
constexpr bool kClonesExpected = true;
#else
constexpr bool kClonesExpected = false;
#endif

TEST(SimdDispatch, EveryGccX86BuildCompilesTheClones) {
  EXPECT_EQ(simd_clones_built(), kClonesExpected)
      << "the lane loops must be built as target_clones in every GCC x86-64 build, ASan included";
}

TEST(SimdDispatch, TheLoaderPicksAvx2ExactlyWhereTheCpuHasIt) {
  if (!kClonesExpected) {
    EXPECT_EQ(simd_clone_dispatched(), "none");
    GTEST_SKIP() << "not GCC on x86-64: no clones are built";
  }
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") != 0;
  const std::string_view expected = avx2 ? "avx2" : "default";
  EXPECT_EQ(simd_clone_dispatched(), expected);
  std::printf("dispatched clone: %.*s (cpu %s AVX2)\n",
              static_cast<int>(simd_clone_dispatched().size()), simd_clone_dispatched().data(),
              avx2 ? "has" : "lacks");
#endif
}

}  // namespace
}  // namespace fluidcast::sph
