#include "render/screen_space_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string_view>

#include <glm/gtc/type_ptr.hpp>

#include "render/render_util.hpp"

namespace fluidcast::embedded {
extern const unsigned char shader_screen_space_sphere_vert[];
extern const unsigned char shader_screen_space_ray[];
extern const unsigned char shader_screen_space_particles_frag[];
extern const unsigned char shader_screen_space_quad_vert[];
extern const unsigned char shader_screen_space_smooth_frag[];
extern const unsigned char shader_screen_space_composite_frag[];
extern const unsigned char shader_box_vert[];
extern const unsigned char shader_box_frag[];
}  // namespace fluidcast::embedded

namespace fluidcast::render {


namespace {

constexpr std::string_view kHeader = "#version 450 core\n";

}  // namespace

bool parse_depth_filter(const std::string& name, DepthFilter& out) {
  return parse_by_name(name, {DepthFilter::narrow_range, DepthFilter::bilateral, DepthFilter::none}, depth_filter_name,
                       out);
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
  gl::Program particles, smooth, composite, box;
};

std::unique_ptr<ScreenSpaceRenderer> ScreenSpaceRenderer::create(std::string& error) {
  using gl::ShaderStage;
  const auto sphere = ShaderStage{GL_VERTEX_SHADER, "screen_space_sphere.vert",
                                  {kHeader, shader_text(embedded::shader_screen_space_sphere_vert)}};
  const auto quad = ShaderStage{GL_VERTEX_SHADER, "screen_space_quad.vert",
                                {kHeader, shader_text(embedded::shader_screen_space_quad_vert)}};
  const auto with_ray = [&](const char* name, const unsigned char* source) {
    return ShaderStage{GL_FRAGMENT_SHADER, std::string("screen_space_ray.glsl + ") + name,
                       {kHeader, shader_text(embedded::shader_screen_space_ray), shader_text(source)}};
  };
  std::optional<gl::Program> built[4];
  const std::vector<ShaderStage> stages[4] = {
      {sphere, with_ray("screen_space_particles.frag", embedded::shader_screen_space_particles_frag)},
      {quad, with_ray("screen_space_smooth.frag", embedded::shader_screen_space_smooth_frag)},
      {quad, with_ray("screen_space_composite.frag", embedded::shader_screen_space_composite_frag)},
      {ShaderStage{GL_VERTEX_SHADER, "box.vert", {kHeader, shader_text(embedded::shader_box_vert)}},
       ShaderStage{GL_FRAGMENT_SHADER, "box.frag", {kHeader, shader_text(embedded::shader_box_frag)}}}};
  for (int i = 0; i < 4; ++i) {
    auto result = gl::Program::build(stages[i]);
    if (!result.program) {
      error = result.error;
      return nullptr;
    }
    built[i] = std::move(result.program);
  }
  auto programs = std::unique_ptr<Programs>(
      new Programs{std::move(*built[0]), std::move(*built[1]), std::move(*built[2]), std::move(*built[3])});
  const auto* renderer_name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string_view name = renderer_name != nullptr ? renderer_name : "";
  const bool software = name.find("llvmpipe") != std::string_view::npos || name.find("softpipe") != std::string_view::npos;
  auto obstacles = ObstacleMeshes::create(error);
  if (!obstacles) return nullptr;
  std::unique_ptr<ScreenSpaceRenderer> self(new ScreenSpaceRenderer(std::move(programs), software));
  self->obstacles_ = std::move(obstacles);
  return self;
}

ScreenSpaceRenderer::ScreenSpaceRenderer(std::unique_ptr<Programs> programs, bool software_renderer)
    : programs_(std::move(programs)), software_renderer_(software_renderer) {}

ParticlePass ScreenSpaceRenderer::particle_pass() const {
  if (settings_.particle_pass != ParticlePass::automatic) return settings_.particle_pass;
  return software_renderer_ ? ParticlePass::cpu : ParticlePass::gl;
}
ScreenSpaceRenderer::~ScreenSpaceRenderer() = default;

void ScreenSpaceRenderer::set_scene(const SceneInfoData& scene) {
  scene_ = scene;
  obstacles_->set_scene(scene);
  settings_.material = material_of(scene.material);
  settings_.absorption = scene.material ? scene.material->absorption : ScreenSpaceSettings{}.absorption;
  field_.kind = to_field_kind(scene.field_function);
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
  // The bounding box, for the full-screen passes' scissor.
  bounds_min_ = glm::vec3(std::numeric_limits<float>::max());
  bounds_max_ = glm::vec3(std::numeric_limits<float>::lowest());
  max_radius_ = 0;
  centres_.clear();
  centres_.reserve(particles_.count());
  const auto grow = [&](float x, float y, float z, float radius) {
    centres_.emplace_back(x, y, z, radius);
    bounds_min_ = glm::min(bounds_min_, glm::vec3(x, y, z));
    bounds_max_ = glm::max(bounds_max_, glm::vec3(x, y, z));
    max_radius_ = std::max(max_radius_, radius);
  };
  if (particles_.q16()) {
    const Box3f& b = particles_.q16_box();
    const glm::vec3 lo{b.min.x, b.min.y, b.min.z}, size = glm::vec3{b.max.x, b.max.y, b.max.z} - lo;
    for (const auto* p : *frame.particles_q16()) {
      const glm::vec3 q = lo + glm::vec3(p->x(), p->y(), p->z()) / 65535.0f * size;
      grow(q.x, q.y, q.z, p->w() / 65535.0f * particles_.q16_radius_scale());
    }
  } else if (frame.particles() != nullptr) {
    for (const auto* p : *frame.particles()) grow(p->x(), p->y(), p->z(), p->radius());
  }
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
  particle_fbo_ = gl::Framebuffer();
  glNamedFramebufferTexture(particle_fbo_.name(), GL_COLOR_ATTACHMENT0, raw_depth_.name(), 0);
  glNamedFramebufferTexture(particle_fbo_.name(), GL_COLOR_ATTACHMENT1, thickness_.name(), 0);
  glNamedFramebufferTexture(particle_fbo_.name(), GL_DEPTH_ATTACHMENT, depth_buffer_.name(), 0);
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

std::array<int, 4> ScreenSpaceRenderer::screen_bounds(const glm::mat4& view_projection, int width, int height) const {
  const std::array<int, 4> all{0, 0, width, height};
  if (particles_.count() == 0) return {0, 0, 0, 0};
  const float pad = drawn_radius(max_radius_) + 1e-4f;
  const glm::vec3 lo = bounds_min_ - pad, hi = bounds_max_ + pad;
  float x0 = 1, y0 = 1, x1 = -1, y1 = -1;
  for (int c = 0; c < 8; ++c) {
    const glm::vec4 clip = view_projection * glm::vec4((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z, 1);
    if (clip.w <= 1e-6f) return all;  // reaches behind the camera
    const float x = clip.x / clip.w, y = clip.y / clip.w;
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
  // Two pixels more: the composite's differences read one pixel around each fluid pixel.
  const int px0 = std::clamp(static_cast<int>(std::floor((x0 * 0.5f + 0.5f) * static_cast<float>(width))) - 2, 0, width);
  const int py0 = std::clamp(static_cast<int>(std::floor((y0 * 0.5f + 0.5f) * static_cast<float>(height))) - 2, 0, height);
  const int px1 = std::clamp(static_cast<int>(std::ceil((x1 * 0.5f + 0.5f) * static_cast<float>(width))) + 2, 0, width);
  const int py1 = std::clamp(static_cast<int>(std::ceil((y1 * 0.5f + 0.5f) * static_cast<float>(height))) + 2, 0, height);
  return {px0, py0, std::max(0, px1 - px0), std::max(0, py1 - py0)};
}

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

  // 1. the particles: the nearest sphere's depth and the thickness
  glBindFramebuffer(GL_FRAMEBUFFER, particle_fbo_.name());
  glDisable(GL_DEPTH_TEST);
  if (has_frame_ && count > 0 && particle_pass() == ParticlePass::cpu) {
    splat_on_cpu(view, projection, width, height, drawn, r);  // writes both targets whole
  } else if (has_frame_ && count > 0) {
    clear_particle_targets();
    sphere_uniforms(programs_->particles);
    glUniform1f(programs_->particles.uniform("volume_ratio"), volume_ratio(drawn, r));
    // The depth: the depth test keeps the nearest. (One pass with a MIN blend on the depth
    // target would do both at once, but llvmpipe does not blend that target: measured, the
    // last sphere drawn won.)
    const GLenum depth_only[2] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    glNamedFramebufferDrawBuffers(particle_fbo_.name(), 2, depth_only);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDrawArrays(GL_POINTS, 0, count);
    glDisable(GL_DEPTH_TEST);
    // The thickness: every sphere, added up.
    const GLenum thickness_only[2] = {GL_NONE, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(particle_fbo_.name(), 2, thickness_only);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glDrawArrays(GL_POINTS, 0, count);
    glDisable(GL_BLEND);
  } else {
    clear_particle_targets();  // no fluid: what read_raw_depth() and read_thickness() show
  }
  glDisable(GL_PROGRAM_POINT_SIZE);
  lap(stats_.particles_ms);

  // 2. smoothing, x then y, ping-pong, inside the fluid's bounds (the targets are cleared whole:
  // the tests and the composite read them)
  scissor_ = screen_bounds(projection * view, width, height);
  const bool smoothing = settings_.filter != DepthFilter::none && has_frame_ && count > 0;
  // After the CPU particle pass the CPU's threads smooth too, and fill the target they use whole.
  const bool cpu_smoothing = smoothing && particle_pass() == ParticlePass::cpu && !settings_.smooth_on_gl;
  if (!cpu_smoothing)
    for (int i = 0; i < 2; ++i) glClearNamedFramebufferfv(smooth_fbo_[i].name(), GL_COLOR, 0, zero);
  glEnable(GL_SCISSOR_TEST);
  glScissor(scissor_[0], scissor_[1], scissor_[2], scissor_[3]);
  smoothed_index_ = -1;
  const float pixels_per_metre = 0.5f * static_cast<float>(height) * projection[1][1];
  if (cpu_smoothing) {
    smoothed_index_ = smooth_on_cpu(drawn, pixels_per_metre, width, height);
  } else if (smoothing) {
    const gl::Program& p = programs_->smooth;
    p.use();
    glUniform1f(p.uniform("world_radius"), drawn);
    glUniform1f(p.uniform("pixels_per_metre_at_unit_depth"), pixels_per_metre);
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
  glDisable(GL_SCISSOR_TEST);
  lap(stats_.smooth_ms);
}

void ScreenSpaceRenderer::clear_particle_targets() {
  const GLenum both[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glNamedFramebufferDrawBuffers(particle_fbo_.name(), 2, both);
  const float none[4] = {kNoFluid, 0, 0, 0}, zero[4] = {0, 0, 0, 0};
  const float far = 1.0f;
  glClearNamedFramebufferfv(particle_fbo_.name(), GL_COLOR, 0, none);
  glClearNamedFramebufferfv(particle_fbo_.name(), GL_COLOR, 1, zero);
  glClearNamedFramebufferfv(particle_fbo_.name(), GL_DEPTH, 0, &far);
}

float ScreenSpaceRenderer::volume_ratio(float drawn, float r) {
  // A particle stands for a cube of the particle spacing (the scene's radius, by default).
  const double sphere_volume = 4.0 / 3.0 * std::numbers::pi * double(drawn) * drawn * drawn;
  return static_cast<float>(double(r) * r * r / sphere_volume);
}

void ScreenSpaceRenderer::splat_on_cpu(const glm::mat4& view, const glm::mat4& projection, int width, int height,
                                       float drawn, float r) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  // The rays of screen_space_ray.glsl's eye_ray, once per projection and size.
  if (rays_width_ != width || rays_height_ != height || rays_for_ != projection) {
    for (auto& axis : rays_) axis.resize(pixels);
    const glm::mat4 inverse = glm::inverse(projection);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const glm::vec2 ndc{(static_cast<float>(x) + 0.5f) / static_cast<float>(width) * 2 - 1,
                            (static_cast<float>(y) + 0.5f) / static_cast<float>(height) * 2 - 1};
        const glm::vec4 e = inverse * glm::vec4(ndc, -1, 1);
        const glm::vec3 dir = glm::normalize(glm::vec3(e) / e.w);
        const std::size_t at = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
        rays_[0][at] = dir.x;
        rays_[1][at] = dir.y;
        rays_[2][at] = dir.z;
      }
    rays_for_ = projection;
    rays_width_ = width;
    rays_height_ = height;
  }
  cpu_depth_.assign(pixels, kNoFluid);
  cpu_thickness_.assign(pixels, 0.0f);
  const float scale = drawn / r;
  const float ratio = volume_ratio(drawn, r);
  const float half_w = 0.5f * static_cast<float>(width), half_h = 0.5f * static_cast<float>(height);
  constexpr float kSpanMargin = 0.01f;  // pixels
  // A symmetric perspective (clip x = P00 x, clip y = P11 y, w = -z, as OrbitCamera's): the
  // spheres' exact extents are known; any other projection takes the sprites' squares.
  const bool plain_perspective = projection[1][0] == 0 && projection[2][0] == 0 && projection[3][0] == 0 &&
                                 projection[0][1] == 0 && projection[2][1] == 0 && projection[3][1] == 0 &&
                                 projection[2][3] == -1 && projection[3][3] == 0;
  // Each particle projected once (in parallel), then listed in the bands of rows it covers.
  const auto n = static_cast<std::ptrdiff_t>(centres_.size());
  splats_.resize(centres_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const glm::vec4& p = centres_[static_cast<std::size_t>(i)];
    Splat& out = splats_[static_cast<std::size_t>(i)];
    out.centre = glm::vec3(view * glm::vec4(glm::vec3(p), 1.0f));
    const float radius = p.w * scale;
    out.y0 = 1;
    out.y1 = 0;  // empty unless it shows
    if (-out.centre.z <= radius) continue;  // the camera is inside (the sprites skip it too)
    out.cc = glm::dot(out.centre, out.centre) - radius * radius;
    if (plain_perspective) {
      // The sphere's exact extent: between the planes through the eye that touch it (for x
      // those holding the y axis: x / -z = (c D -+ R sqrt(c^2 + D^2 - R^2)) / (D^2 - R^2) with
      // D = -z of the centre), the pixels whose centres lie there. The margin covers the float
      // rounding of this bound (about 1e-6 of the viewport) against the rays' own; a centre that
      // close to the tangent plane grazes the sphere with no depth or thickness to speak of.
      const float depth = -out.centre.z, den = depth * depth - radius * radius;
      const auto span = [&](float c, float focal, float half, int size, int& first, int& last) {
        const float root = radius * std::sqrt(c * c + den);
        const float lo = (focal * (c * depth - root) / den + 1) * half, hi = (focal * (c * depth + root) / den + 1) * half;
        first = std::max(0, static_cast<int>(std::ceil(lo - 0.5f - kSpanMargin)));
        last = std::min(size - 1, static_cast<int>(std::floor(hi - 0.5f + kSpanMargin)));
      };
      span(out.centre.x, projection[0][0], half_w, width, out.x0, out.x1);
      span(out.centre.y, projection[1][1], half_h, height, out.y0, out.y1);
      continue;
    }
    const glm::vec4 clip = projection * glm::vec4(out.centre, 1.0f);
    // The sprite's square: the same size as the vertex shader's.
    const float size = 1.25f * static_cast<float>(height) * projection[1][1] * radius / -out.centre.z + 2.0f;
    const float cx = (clip.x / clip.w + 1) * half_w, cy = (clip.y / clip.w + 1) * half_h;
    out.x0 = std::max(0, static_cast<int>(std::floor(cx - 0.5f * size)));
    out.x1 = std::min(width - 1, static_cast<int>(std::ceil(cx + 0.5f * size)));
    out.y0 = std::max(0, static_cast<int>(std::floor(cy - 0.5f * size)));
    out.y1 = std::min(height - 1, static_cast<int>(std::ceil(cy + 0.5f * size)));
  }
  // Bands of rows, one task each: a band's particles in their order, so the sums are the same
  // for any thread count. Listed by a counting sort over fixed chunks of particles (each chunk
  // counts, then writes, its particles into each band's slice in chunk order).
  const int bands = std::max(1, std::min(height / 4, 128));
  constexpr int kChunks = 16;
  const auto ubands = static_cast<std::size_t>(bands);
  band_counts_.assign(ubands * kChunks, 0);
  const auto chunk_range = [&](int chunk) {
    const std::size_t count = splats_.size();
    return std::pair{count * static_cast<std::size_t>(chunk) / kChunks, count * static_cast<std::size_t>(chunk + 1) / kChunks};
  };
  // Calls visit(band, particle) for every band of rows each particle of `chunk` covers, in order.
  const auto for_each_band = [&](int chunk, auto&& visit) {
    const auto [begin, end] = chunk_range(chunk);
    for (std::size_t i = begin; i < end; ++i) {
      const Splat& sp = splats_[i];
      if (sp.y0 > sp.y1 || sp.x0 > sp.x1) continue;
      for (int band = sp.y0 * bands / height; band <= sp.y1 * bands / height; ++band)
        visit(static_cast<std::size_t>(band), static_cast<std::uint32_t>(i));
    }
  };
#pragma omp parallel for schedule(static)
  for (int chunk = 0; chunk < kChunks; ++chunk) {
    std::uint32_t* counts = band_counts_.data() + static_cast<std::size_t>(chunk) * ubands;
    for_each_band(chunk, [&](std::size_t band, std::uint32_t) { ++counts[band]; });
  }
  // Offsets band by band, chunk by chunk within a band.
  band_start_.assign(ubands + 1, 0);
  std::uint32_t total = 0;
  for (std::size_t band = 0; band < ubands; ++band) {
    band_start_[band] = total;
    for (std::size_t chunk = 0; chunk < kChunks; ++chunk) {
      const std::uint32_t c = band_counts_[chunk * ubands + band];
      band_counts_[chunk * ubands + band] = total;  // now this chunk's cursor in the band
      total += c;
    }
  }
  band_start_[ubands] = total;
  band_members_.resize(total);
#pragma omp parallel for schedule(static)
  for (int chunk = 0; chunk < kChunks; ++chunk) {
    std::uint32_t* cursor = band_counts_.data() + static_cast<std::size_t>(chunk) * ubands;
    for_each_band(chunk, [&](std::size_t band, std::uint32_t i) { band_members_[cursor[band]++] = i; });
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (int band = 0; band < bands; ++band) {
    const int row0 = (band * height + bands - 1) / bands, row1 = ((band + 1) * height + bands - 1) / bands;
    for (std::uint32_t m = band_start_[static_cast<std::size_t>(band)]; m < band_start_[static_cast<std::size_t>(band) + 1]; ++m) {
      const Splat& sp = splats_[band_members_[m]];
      const int y0 = std::max(row0, sp.y0), y1 = std::min(row1 - 1, sp.y1);
      for (int y = y0; y <= y1; ++y) {
        const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
        const float* rx = rays_[0].data() + row;
        const float* ry = rays_[1].data() + row;
        const float* rz = rays_[2].data() + row;
        float* depth = cpu_depth_.data() + row;
        float* thickness = cpu_thickness_.data() + row;
        const glm::vec3 c = sp.centre;
        // Without branches, so that the row vectorises: a missed ray adds nothing.
#pragma omp simd
        for (int x = sp.x0; x <= sp.x1; ++x) {
          const float b = rx[x] * c.x + ry[x] * c.y + rz[x] * c.z, disc = b * b - sp.cc;
          const bool hit = disc >= 0.0f;
          const float root = std::sqrt(hit ? disc : 0.0f);
          const float z = -((b - root) * rz[x]);
          depth[x] = hit ? std::min(depth[x], z) : depth[x];
          thickness[x] += hit ? 2 * root * ratio : 0.0f;
        }
      }
    }
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureSubImage2D(raw_depth_.name(), 0, 0, 0, width, height, GL_RED, GL_FLOAT, cpu_depth_.data());
  glTextureSubImage2D(thickness_.name(), 0, 0, 0, width, height, GL_RED, GL_FLOAT, cpu_thickness_.data());
}

int ScreenSpaceRenderer::smooth_on_cpu(float world_radius, float pixels_per_metre_at_unit_depth, int width,
                                       int height) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const int x0 = scissor_[0], y0 = scissor_[1], x1 = scissor_[0] + scissor_[2], y1 = scissor_[1] + scissor_[3];
  const bool narrow = settings_.filter == DepthFilter::narrow_range;
  const float sigma_radii = settings_.sigma_radii, range = world_radius;
  const int max_half_width = std::max(1, settings_.max_half_width);
  const auto is_fluid = [](float z) { return z > 0.0f && z < 1e29f; };
  for (auto& buffer : cpu_smoothed_) buffer.assign(pixels, 0.0f);
  const float* source = cpu_depth_.data();
  int target = 0;
  const int passes = 2 * std::max(1, settings_.iterations);
  for (int pass = 0; pass < passes; ++pass) {
    const bool along_x = pass % 2 == 0;
    float* out = cpu_smoothed_[target].data();
    // As screen_space_smooth.frag, in the same float operations, pixel by pixel; the Gaussian's
    // weights once per pixel for each |k| (the shader's exp of the same argument at -k and k).
#pragma omp parallel
    {
    std::vector<float> spatial(static_cast<std::size_t>(max_half_width) + 1);
#pragma omp for schedule(static)
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const std::size_t here = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
        const float z = source[here];
        if (!is_fluid(z)) {
          out[here] = 0.0f;
          continue;
        }
        const float sigma = std::max(sigma_radii * world_radius * pixels_per_metre_at_unit_depth / z, 0.5f);
        const int half_width = std::min(static_cast<int>(std::ceil(2.0f * sigma)), max_half_width);
        const int along = along_x ? x : y, limit = along_x ? width : height;
        const std::ptrdiff_t stride = along_x ? 1 : width;
        for (int k = 0; k <= half_width; ++k)
          spatial[static_cast<std::size_t>(k)] = std::exp(-0.5f * static_cast<float>(k * k) / (sigma * sigma));
        float sum = 0.0f, weights = 0.0f;
        for (int k = -half_width; k <= half_width; ++k) {
          if (along + k < 0 || along + k >= limit) continue;  // off the image: no sample
          float s = source[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(here) + k * stride)];
          if (!is_fluid(s)) continue;
          float w = spatial[static_cast<std::size_t>(std::abs(k))];
          if (narrow) {
            if (s < z - range) continue;
            s = std::min(s, z + range);
          } else {
            const float d = (s - z) / range;
            w *= std::exp(-0.5f * d * d);
          }
          sum += w * s;
          weights += w;
        }
        out[here] = sum / weights;
      }
    }
    }
    source = out;
    target = 1 - target;
  }
  const int last = 1 - target;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureSubImage2D(smoothed_[last].name(), 0, 0, 0, width, height, GL_RED, GL_FLOAT, cpu_smoothed_[last].data());
  return last;
}

void ScreenSpaceRenderer::composite(const OrbitCamera& camera, int width, int height, bool normals) {
  const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
  const glm::mat4 projection = camera.projection(aspect), view = camera.view();
  const gl::Program& p = programs_->composite;
  p.use();
  // The composite needs the projection (its depth) and the rays as affine in the pixel, not
  // set_ray_uniforms' inverse projection per pixel.
  glUniformMatrix4fv(p.uniform("projection"), 1, GL_FALSE, glm::value_ptr(projection));
  const glm::mat4 inverse_view = glm::inverse(view);
  glUniformMatrix4fv(p.uniform("inverse_view"), 1, GL_FALSE, glm::value_ptr(inverse_view));
  {
    // inverse_projection (ndc_x, ndc_y, -1, 1) with ndc = 2 pixel / size - 1, as affine in the pixel.
    const glm::mat4 inverse = glm::inverse(projection);
    const glm::vec4 origin = inverse[3] - inverse[2] - inverse[0] - inverse[1];
    const glm::vec4 dx = inverse[0] * (2.0f / static_cast<float>(width)), dy = inverse[1] * (2.0f / static_cast<float>(height));
    glUniform3f(p.uniform("ray_origin"), origin.x, origin.y, origin.z);
    glUniform3f(p.uniform("ray_dx"), dx.x, dx.y, dx.z);
    glUniform3f(p.uniform("ray_dy"), dy.x, dy.y, dy.z);
  }
  const glm::vec3 light = glm::normalize(glm::vec3(0.4f, 1.0f, 0.6f));  // the metaball pipeline's
  glUniform3f(p.uniform("light_direction"), light.x, light.y, light.z);
  const Material& m = settings_.material;
  glUniform3f(p.uniform("material_colour"), m.colour.r, m.colour.g, m.colour.b);
  glUniform1f(p.uniform("material_ambient"), m.ambient);
  glUniform1f(p.uniform("material_specular"), m.specular);
  glUniform1f(p.uniform("material_shininess"), m.shininess);
  glUniform1f(p.uniform("reflectivity"), m.reflectivity);
  glUniform1f(p.uniform("absorption"), settings_.absorption);
  glUniform1i(p.uniform("output_normals"), normals ? 1 : 0);
  glBindTextureUnit(0, smoothed_index_ >= 0 ? smoothed_[smoothed_index_].name() : raw_depth_.name());
  glBindTextureUnit(1, thickness_.name());
  glUniform1i(p.uniform("depth_in"), 0);
  glUniform1i(p.uniform("thickness_in"), 1);
  glEnable(GL_DEPTH_TEST);
  // Behind an obstacle the fluid is hidden; in front of one, the obstacle shows through where the
  // fluid is thin: the shader gives its own light (premultiplied by its opacity) and, as a second
  // source, what it lets through of what lies behind, per channel.
  glDepthFunc(obstacles_->empty() || normals ? GL_ALWAYS : GL_LESS);
  if (!normals) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_SRC1_COLOR);
  }
  glEnable(GL_SCISSOR_TEST);
  glScissor(scissor_[0], scissor_[1], scissor_[2], scissor_[3]);
  glBindVertexArray(empty_vao_.name());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  // Back to the default factors: a dual-source function left set makes later draws into the
  // two-target particle framebuffer invalid on Mesa, blending enabled or not (measured: the GL
  // particle pass drew nothing after a composite).
  glBlendFunc(GL_ONE, GL_ZERO);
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
  {
    const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
    obstacles_->draw(camera.projection(aspect) * camera.view(), camera.position(),
                     glm::normalize(glm::vec3(0.4f, 1.0f, 0.6f)));
  }
  if (has_frame_ && particles_.count() > 0) composite(camera, width, height, false);
  if (settings_.timed_passes) {
    glFinish();
    stats_.composite_ms = ms_since(composite_start);
  }
  if (settings_.draw_box) {
    const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
    glEnable(GL_DEPTH_TEST);
    draw_box_outline(programs_->box, camera.projection(aspect) * camera.view(), scene_.domain, empty_vao_.name());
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

std::vector<float> ScreenSpaceRenderer::read_raw_depth() const {
  auto out = read(raw_depth_.name(), 1);
  for (float& z : out)
    if (z >= kNoFluid) z = 0;
  return out;
}
std::vector<float> ScreenSpaceRenderer::read_smoothed_depth() const {
  return smoothed_index_ >= 0 ? read(smoothed_[smoothed_index_].name(), 1) : read_raw_depth();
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
