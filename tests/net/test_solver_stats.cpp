// The solver's figures in the server's stats: the live source counts them per frame, the stats
// line and its JSON carry them (solver, steps per frame, iterations, density error, unconverged
// solves, the guards' repairs), the frame carries its repairs on the wire, and --strict stops.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "net/server_stats.hpp"
#include "sources/live_source.hpp"

namespace fluidcast {
namespace {

scene::Scene small_dfsph_column() {
  auto s = scene::load_scene("dam_break");
  s.particle_spacing = 0.04f;  // 250 particles
  return s;
}

TEST(SolverStats, LiveSourceCountsEachFramesSolves) {
  sources::LiveSource source(small_dfsph_column(), {});
  const auto before = source.solver_counters();
  ASSERT_TRUE(before.has_value());
  EXPECT_EQ(before->solver, "dfsph");
  EXPECT_EQ(before->frames, 0u);
  for (std::uint64_t k = 1; k <= 3; ++k) (void)source.next_frame({k, false});
  const auto after = source.solver_counters();
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->frames, 3u);
  EXPECT_EQ(after->substeps, source.solver().totals().substeps);
  EXPECT_GE(after->substeps, 3u);
  // At least the scene's minimum of two density iterations and one divergence iteration per step.
  EXPECT_GE(after->density_iterations, 2 * after->substeps);
  EXPECT_GE(after->divergence_iterations, after->substeps);
  EXPECT_EQ(after->unconverged_solves, 0u);
  EXPECT_GT(after->compression_sum, 0.0);

  auto wcsph_scene = small_dfsph_column();
  wcsph_scene.solver = scene::SolverKind::Wcsph;
  sources::LiveSource wcsph(wcsph_scene, {});
  (void)wcsph.next_frame({1, false});
  EXPECT_EQ(wcsph.solver_counters()->solver, "wcsph");
  EXPECT_EQ(wcsph.solver_counters()->density_iterations, 0u);
  EXPECT_GT(wcsph.solver_counters()->substeps, 0u);
}

// A WCSPH dam break whose speed limit (5 cm/s) the falling column passes in its first frame.
scene::Scene speed_limited_column() {
  auto s = small_dfsph_column();
  s.solver = scene::SolverKind::Wcsph;
  s.time_stepping.speed_limit = 0.05f;
  return s;
}

TEST(SolverStats, RepairsAreCountedAndMarkedOnTheFrame) {
  sources::LiveSource source(speed_limited_column(), {});
  const auto frame = source.next_frame({1, false});
  const auto& stats = source.solver().last_frame_stats();
  ASSERT_GT(stats.repairs.speed_limited, 0u) << "the set-up must trip the speed limit";
  EXPECT_EQ(source.solver_counters()->speed_limited, stats.repairs.speed_limited);
  EXPECT_EQ(source.solver_counters()->non_finite, 0u);
  // The frame says so on the wire, with the frame's own counts.
  const auto* message = message_root(frame.plain->bytes());
  const auto* repairs = message->payload_as_Frame()->repairs();
  ASSERT_NE(repairs, nullptr);
  EXPECT_EQ(repairs->speed_limited(), stats.repairs.speed_limited);
  EXPECT_EQ(repairs->non_finite(), 0u);
  // A frame without events carries no repairs field. (Each count, not eventful(), which the
  // wire's marking is built from: a definition that lost a term would hide it from both.)
  sources::LiveSource calm(small_dfsph_column(), {});
  const auto calm_frame = calm.next_frame({1, false});
  const auto& calm_stats = calm.solver().last_frame_stats();
  ASSERT_EQ(calm_stats.repairs.speed_limited, 0u);
  ASSERT_EQ(calm_stats.repairs.non_finite, 0u);
  ASSERT_EQ(calm_stats.repairs.positions_clamped, 0u);
  ASSERT_EQ(calm_stats.unconverged_solves, 0);
  EXPECT_EQ(message_root(calm_frame.plain->bytes())->payload_as_Frame()->repairs(), nullptr);
}

// eventful() (what --strict stops at) against its contract, "a repair or an unconverged solve",
// one event at a time: each alone makes a frame eventful, none leaves it calm.
TEST(SolverStats, EachRepairAndAnUnconvergedSolveAloneMakeAFrameEventful) {
  using Stats = sph::Solver::FrameStats;
  EXPECT_FALSE(Stats{}.eventful());
  Stats limited;
  limited.repairs.speed_limited = 1;
  EXPECT_TRUE(limited.eventful());
  Stats lost;
  lost.repairs.non_finite = 1;
  EXPECT_TRUE(lost.eventful());
  Stats clamped;
  clamped.repairs.positions_clamped = 1;
  EXPECT_TRUE(clamped.eventful());
  Stats unconverged;
  unconverged.unconverged_solves = 1;
  EXPECT_TRUE(unconverged.eventful());
  // Work that is not an event: steps, iterations, errors, compression.
  Stats busy;
  busy.substeps = 9;
  busy.density_iterations = busy.divergence_iterations = busy.viscosity_iterations = 50;
  busy.density_error = busy.divergence_error = busy.mean_compression = 0.5;
  busy.max_speed = 99;
  EXPECT_FALSE(busy.eventful());
}

TEST(SolverStats, StrictStopsAtTheFirstEventAndNamesIt) {
  sources::LiveSourceOptions options;
  options.strict = true;
  sources::LiveSource source(speed_limited_column(), options);
  try {
    (void)source.next_frame({1, false});
    FAIL() << "--strict streamed a frame with repairs";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("frame 1 "), std::string::npos) << what;
    EXPECT_NE(what.find("speeds cut to the speed limit"), std::string::npos) << what;
  }
  // Without events strict mode streams as usual.
  sources::LiveSource calm(small_dfsph_column(), options);
  EXPECT_NO_THROW((void)calm.next_frame({1, false}));
}

