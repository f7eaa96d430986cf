#include "sources/recorder_sink.hpp"

namespace fluidcast::sources {

RecorderSink::RecorderSink(const std::filesystem::path& path, const SceneInfoData& scene,
                           RecorderOptions options)
    : recorder_(path, scene, options) {}

void RecorderSink::on_frame(const net::EncodedFrame& frame) {
  // Blocks while the recorder's queue is full: that is the back-pressure the stats report.
  (void)recorder_.push(frame.plain, frame.sim_time, wall_clock_ns());
}

}  // namespace fluidcast::sources
