#pragma once
/// Small helpers the renderers share: embedded shader text, wall-clock milliseconds, the wire's
/// field function as the surface library's, option names to enums, the domain's outline.

#include <chrono>
#include <initializer_list>
#include <string>
#include <string_view>

#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "fluidcast/fluidcast_generated.h"
#include "gl/program.hpp"
#include "protocol/messages.hpp"
#include "surface/field_function.hpp"

namespace fluidcast::render {

/// An embedded shader file (fluidcast_embed: NUL-terminated) as text.
inline std::string_view shader_text(const unsigned char* bytes) { return reinterpret_cast<const char*>(bytes); }

inline double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

inline surface::FieldKind to_field_kind(wire::FieldFunction f) {
  switch (f) {
    case wire::FieldFunction::InverseSquare: return surface::FieldKind::inverse_square;
    case wire::FieldFunction::InverseLinear: return surface::FieldKind::inverse_linear;
    default: return surface::FieldKind::compact;
  }
}

/// Sets `out` to the value among `values` whose name (name_of) is `name`; false when none is.
template <typename Enum>
bool parse_by_name(const std::string& name, std::initializer_list<Enum> values, const char* (*name_of)(Enum), Enum& out) {
  for (const Enum value : values) {
    if (name == name_of(value)) {
      out = value;
      return true;
    }
  }
  return false;
}

/// Draws the domain's outline with a box.vert / box.frag program (24 line ends from gl_VertexID,
/// `empty_vao`: a vertex array with no attributes), under the depth test as it stands.
inline void draw_box_outline(const gl::Program& box, const glm::mat4& view_projection, const Box3f& d,
                             GLuint empty_vao) {
  box.use();
  glUniformMatrix4fv(box.uniform("view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform3f(box.uniform("box_min"), d.min.x, d.min.y, d.min.z);
  glUniform3f(box.uniform("box_max"), d.max.x, d.max.y, d.max.z);
  glUniform3f(box.uniform("line_colour"), 0.65f, 0.65f, 0.7f);
  glBindVertexArray(empty_vao);
  glDrawArrays(GL_LINES, 0, 24);
}

}  // namespace fluidcast::render
