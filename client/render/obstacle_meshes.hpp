#pragma once
/// The scene's static obstacles (SceneInfo.obstacles) drawn as shaded triangle meshes, before the
/// fluid and under the depth test, by both renderers: the fluid is then hidden where it runs
/// behind them. Smooth normals (the area-weighted mean of the faces at each vertex), the
/// renderers' light, a matte clay colour so that the fluid stands out.

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gl/gl_object.hpp"
#include "gl/program.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::render {

class ObstacleMeshes {
 public:
  /// Builds the program; nullptr with `error` on failure.
  [[nodiscard]] static std::unique_ptr<ObstacleMeshes> create(std::string& error);

  /// Uploads the scene's meshes (replacing the previous scene's).
  void set_scene(const SceneInfoData& scene);
  /// Whether there is anything to draw.
  [[nodiscard]] bool empty() const { return index_count_ == 0; }
  [[nodiscard]] std::size_t triangles() const { return index_count_ / 3; }
  /// Draws them with depth writes; leaves the depth test enabled.
  void draw(const glm::mat4& view_projection, const glm::vec3& eye, const glm::vec3& light) const;

 private:
  explicit ObstacleMeshes(gl::Program program) : program_(std::move(program)) {}
  gl::Program program_;
  gl::VertexArray vao_;
  gl::Buffer vertices_, indices_;
  GLsizei index_count_ = 0;
};

/// Position and smooth normal per vertex, interleaved (x y z nx ny nz), for every mesh in turn;
/// `indices` gets the triangles with each mesh's vertices offset. Exposed for tests.
void obstacle_vertices(const std::vector<ObstacleMeshData>& meshes, std::vector<float>& vertices,
                       std::vector<std::uint32_t>& indices);

}  // namespace fluidcast::render
