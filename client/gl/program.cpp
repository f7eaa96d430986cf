#include "gl/program.hpp"

#include <utility>

namespace fluidcast::gl {

namespace {

std::string shader_log(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
  glGetShaderInfoLog(shader, length, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

std::string program_log(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
  glGetProgramInfoLog(program, length, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

}  // namespace

ProgramBuildResult Program::build(const std::vector<ShaderStage>& stages,
                                    const std::vector<const char*>& feedback_varyings) {
  ProgramBuildResult result;
  const GLuint program = glCreateProgram();
  std::vector<GLuint> shaders;
  std::string names;
  for (const ShaderStage& stage : stages) {
    const GLuint shader = glCreateShader(stage.type);
    std::vector<const GLchar*> pieces;
    std::vector<GLint> lengths;
    for (std::string_view piece : stage.sources) {
      pieces.push_back(piece.data());
      lengths.push_back(static_cast<GLint>(piece.size()));
    }
    glShaderSource(shader, static_cast<GLsizei>(pieces.size()), pieces.data(), lengths.data());
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
      result.error = stage.file_name + ": compile error:\n" + shader_log(shader);
      glDeleteShader(shader);
      for (GLuint s : shaders) glDeleteShader(s);
      glDeleteProgram(program);
      return result;
    }
    glAttachShader(program, shader);
    shaders.push_back(shader);
    names += (names.empty() ? "" : " + ") + stage.file_name;
  }
  if (!feedback_varyings.empty()) {
    glTransformFeedbackVaryings(program, static_cast<GLsizei>(feedback_varyings.size()),
                                feedback_varyings.data(), GL_INTERLEAVED_ATTRIBS);
  }
  glLinkProgram(program);
  for (GLuint s : shaders) {
    glDetachShader(program, s);
    glDeleteShader(s);
  }
  GLint linked = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) {
    result.error = names + ": link error:\n" + program_log(program);
    glDeleteProgram(program);
    return result;
  }
  result.program = Program(program);
  return result;
}

Program::~Program() {
  if (name_ != 0) glDeleteProgram(name_);
}

Program::Program(Program&& other) noexcept : name_(std::exchange(other.name_, 0)) {}

Program& Program::operator=(Program&& other) noexcept {
  if (this != &other) {
    if (name_ != 0) glDeleteProgram(name_);
    name_ = std::exchange(other.name_, 0);
  }
  return *this;
}

}  // namespace fluidcast::gl
