#pragma once
/// A linked GLSL program. Built only through Program::build, which compiles and links or returns
/// the driver's log with the shader's file name, so a broken program is never used.

#include <glad/gl.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fluidcast::gl {

/// One shader stage: its type, a name for messages (the .glsl file) and source pieces that are
/// concatenated in order (version line, shared functions, the stage's own file).
struct ShaderStage {
  GLenum type = GL_VERTEX_SHADER;
  std::string file_name;
  std::vector<std::string_view> sources;
};

struct ProgramBuildResult;

/// A move-only, successfully linked program.
class Program {
 public:
  /// Compiles every stage and links them; `feedback_varyings` are captured interleaved.
  [[nodiscard]] static ProgramBuildResult build(const std::vector<ShaderStage>& stages,
                                         const std::vector<const char*>& feedback_varyings = {});

  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  Program(Program&& other) noexcept;
  Program& operator=(Program&& other) noexcept;

  /// The GL name.
  [[nodiscard]] GLuint name() const { return name_; }
  /// Makes it current.
  void use() const { glUseProgram(name_); }
  /// Location of a uniform (-1 when the compiler removed it).
  [[nodiscard]] GLint uniform(const char* uniform_name) const { return glGetUniformLocation(name_, uniform_name); }

 private:
  explicit Program(GLuint name) : name_(name) {}
  GLuint name_ = 0;
};

/// Result of Program::build: a program, or the error text naming the file and carrying the log.
struct ProgramBuildResult {
  std::optional<Program> program;
  std::string error;
};

}  // namespace fluidcast::gl
