#include "render/screen_space_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string_view>

#include <glm/gtc/type_ptr.hpp>

namespace fluidcast::embedded {
extern const unsigned char shader_screen_space_sphere_vert[];
extern const unsigned char shader_screen_space_ray[];
extern const unsigned char shader_screen_space_depth_frag[];
extern const unsigned char shader_screen_space_thickness_frag[];
extern const unsigned char shader_screen_space_quad_vert[];
extern const unsigned char shader_screen_space_smooth_frag[];
extern const unsigned char shader_screen_space_composite_frag[];
extern const unsigned char shader_box_vert[];
extern const unsigned char shader_box_frag[];
}  // namespace fluidcast::embedded

namespace fluidcast::render {


namespace {

std::string_view text(const unsigned char* bytes) { return reinterpret_cast<const char*>(bytes); }
constexpr std::string_view kHeader = "#version 450 core\n";

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

surface::FieldKind field_kind(wire::FieldFunction f) {
  switch (f) {
    case wire::FieldFunction::InverseSquare: return surface::FieldKind::inverse_square;
    case wire::FieldFunction::InverseLinear: return surface::FieldKind::inverse_linear;
    default: return surface::FieldKind::compact;
  }
}

}  // namespace

bool parse_depth_filter(const std::string& name, DepthFilter& out) {
  if (name == "narrow-range") out = DepthFilter::narrow_range;
  else if (name == "bilateral") out = DepthFilter::bilateral;
  else if (name == "none") out = DepthFilter::none;
  else return false;
  return true;
}

const char* depth_filter_name(DepthFilter filter) {
  switch (filter) {
    case DepthFilter::narrow_range: return "narrow-range";
    case DepthFilter::bilateral: return "bilateral";
    case DepthFilter::none: return "none";
  }
  return "?";
}

struct ScreenSpaceRenderer::Programs {
  gl::Program depth, thickness, smooth, composite, box;
};

std::unique_ptr<ScreenSpaceRenderer> ScreenSpaceRenderer::create(std::string& error) {
  using gl::ShaderStage;
  const auto sphere = ShaderStage{GL_VERTEX_SHADER, "screen_space_sphere.vert",
                                  {kHeader, text(embedded::shader_screen_space_sphere_vert)}};
  const auto quad = ShaderStage{GL_VERTEX_SHADER, "screen_space_quad.vert",
                                {kHeader, text(embedded::shader_screen_space_quad_vert)}};
  const auto with_ray = [&](const char* name, const unsigned char* source) {
    return ShaderStage{GL_FRAGMENT_SHADER, std::string("screen_space_ray.glsl + ") + name,
                       {kHeader, text(embedded::shader_screen_space_ray), text(source)}};
  };
  std::optional<gl::Program> built[5];
  const std::vector<ShaderStage> stages[5] = {
      {sphere, with_ray("screen_space_depth.frag", embedded::shader_screen_space_depth_frag)},
      {sphere, with_ray("screen_space_thickness.frag", embedded::shader_screen_space_thickness_frag)},
      {quad, ShaderStage{GL_FRAGMENT_SHADER, "screen_space_smooth.frag",
                         {kHeader, text(embedded::shader_screen_space_smooth_frag)}}},
      {quad, with_ray("screen_space_composite.frag", embedded::shader_screen_space_composite_frag)},
      {ShaderStage{GL_VERTEX_SHADER, "box.vert", {kHeader, text(embedded::shader_box_vert)}},
       ShaderStage{GL_FRAGMENT_SHADER, "box.frag", {kHeader, text(embedded::shader_box_frag)}}}};
  for (int i = 0; i < 5; ++i) {
    auto result = gl::Program::build(stages[i]);
    if (!result.program) {
      error = result.error;
      return nullptr;
    }
    built[i] = std::move(result.program);
  }
  auto programs = std::unique_ptr<Programs>(new Programs{std::move(*built[0]), std::move(*built[1]),
                                                         std::move(*built[2]), std::move(*built[3]),
                                                         std::move(*built[4])});
  return std::unique_ptr<ScreenSpaceRenderer>(new ScreenSpaceRenderer(std::move(programs)));
}

ScreenSpaceRenderer::ScreenSpaceRenderer(std::unique_ptr<Programs> programs) : programs_(std::move(programs)) {}
ScreenSpaceRenderer::~ScreenSpaceRenderer() = default;

void ScreenSpaceRenderer::set_scene(const SceneInfoData& scene) {
  scene_ = scene;
  field_.kind = field_kind(scene.field_function);
  if (scene.field_radius_scale > 0) field_.radius_scale = scene.field_radius_scale;
  iso_level_ = scene.iso_level;
}

float ScreenSpaceRenderer::drawn_radius(float r) const {
  const float surface = field_.lone_ball_surface_radius(r, iso_level_);
  return settings_.radius_scale * (surface > 0 ? surface : r);
}

void ScreenSpaceRenderer::update(const wire::Frame& frame) {
  const auto start = std::chrono::steady_clock::now();
  stats_ = ScreenSpaceStats{};
  stats_.sequence = frame.sequence();
  particles_.upload(frame);
  stats_.particles = particles_.count();
  stats_.upload_ms = ms_since(start);
  has_frame_ = true;
}

void ScreenSpaceRenderer::ensure_targets(int width, int height) {
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  const auto make = [&](gl::Texture& texture, GLenum format) {
    texture = gl::Texture(GL_TEXTURE_2D);
    glTextureStorage2D(texture.name(), 1, format, width, height);
    glTextureParameteri(texture.name(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(texture.name(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  };
  make(raw_depth_, GL_R32F);
  make(depth_buffer_, GL_DEPTH_COMPONENT32F);
  make(thickness_, GL_R32F);
  make(smoothed_[0], GL_R32F);
  make(smoothed_[1], GL_R32F);
  make(normals_, GL_RGBA32F);
  normal_depth_ = gl::Renderbuffer();
  glNamedRenderbufferStorage(normal_depth_.name(), GL_DEPTH_COMPONENT24, width, height);
  depth_fbo_ = gl::Framebuffer();
  glNamedFramebufferTexture(depth_fbo_.name(), GL_COLOR_ATTACHMENT0, raw_depth_.name(), 0);
  glNamedFramebufferTexture(depth_fbo_.name(), GL_DEPTH_ATTACHMENT, depth_buffer_.name(), 0);
  thickness_fbo_ = gl::Framebuffer();
  glNamedFramebufferTexture(thickness_fbo_.name(), GL_COLOR_ATTACHMENT0, thickness_.name(), 0);
  for (int i = 0; i < 2; ++i) {
    smooth_fbo_[i] = gl::Framebuffer();
    glNamedFramebufferTexture(smooth_fbo_[i].name(), GL_COLOR_ATTACHMENT0, smoothed_[i].name(), 0);
  }
  normal_fbo_ = gl::Framebuffer();
  glNamedFramebufferTexture(normal_fbo_.name(), GL_COLOR_ATTACHMENT0, normals_.name(), 0);
  glNamedFramebufferRenderbuffer(normal_fbo_.name(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, normal_depth_.name());
}

namespace {

void set_ray_uniforms(const gl::Program& p, const glm::mat4& projection, int width, int height) {
  const glm::mat4 inverse = glm::inverse(projection);
  glUniformMatrix4fv(p.uniform("inverse_projection"), 1, GL_FALSE, glm::value_ptr(inverse));
  glUniformMatrix4fv(p.uniform("projection"), 1, GL_FALSE, glm::value_ptr(projection));
  glUniform2f(p.uniform("viewport_size"), static_cast<float>(width), static_cast<float>(height));
}

}  // namespace

void ScreenSpaceRenderer::run_passes(const OrbitCamera& camera, int width, int height) {
  ensure_targets(width, height);
  const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
  const glm::mat4 projection = camera.projection(aspect), view = camera.view();
  const float zero[4] = {0, 0, 0, 0};
  const auto count = static_cast<GLsizei>(particles_.count());
  const float r = scene_.particle_radius > 0 ? scene_.particle_radius : 0.01f;
  const float drawn = drawn_radius(r);
  glViewport(0, 0, width, height);
  glBindVertexArray(empty_vao_.name());
  glEnable(GL_PROGRAM_POINT_SIZE);
  auto mark = std::chrono::steady_clock::now();
  const auto lap = [&](double& into) {
    if (!settings_.timed_passes) return;
    glFinish();
    into = ms_since(mark);
    mark = std::chrono::steady_clock::now();
  };

  const auto sphere_uniforms = [&](const gl::Program& p) {
    p.use();
    set_ray_uniforms(p, projection, width, height);
    glBindTextureUnit(0, particles_.texture());
    glUniform1i(p.uniform("metaball_texture"), 0);
    glUniform1i(p.uniform("metaball_width"), particles_.width());
    glUniform1i(p.uniform("metaball_q16"), particles_.q16() ? 1 : 0);
    const Box3f& b = particles_.q16_box();
    glUniform3f(p.uniform("q16_box_min"), b.min.x, b.min.y, b.min.z);
    glUniform3f(p.uniform("q16_box_size"), b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z);
    glUniform1f(p.uniform("q16_radius_scale"), particles_.q16_radius_scale());
    glUniformMatrix4fv(p.uniform("view"), 1, GL_FALSE, glm::value_ptr(view));
    glUniform1f(p.uniform("viewport_height"), static_cast<float>(height));
    // Per-particle radii scale the same way as the scene's.
    glUniform1f(p.uniform("radius_scale"), drawn / r);
  };

  // 1. depth of the nearest sphere
  glBindFramebuffer(GL_FRAMEBUFFER, depth_fbo_.name());
  glClearNamedFramebufferfv(depth_fbo_.name(), GL_COLOR, 0, zero);
  const float far = 1.0f;
  glClearNamedFramebufferfv(depth_fbo_.name(), GL_DEPTH, 0, &far);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  if (has_frame_ && count > 0) {
    sphere_uniforms(programs_->depth);
    glDrawArrays(GL_POINTS, 0, count);
  }
  glDisable(GL_DEPTH_TEST);
  lap(stats_.depth_ms);

  // 2. thickness, added up
  glBindFramebuffer(GL_FRAMEBUFFER, thickness_fbo_.name());
  glClearNamedFramebufferfv(thickness_fbo_.name(), GL_COLOR, 0, zero);
  if (has_frame_ && count > 0) {
    sphere_uniforms(programs_->thickness);
    // A particle stands for a cube of the particle spacing (the scene's radius, by default).
    const double sphere_volume = 4.0 / 3.0 * std::numbers::pi * double(drawn) * drawn * drawn;
    glUniform1f(programs_->thickness.uniform("volume_ratio"),
                static_cast<float>(double(r) * r * r / sphere_volume));
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glDrawArrays(GL_POINTS, 0, count);
    glDisable(GL_BLEND);
  }
  glDisable(GL_PROGRAM_POINT_SIZE);
  lap(stats_.thickness_ms);

  // 3. smoothing, x then y, ping-pong
  smoothed_index_ = -1;
  if (settings_.filter != DepthFilter::none && has_frame_ && count > 0) {
    const gl::Program& p = programs_->smooth;
    p.use();
    glUniform1f(p.uniform("world_radius"), drawn);
    glUniform1f(p.uniform("pixels_per_metre_at_unit_depth"), 0.5f * static_cast<float>(height) * projection[1][1]);
    glUniform1i(p.uniform("max_half_width"), std::max(1, settings_.max_half_width));
    glUniform1i(p.uniform("narrow_range"), settings_.filter == DepthFilter::narrow_range ? 1 : 0);
    glUniform1f(p.uniform("sigma_radii"), settings_.sigma_radii);
    glUniform1i(p.uniform("depth_in"), 0);
    GLuint source = raw_depth_.name();
    int target = 0;
    for (int pass = 0; pass < 2 * std::max(1, settings_.iterations); ++pass) {
      glBindFramebuffer(GL_FRAMEBUFFER, smooth_fbo_[target].name());
      glBindTextureUnit(0, source);
      glUniform2i(p.uniform("direction"), pass % 2 == 0 ? 1 : 0, pass % 2 == 0 ? 0 : 1);
      glDrawArrays(GL_TRIANGLES, 0, 3);
      source = smoothed_[target].name();
      smoothed_index_ = target;
      target = 1 - target;
    }
  }
  lap(stats_.smooth_ms);
}

void ScreenSpaceRenderer::composite(const OrbitCamera& camera, int width, int height, bool normals) {
  const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
  const glm::mat4 projection = camera.projection(aspect), view = camera.view();
  const gl::Program& p = programs_->composite;
  p.use();
  set_ray_uniforms(p, projection, width, height);
  const glm::mat4 inverse_view = glm::inverse(view);
  glUniformMatrix4fv(p.uniform("inverse_view"), 1, GL_FALSE, glm::value_ptr(inverse_view));
  const glm::vec3 light = glm::normalize(glm::vec3(0.4f, 1.0f, 0.6f));  // the metaball pipeline's
  glUniform3f(p.uniform("light_direction"), light.x, light.y, light.z);
  const Material& m = settings_.material;
  glUniform3f(p.uniform("material_colour"), m.colour.r, m.colour.g, m.colour.b);
  glUniform1f(p.uniform("material_ambient"), m.ambient);
  glUniform1f(p.uniform("material_specular"), m.specular);
  glUniform1f(p.uniform("material_shininess"), m.shininess);
  glUniform3f(p.uniform("background"), settings_.background.r, settings_.background.g, settings_.background.b);
  glUniform1f(p.uniform("absorption"), settings_.absorption);
  glUniform1i(p.uniform("output_normals"), normals ? 1 : 0);
  glBindTextureUnit(0, smoothed_index_ >= 0 ? smoothed_[smoothed_index_].name() : raw_depth_.name());
  glBindTextureUnit(1, thickness_.name());
  glUniform1i(p.uniform("depth_in"), 0);
  glUniform1i(p.uniform("thickness_in"), 1);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glBindVertexArray(empty_vao_.name());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthFunc(GL_LESS);
}

void ScreenSpaceRenderer::draw(const OrbitCamera& camera, int width, int height) {
  const auto start = std::chrono::steady_clock::now();
  last_camera_ = camera;
  GLint target = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
  run_passes(camera, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(target));
  glViewport(0, 0, width, height);
  glClearColor(settings_.background.r, settings_.background.g, settings_.background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const auto composite_start = std::chrono::steady_clock::now();
  if (has_frame_ && particles_.count() > 0) composite(camera, width, height, false);
  if (settings_.timed_passes) {
    glFinish();
    stats_.composite_ms = ms_since(composite_start);
  }
  if (settings_.draw_box) {
    const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
    const glm::mat4 view_projection = camera.projection(aspect) * camera.view();
    const gl::Program& box = programs_->box;
    box.use();
    glUniformMatrix4fv(box.uniform("view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
    const Box3f& d = scene_.domain;
    glUniform3f(box.uniform("box_min"), d.min.x, d.min.y, d.min.z);
    glUniform3f(box.uniform("box_max"), d.max.x, d.max.y, d.max.z);
    glUniform3f(box.uniform("line_colour"), 0.65f, 0.65f, 0.7f);
    glEnable(GL_DEPTH_TEST);
    glBindVertexArray(empty_vao_.name());
    glDrawArrays(GL_LINES, 0, 24);
  }
  glDisable(GL_DEPTH_TEST);
  glBindVertexArray(0);
  glFinish();
  stats_.draw_ms = ms_since(start);
}

std::vector<float> ScreenSpaceRenderer::read(GLuint texture, int channels) const {
  std::vector<float> out(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) *
                         static_cast<std::size_t>(channels));
  if (out.empty()) return out;
  glGetTextureImage(texture, 0, channels == 1 ? GL_RED : GL_RGBA, GL_FLOAT,
                    static_cast<GLsizei>(out.size() * sizeof(float)), out.data());
  return out;
}

std::vector<float> ScreenSpaceRenderer::read_raw_depth() const { return read(raw_depth_.name(), 1); }
std::vector<float> ScreenSpaceRenderer::read_smoothed_depth() const {
  return read(smoothed_index_ >= 0 ? smoothed_[smoothed_index_].name() : raw_depth_.name(), 1);
}
std::vector<float> ScreenSpaceRenderer::read_thickness() const { return read(thickness_.name(), 1); }

std::vector<float> ScreenSpaceRenderer::read_normals() {
  std::vector<float> out;
  if (width_ == 0) return out;
  // The composite pass once more, into a float target, writing normals instead of colours.
  // With the last draw's camera.
  const float zero[4] = {0, 0, 0, 0};
  const float far = 1.0f;
  GLint previous = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_FRAMEBUFFER, normal_fbo_.name());
  glClearNamedFramebufferfv(normal_fbo_.name(), GL_COLOR, 0, zero);
  glClearNamedFramebufferfv(normal_fbo_.name(), GL_DEPTH, 0, &far);
  glViewport(0, 0, width_, height_);
  if (has_frame_ && particles_.count() > 0) composite(last_camera_, width_, height_, true);
  glDisable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  const auto rgba = read(normals_.name(), 4);
  out.resize(rgba.size() / 4 * 3);
  for (std::size_t i = 0; i < rgba.size() / 4; ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + static_cast<std::size_t>(c)] = rgba[4 * i + static_cast<std::size_t>(c)];
  return out;
}

}  // namespace fluidcast::render