TEST(SolverStats, TheStatsLineAndJsonCarryTheSolver) {
  net::StatsInterval s;
  s.solver = "dfsph";
  s.steps_per_frame = 4.5;
  s.density_iterations = 2.75;
  s.divergence_iterations = 1.25;
  s.density_error_percent = 0.0081;
  s.unconverged_solves = 3;
  s.error_limited_steps = 9;
  s.positions_clamped = 2;
  s.speed_limited = 7;
  s.non_finite = 5;
  s.positions_clamped_total = 12;
  const std::string line = net::ServerStats::format_line(s);
  EXPECT_NE(line.find("repairs: speed-limited 7, NaN 5, wall clamps 2"), std::string::npos) << line;
  EXPECT_NE(line.find("dfsph 4.5 steps/frame (9 shortened by the density error)"), std::string::npos) << line;
  EXPECT_NE(line.find("2.75 density + 1.25 divergence"), std::string::npos) << line;
  EXPECT_NE(line.find("unconverged solves 3"), std::string::npos) << line;
  const auto j = nlohmann::json::parse(net::ServerStats::to_json_line(s));
  EXPECT_EQ(j.at("solver"), "dfsph");
  EXPECT_DOUBLE_EQ(j.at("steps_per_frame").get<double>(), 4.5);
  EXPECT_DOUBLE_EQ(j.at("density_iterations_per_step").get<double>(), 2.75);
  EXPECT_DOUBLE_EQ(j.at("density_error_percent").get<double>(), 0.0081);
  EXPECT_EQ(j.at("unconverged_solves").get<int>(), 3);
  EXPECT_EQ(j.at("error_limited_steps").get<int>(), 9);
  EXPECT_EQ(j.at("wall_clamps").get<int>(), 2);
  EXPECT_EQ(j.at("wall_clamps_total").get<int>(), 12);
  EXPECT_EQ(j.at("speed_limited").get<int>(), 7);
  EXPECT_EQ(j.at("non_finite").get<int>(), 5);
  // A source that does not simulate adds nothing.
  const auto plain = nlohmann::json::parse(net::ServerStats::to_json_line(net::StatsInterval{}));
  EXPECT_FALSE(plain.contains("solver"));
}

}  // namespace
}  // namespace fluidcast
