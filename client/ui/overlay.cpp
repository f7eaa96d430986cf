#include "ui/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include <fmt/format.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

namespace fluidcast::ui {

namespace {

constexpr ImGuiWindowFlags kPanel = ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                                    ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;
const ImVec4 kWarning{1.0f, 0.75f, 0.3f, 1.0f};
constexpr float kMargin = 8;

// Text without printf formatting of user strings.
void text(const std::string& line) { ImGui::TextUnformatted(line.c_str()); }

}  // namespace

std::unique_ptr<Overlay> Overlay::create(void* glfw_window, std::string& error) {
  IMGUI_CHECKVERSION();
  std::unique_ptr<Overlay> self(new Overlay());
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the working directory
  io.LogFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui::GetStyle().Alpha = 0.92f;
  if (glfw_window != nullptr) {
    // Chains the window's own callbacks (camera, keys) after ImGui's.
    if (!ImGui_ImplGlfw_InitForOpenGL(static_cast<GLFWwindow*>(glfw_window), true)) {
      error = "ImGui: the GLFW backend did not start";
      ImGui::DestroyContext();
      return nullptr;
    }
    self->with_window_ = true;
  }
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
    error = "ImGui: the OpenGL 3 backend did not start (no GL 3.3 context?)";
    if (self->with_window_) ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    return nullptr;
  }
  return self;
}

Overlay::~Overlay() {
  ImGui_ImplOpenGL3_Shutdown();
  if (with_window_) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

bool Overlay::wants_mouse() const { return ImGui::GetIO().WantCaptureMouse; }
bool Overlay::wants_keyboard() const { return ImGui::GetIO().WantTextInput; }

void Overlay::draw(ViewerModel& model, int width, int height, double now, double dt) {
  ImGuiIO& io = ImGui::GetIO();
  const auto begin = [&](double step) {
    ImGui_ImplOpenGL3_NewFrame();
    if (with_window_) ImGui_ImplGlfw_NewFrame();
    // The framebuffer is what we draw into (the headless target, or the window's framebuffer).
    io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
    io.DisplayFramebufferScale = ImVec2(1, 1);
    io.DeltaTime = static_cast<float>(std::clamp(step, 1e-4, 1.0));
    ImGui::NewFrame();
  };
  if (!laid_out_) {
    // Auto-sized panels take their size from the frame before: lay them out twice unseen, so
    // that the first picture (a headless PNG) already has them whole.
    for (int i = 0; i < 2; ++i) {
      begin(1.0 / 60);
      build(model, width, height, now);
      ImGui::EndFrame();
    }
    laid_out_ = true;
  }
  begin(dt);
  build(model, width, height, now);
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Overlay::keep_rect() {
  const ImVec2 p = ImGui::GetWindowPos(), s = ImGui::GetWindowSize();
  rects_.push_back({static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)),
                    static_cast<int>(std::ceil(s.x)), static_cast<int>(std::ceil(s.y))});
}

