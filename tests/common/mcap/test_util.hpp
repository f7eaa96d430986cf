#pragma once
// Helpers shared by the MCAP tests: synthetic frames and scratch files.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mcap/compression.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::mcap::testing {

/// A frame of `n` particles on a helix whose shape depends on `sequence` (so frames differ).
inline SharedBuffer make_frame(std::uint64_t sequence, double sim_time, std::size_t n) {
  std::vector<wire::Particle> particles;
  particles.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float a = static_cast<float>(i) * 0.1f + static_cast<float>(sequence) * 0.01f;
    particles.emplace_back(0.5f + 0.4f * std::cos(a), static_cast<float>(i) / static_cast<float>(n), 0.5f + 0.4f * std::sin(a), 0.01f);
  }
  return encode_frame(FrameHeader{sequence, sim_time, 1'000'000'000 + static_cast<std::int64_t>(sequence) * 1000}, particles);
}

/// Test names for compression-parameterised suites.
inline std::string compression_param_name(const ::testing::TestParamInfo<Compression>& p) {
  return p.param == Compression::none ? "none" : std::string(compression_name(p.param));
}

inline SceneInfoData make_scene() {
  SceneInfoData s;
  s.domain = Box3f{{0, 0, 0}, {1, 2, 1}};
  s.particle_count = 200;
  s.particle_radius = 0.01f;
  s.scene_name = "test_helix";
  s.frame_rate = 60;
  return s;
}

/// A fresh path in the test's scratch directory.
inline std::filesystem::path scratch(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string dir_name = std::string(info->test_suite_name()) + "_" + info->name();
  for (auto& c : dir_name) if (c == '/') c = '_';
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-scratch" / dir_name;
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::filesystem::remove(p);
  return p;
}

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace fluidcast::mcap::testing
