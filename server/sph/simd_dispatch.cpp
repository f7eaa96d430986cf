#include "sph/simd_dispatch.hpp"

#include "sph/simd_clones.hpp"

namespace fluidcast::sph {

bool simd_clones_built() { return FLUIDCAST_HAVE_SIMD_CLONES != 0; }

#if FLUIDCAST_HAVE_SIMD_CLONES
namespace {
// One version per target of FLUIDCAST_SIMD_CLONES, each naming itself. GCC's loader-time dispatch
// (an ifunc resolver built on __builtin_cpu_supports) ranks the versions of this function and of
// every target_clones("avx2", "default") function the same way, so it picks the same one here as
// for the lane loops in wcsph_step.cpp.
[[gnu::target("avx2"), gnu::noinline]] std::string_view dispatched_version() { return "avx2"; }
[[gnu::target("default"), gnu::noinline]] std::string_view dispatched_version() {
  return "default";
}
}  // namespace

std::string_view simd_clone_dispatched() { return dispatched_version(); }
#else
std::string_view simd_clone_dispatched() { return "none"; }
#endif

}  // namespace fluidcast::sph
