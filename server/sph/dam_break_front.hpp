#pragma once
/// The dam-break front against Martin & Moyce 1952, shared by the accuracy tests, the scene
/// benchmark and the report: a column of width a at the domain's low-x corner collapses along +x;
/// the front Z = (x_front + dx / 2) / a is sampled against T = t sqrt(2 g / a) and compared with
/// the experiment's points after the usual gate-release shift dT. What "the front" is was fixed
/// before any validation run: tests/data/reference/README.md.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace fluidcast::sph {

struct FrontPoint {
  double T = 0, Z = 0;
};

/// The reference points of a "T,Z" CSV with one header line; empty when the file cannot be read.
std::vector<FrontPoint> read_front_reference(const std::string& path);

/// The reference data's folder in the source tree: source_dir/tests/data/reference.
std::string reference_dir(const std::string& source_dir);

/// One experiment's front series.
struct ReferenceSeries {
  std::string name;  ///< e.g. "Martin & Moyce 1952, a = 2.25 in"
  std::string file;  ///< the CSV's name in the reference folder
  std::vector<FrontPoint> points;
};

/// The three dam-break series of the reference folder (Martin & Moyce 1952 a = 2.25 in and
/// a = 1.125 in, Koshizuka & Oka 1996); a series whose file cannot be read has no points.
std::vector<ReferenceSeries> read_dam_break_references(const std::string& source_dir);

/// The front three ways, in the tank's x (the column's wall at x_wall): the leading edge of the
/// connected fluid (the definition the gates use), the farthest particle and the 98th
/// percentile of the particles' x (printed beside it, so the definition's weight shows).
struct FrontMeasures {
  double leading_edge = 0, farthest = 0, p98 = 0;
};

/// Each particle is fluid of volume dx^3 spread evenly over [x - dx/2, x + dx/2]; h(x), the
/// fluid's height averaged across a tank `width` wide, is that volume per unit length divided by
/// the width. The leading edge is the first x past x_wall at which h(x) falls below dx (found on
/// cells of dx / 16). Empty input gives x_wall everywhere.
FrontMeasures measure_front(std::span<const float> x, double x_wall, double spacing, double width);

/// The validation tank: the shipped dam break `dam_break` (its physics, solver and walls
/// unchanged) in a tank `length` long, at `particles_per_width` particles across the column's
/// width a, `depth_layers` particles deep (a quasi-2D slab between slip walls: the depth is not
/// a length of the flow). At a = 0.2 m, 3 m holds every reference point (Z < 15).
scene::Scene validation_tank(const scene::Scene& dam_break, int particles_per_width, double length = 3.0,
                             int depth_layers = 10);

/// The reference points a run of `scene` (a dam break of width a) compares: T >= t_min and the
/// experiment's front short of the far wall (Z < L / a).
double last_comparable_time(const std::vector<FrontPoint>& reference, const scene::Scene& scene, double width);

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
