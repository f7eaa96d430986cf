#pragma once
/// Small helpers the renderers share: embedded shader text, wall-clock milliseconds, the wire's
/// field function as the surface library's.

#include <chrono>
#include <string_view>

#include "fluidcast/fluidcast_generated.h"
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

}  // namespace fluidcast::render
