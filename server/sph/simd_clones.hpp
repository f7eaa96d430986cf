#pragma once
/// FLUIDCAST_SIMD_CLONES: the attribute that compiles a hot lane loop once per instruction set
/// (GCC target_clones; an ifunc picks one when the program loads). Macros only, so that a source
/// file may include it anywhere, even inside a namespace. sph/simd_dispatch.hpp reports which
/// clone the loader picked, and tests/sph/test_simd_dispatch.cpp asserts it.
///
/// Kept in the ASan/UBSan build: GCC's sanitizers instrument every clone (an out-of-bounds read in
/// the avx2 clone is reported as "[clone .avx2]"), and that build is where CI runs the solver
/// tests, so the clones the release build ships are the ones those tests run.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FLUIDCAST_HAVE_SIMD_CLONES 1
#define FLUIDCAST_SIMD_CLONES [[gnu::target_clones("avx2", "default")]]
#else
#define FLUIDCAST_HAVE_SIMD_CLONES 0
#define FLUIDCAST_SIMD_CLONES
#endif
