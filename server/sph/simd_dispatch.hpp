#pragma once
/// Which of the FLUIDCAST_SIMD_CLONES clones (sph/simd_clones.hpp) the loader dispatches to on
/// this machine, so a test can assert that the clones were built and the expected one runs.

#include <string_view>

namespace fluidcast::sph {

/// Whether this build compiled the lane loops into per-instruction-set clones.
bool simd_clones_built();

/// The clone the loader picked: "avx2" or "default" where the clones were built; "none" where
/// they were not (one version, compiled for the build's own -march).
std::string_view simd_clone_dispatched();

}  // namespace fluidcast::sph
