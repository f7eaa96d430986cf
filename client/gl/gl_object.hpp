#pragma once
/// Move-only owners of GL object names, created with the DSA glCreate* calls and deleted in the
/// destructor. A moved-from object holds name 0 (which GL ignores on delete).

#include <glad/gl.h>

#include <utility>

namespace fluidcast::gl {

/// Owns one GL object name; `Kind` supplies static create(GLuint&) and destroy(GLuint).
template <typename Kind>
class GlObject {
 public:
  /// Creates a fresh object.
  GlObject() { Kind::create(name_); }
  ~GlObject() { reset(); }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  GlObject(GlObject&& other) noexcept : name_(std::exchange(other.name_, 0)) {}
  GlObject& operator=(GlObject&& other) noexcept {
    if (this != &other) {
      reset();
      name_ = std::exchange(other.name_, 0);
    }
    return *this;
  }
  /// The GL name (0 after a move).
  [[nodiscard]] GLuint name() const { return name_; }

 private:
  void reset() {
    if (name_ != 0) Kind::destroy(name_);
    name_ = 0;
  }
  GLuint name_ = 0;
};

/// Creation and deletion for each object kind.
namespace kinds {
struct BufferKind {
  static void create(GLuint& n) { glCreateBuffers(1, &n); }
  static void destroy(GLuint n) { glDeleteBuffers(1, &n); }
};
struct VertexArrayKind {
  static void create(GLuint& n) { glCreateVertexArrays(1, &n); }
  static void destroy(GLuint n) { glDeleteVertexArrays(1, &n); }
};
struct FramebufferKind {
  static void create(GLuint& n) { glCreateFramebuffers(1, &n); }
  static void destroy(GLuint n) { glDeleteFramebuffers(1, &n); }
};
struct RenderbufferKind {
  static void create(GLuint& n) { glCreateRenderbuffers(1, &n); }
  static void destroy(GLuint n) { glDeleteRenderbuffers(1, &n); }
};
struct TimeQueryKind {
  static void create(GLuint& n) { glCreateQueries(GL_TIME_ELAPSED, 1, &n); }
  static void destroy(GLuint n) { glDeleteQueries(1, &n); }
};
struct PrimitivesQueryKind {
  static void create(GLuint& n) { glCreateQueries(GL_PRIMITIVES_GENERATED, 1, &n); }
  static void destroy(GLuint n) { glDeleteQueries(1, &n); }
};
}  // namespace kinds

/// A buffer object.
using Buffer = GlObject<kinds::BufferKind>;
/// A vertex array object.
using VertexArray = GlObject<kinds::VertexArrayKind>;
/// A framebuffer object.
using Framebuffer = GlObject<kinds::FramebufferKind>;
/// A renderbuffer object.
using Renderbuffer = GlObject<kinds::RenderbufferKind>;
/// A GL_TIME_ELAPSED query.
using TimeQuery = GlObject<kinds::TimeQueryKind>;
/// A GL_PRIMITIVES_GENERATED query.
using PrimitivesQuery = GlObject<kinds::PrimitivesQueryKind>;

/// A texture of a fixed target (GL_TEXTURE_2D, GL_TEXTURE_3D, ...), move-only.
class Texture {
 public:
  /// Creates a texture name for `target`.
  explicit Texture(GLenum target) { glCreateTextures(target, 1, &name_); }
  ~Texture() {
    if (name_ != 0) glDeleteTextures(1, &name_);
  }
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;
  Texture(Texture&& other) noexcept : name_(std::exchange(other.name_, 0)) {}
  Texture& operator=(Texture&& other) noexcept {
    if (this != &other) {
      if (name_ != 0) glDeleteTextures(1, &name_);
      name_ = std::exchange(other.name_, 0);
    }
    return *this;
  }
  /// The GL name (0 after a move).
  [[nodiscard]] GLuint name() const { return name_; }

 private:
  GLuint name_ = 0;
};

/// A fence (glFenceSync), move-only; empty until set().
class Sync {
 public:
  Sync() = default;
  ~Sync() { reset(); }
  Sync(const Sync&) = delete;
  Sync& operator=(const Sync&) = delete;
  Sync(Sync&& other) noexcept : sync_(std::exchange(other.sync_, nullptr)) {}
  Sync& operator=(Sync&& other) noexcept {
    if (this != &other) {
      reset();
      sync_ = std::exchange(other.sync_, nullptr);
    }
    return *this;
  }
  /// A new fence after the commands issued so far.
  void set() {
    reset();
    sync_ = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  }
  /// Blocks until those commands are done (at once when none was set), then forgets the fence.
  void wait() {
    if (sync_ == nullptr) return;
    GLenum result = GL_TIMEOUT_EXPIRED;
    while (result == GL_TIMEOUT_EXPIRED) {
      result = glClientWaitSync(sync_, GL_SYNC_FLUSH_COMMANDS_BIT, 1'000'000'000);  // 1 s, again
    }
    reset();
  }
  void reset() {
    if (sync_ != nullptr) glDeleteSync(sync_);
    sync_ = nullptr;
  }

 private:
  GLsync sync_ = nullptr;
};

}  // namespace fluidcast::gl
