#include "render/obstacle_meshes.hpp"

#include <cmath>

#include <glm/gtc/type_ptr.hpp>

#include "render/render_util.hpp"

namespace fluidcast::embedded {
extern const unsigned char shader_surface_compute_vert[];
extern const unsigned char shader_surface_frag[];
}  // namespace fluidcast::embedded

namespace fluidcast::render {

void obstacle_vertices(const std::vector<ObstacleMeshData>& meshes, std::vector<float>& vertices,
                       std::vector<std::uint32_t>& indices) {
  vertices.clear();
  indices.clear();
  for (const auto& m : meshes) {
    const auto base = static_cast<std::uint32_t>(vertices.size() / 6);
    const std::size_t n = m.positions.size() / 3;
    std::vector<glm::vec3> normals(n, glm::vec3(0.0f));
    const auto at = [&](std::uint32_t i) { return glm::vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]); };
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      const std::uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
      // The cross product's length is twice the area: an area-weighted sum.
      const glm::vec3 face = glm::cross(at(b) - at(a), at(c) - at(a));
      normals[a] += face;
      normals[b] += face;
      normals[c] += face;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const float length = glm::length(normals[i]);
      const glm::vec3 normal = length > 0.0f ? normals[i] / length : glm::vec3(0, 1, 0);
      vertices.insert(vertices.end(), {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2], normal.x,
                                       normal.y, normal.z});
    }
    for (const std::uint32_t i : m.indices) indices.push_back(base + i);
  }
}

std::unique_ptr<ObstacleMeshes> ObstacleMeshes::create(std::string& error) {
  const std::string_view header = "#version 450 core\n";
  auto built = gl::Program::build(
      {gl::ShaderStage{GL_VERTEX_SHADER, "surface_compute.vert", {header, shader_text(embedded::shader_surface_compute_vert)}},
       gl::ShaderStage{GL_FRAGMENT_SHADER, "surface.frag", {header, shader_text(embedded::shader_surface_frag)}}});
  if (!built.program) {
    error = built.error;
    return nullptr;
  }
  return std::unique_ptr<ObstacleMeshes>(new ObstacleMeshes(std::move(*built.program)));
}

void ObstacleMeshes::set_scene(const SceneInfoData& scene) {
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  obstacle_vertices(scene.obstacles, vertices, indices);
  index_count_ = static_cast<GLsizei>(indices.size());
  if (indices.empty()) return;
  // Fresh buffers: immutable storage cannot be resized.
  vertices_ = gl::Buffer();
  indices_ = gl::Buffer();
  vao_ = gl::VertexArray();
  glNamedBufferStorage(vertices_.name(), static_cast<GLsizeiptr>(vertices.size() * sizeof(float)), vertices.data(), 0);
  glNamedBufferStorage(indices_.name(), static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)), indices.data(), 0);
  glVertexArrayVertexBuffer(vao_.name(), 0, vertices_.name(), 0, 6 * sizeof(float));
  glVertexArrayElementBuffer(vao_.name(), indices_.name());
  glEnableVertexArrayAttrib(vao_.name(), 0);
  glEnableVertexArrayAttrib(vao_.name(), 1);
  glVertexArrayAttribFormat(vao_.name(), 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribFormat(vao_.name(), 1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float));
  glVertexArrayAttribBinding(vao_.name(), 0, 0);
  glVertexArrayAttribBinding(vao_.name(), 1, 0);
}

void ObstacleMeshes::draw(const glm::mat4& view_projection, const glm::vec3& eye, const glm::vec3& light) const {
  if (empty()) return;
  program_.use();
  glUniformMatrix4fv(program_.uniform("view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform3f(program_.uniform("camera_position"), eye.x, eye.y, eye.z);
  glUniform3f(program_.uniform("light_direction"), light.x, light.y, light.z);
  // Matte clay: the fluid's blue and its highlights stay the brightest things in view.
  glUniform3f(program_.uniform("material_colour"), 0.78f, 0.70f, 0.60f);
  glUniform1f(program_.uniform("material_ambient"), 0.3f);
  glUniform1f(program_.uniform("material_specular"), 0.08f);
  glUniform1f(program_.uniform("material_shininess"), 16.0f);
  glUniform1f(program_.uniform("reflectivity"), 0.0f);
  glUniform1i(program_.uniform("wireframe"), 0);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glBindVertexArray(vao_.name());
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

}  // namespace fluidcast::render
