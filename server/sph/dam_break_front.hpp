#pragma once
/// The dam-break front against Martin & Moyce 1952, shared by the accuracy tests, the scene
/// benchmark and the report: a column of width a at the domain's low-x corner collapses along +x;
/// the front Z = (x_front + dx / 2) / a is sampled against T = t sqrt(2 g / a) and compared with
/// the experiment's points after the usual gate-release shift dT (shared/reference/README.md).

#include <optional>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace fluidcast::sph {

struct FrontPoint {
  double T = 0, Z = 0;
};

/// The reference points of a "T,Z" CSV with one header line; empty when the file cannot be read.
std::vector<FrontPoint> read_front_reference(const std::string& path);

/// The first reference file found: next to the source tree (../shared/reference), in it, or
/// under /work/shared; empty when none exists.
std::string find_martin_moyce_reference(const std::string& source_dir);

/// Column width a when the scene is a dam break (one block at the domain's low corner, twice as
/// high as wide); nothing otherwise.
std::optional<double> dam_break_width(const scene::Scene& scene);

/// Mean relative error |Z_sim(T - shift) - Z_ref| / Z_ref over the reference points with T in
/// [t_min, t_max] (Z_sim linearly interpolated between samples; samples ascending in T); `compared`
/// receives the number of points used (0: no error could be computed, the result is 0).
double front_error(const std::vector<FrontPoint>& samples, const std::vector<FrontPoint>& reference,
                   double shift, double t_min, double t_max, int* compared = nullptr);

/// The largest Z - (1 + 2 T) over the samples: Ritter's shallow-water bound is Z <= 1 + 2 T, so a
/// positive value is a front faster than physics allows.
double ritter_excess(const std::vector<FrontPoint>& samples);

/// The gate-release shift commonly used in SPH comparisons (dT = 0.175).
inline constexpr double kGateReleaseShift = 0.175;

}  // namespace fluidcast::sph