void Overlay::build_timeline(ViewerModel& model, int width, int height) {
  // Along the bottom, for replays.
  if (!model.is_replay()) return;
  const SceneInfoData& scene = model.scene();
  ImGui::SetNextWindowPos(ImVec2(kMargin, static_cast<float>(height) - kMargin), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowSize(ImVec2(std::max(160.0f, static_cast<float>(width) - 2 * kMargin), 0), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.75f);
  if (ImGui::Begin("timeline", nullptr,
                   ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoSavedSettings |
                       ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoMove)) {
    ImGui::BeginDisabled(!model.timeline_enabled());
    if (model.interactive()) {
      if (ImGui::Button(model.server_paused() ? "Play" : "Pause", ImVec2(56, 0))) model.toggle_pause();
      ImGui::SameLine();
      ImGui::SetNextItemWidth(72);
      const std::string speed_label = fmt::format("{}x", model.speed());
      if (ImGui::BeginCombo("##speed", speed_label.c_str())) {
        for (const double speed : kSpeeds) {
          const std::string label = fmt::format("{}x", speed);
          if (ImGui::Selectable(label.c_str(), std::abs(speed - model.speed()) < 1e-9)) model.set_speed(speed);
        }
        ImGui::EndCombo();
      }
      ImGui::SameLine();
    }
    const std::string where = fmt::format("{:.2f} / {:.2f} s", model.shown_time(), scene.end_time);
    ImGui::SetNextItemWidth(-1);
    // Dragging moves the knob; the seek goes out on release, and the knob then follows the
    // server's answer.
    double value = dragging_ ? drag_time_ : model.shown_time();
    const double lo = scene.start_time, hi = scene.end_time;
    ImGui::SliderScalar("##time", ImGuiDataType_Double, &value, &lo, &hi, where.c_str());
    if (ImGui::IsItemActive()) {
      dragging_ = true;
      drag_time_ = value;
    }
    if (ImGui::IsItemDeactivated() && dragging_) {
      dragging_ = false;
      model.seek(drag_time_);
    }
    ImGui::EndDisabled();
    if (model.interactive() && !model.timeline_enabled()) {
      if (model.control_enabled())
        ImGui::TextDisabled("seeking was refused: %s", model.refusal().c_str());
      else
        ImGui::TextDisabled("seeking needs a server started with --allow-control");
    }
    keep_rect();
  }
  ImGui::End();
}

void Overlay::build(ViewerModel& model, int width, int height, double now) {
  rects_.clear();
  if (!model.overlay_visible()) return;
  const StatusFigures& f = model.figures();

  // --- status and controls, top left
  ImGui::SetNextWindowPos(ImVec2(kMargin, kMargin), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.75f);
  if (ImGui::Begin("fluidcast", nullptr, kPanel)) {
    // Long lines (a recording's path, a rejection's reason) wrap instead of widening the panel.
    ImGui::PushTextWrapPos(std::clamp(0.7f * static_cast<float>(width), 240.0f, 480.0f));
    if (model.waiting()) {
      ImGui::TextColored(kWarning, "waiting for the server's first frame, %.1f s", model.waiting_seconds(now));
      ImGui::TextWrapped("%s", f.source_status.c_str());
    } else {
      ImGui::TextWrapped("%s", f.source_status.c_str());
      const std::string& scene = model.scene().scene_name;
      text(fmt::format("scene {} | {} particles | {} triangles", scene.empty() ? "-" : scene, f.particles,
                       f.triangles));
      const char* paused = model.paused() ? (model.server_paused() ? " | paused" : " | paused here") : "";
      if (f.rates_measured) {
        const std::string factor =
            f.real_time_factor >= 0 ? fmt::format("{:.2f}x real time", f.real_time_factor) : std::string("real time -");
        text(fmt::format("t {:.3f} s | {}{}", model.shown_time(), factor, paused));
        text(fmt::format("received {:.1f} fps | drawn {:.1f} fps | frame {}", f.frames_per_second_received,
                         f.frames_per_second_drawn, f.sequence));
      } else {
        text(fmt::format("t {:.3f} s | measuring rates{}", model.shown_time(), paused));
        text(fmt::format("received {} | drawn {} | frame {}", f.frames_received, f.frames_drawn, f.sequence));
      }
      const std::string latency = f.latency_ms > 0 ? fmt::format("{:.1f} ms", f.latency_ms) : std::string("-");
      text(fmt::format("latency {} | dropped {} | skipped {} | repaired {}", latency, f.frames_dropped,
                       f.frames_skipped, f.frames_with_repairs));
    }
    if (!f.renderer.empty()) text("renderer " + f.renderer);
    ImGui::PopTextWrapPos();
    if (!model.interactive()) {
      keep_rect();
      ImGui::End();
      build_timeline(model, width, height);
      return;
    }

    // Pause works without control too (this window only); step and reset need the server.
    if (ImGui::Button(model.paused() ? "Resume" : "Pause")) model.toggle_pause();
    ImGui::SameLine();
    ImGui::BeginDisabled(!model.control_enabled());
    if (ImGui::Button("Step")) model.step();
    ImGui::SameLine();
    if (ImGui::Button("Reset")) model.reset();
    ImGui::EndDisabled();
    if (!model.control_enabled()) {
      ImGui::SameLine();
      ImGui::TextDisabled(model.have_scene() && model.scene().control_allowed ? "(refused)" : "(no control)");
    }
    if (!model.refusal().empty()) ImGui::TextColored(kWarning, "refused: %s", model.refusal().c_str());

    if (ImGui::CollapsingHeader("Render")) {
      RenderChoice& r = model.render_choice();
      ImGui::Combo("renderer", &r.renderer, kRenderers, static_cast<int>(std::size(kRenderers)));
      ImGui::SliderFloat("iso level", &r.iso_level, 0.01f, 2.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
      ImGui::SliderInt("grid", &r.grid, kMinGrid, kMaxGrid);
      ImGui::Combo("field pass", &r.field_pass, kFieldPasses, static_cast<int>(std::size(kFieldPasses)));
      ImGui::Combo("marching cubes", &r.marching_cubes, kMarchingCubesStages,
                   static_cast<int>(std::size(kMarchingCubesStages)));
      ImGui::Checkbox("wireframe", &r.wireframe);
    }
    ImGui::TextDisabled("H: keys | U: hide");
    keep_rect();
  }
  ImGui::End();

  build_timeline(model, width, height);

  // --- help, centred
  if (model.help_visible()) {
    ImGui::SetNextWindowPos(ImVec2(static_cast<float>(width) / 2, static_cast<float>(height) / 2), ImGuiCond_Always,
                            ImVec2(0.5f, 0.5f));
    bool open = true;
    if (ImGui::Begin("keys", &open, kPanel)) {
      if (ImGui::BeginTable("keys", 2)) {
        for (const auto& [key, what] : kKeys) {
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(key);
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(what);
        }
        ImGui::EndTable();
      }
      keep_rect();
    }
    ImGui::End();
    if (!open) model.toggle_help();
  }
}

}  // namespace fluidcast::ui
