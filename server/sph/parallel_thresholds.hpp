#pragma once
/// Below these particle counts a loop runs on the calling thread: waking the OpenMP team costs
/// more than the work. Results do not depend on it (every loop is a per-particle gather).

#include <cstdint>

namespace fluidcast::sph {

/// For loops that visit neighbours (density, forces): ~1 us per particle.
inline constexpr std::int64_t kParallelNeighbourLoop = 1024;
/// For streaming loops (integration, permutation, reductions): a few ns per particle.
inline constexpr std::int64_t kParallelStreamingLoop = 32768;

}  // namespace fluidcast::sph
