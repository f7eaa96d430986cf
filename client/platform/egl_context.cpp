#include "platform/egl_context.hpp"

#include <glad/egl.h>
#include <glad/gl.h>

#include <cstring>
#include <vector>

namespace fluidcast::platform {

namespace {

GLADapiproc load_gl_symbol(const char* name) {
  return reinterpret_cast<GLADapiproc>(eglGetProcAddress(name));
}

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<EglContext> EglContext::create(std::string& error) {
  if (gladLoaderLoadEGL(EGL_NO_DISPLAY) == 0) {
    error = "EGL: cannot load libEGL";
    return nullptr;
  }
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::unique_ptr<EglContext> self(new EglContext());
  EGLDisplay display = EGL_NO_DISPLAY;
  bool surfaceless = false;
  if (has_extension(client_extensions, "EGL_MESA_platform_surfaceless") && eglGetPlatformDisplayEXT != nullptr) {
    display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr) == EGL_TRUE) {
      self->platform_name_ = "surfaceless";
      surfaceless = true;
    } else {
      display = EGL_NO_DISPLAY;
    }
  }
  if (display == EGL_NO_DISPLAY && has_extension(client_extensions, "EGL_EXT_platform_device") &&
      eglQueryDevicesEXT != nullptr) {
    EGLDeviceEXT devices[8];
    EGLint count = 0;
    if (eglQueryDevicesEXT(8, devices, &count) == EGL_TRUE) {
      for (EGLint i = 0; i < count && display == EGL_NO_DISPLAY; ++i) {
        display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr) == EGL_TRUE) {
          self->platform_name_ = "device";
          surfaceless = true;
        } else {
          display = EGL_NO_DISPLAY;
        }
      }
    }
  }
  if (display == EGL_NO_DISPLAY) {
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display == EGL_NO_DISPLAY || eglInitialize(display, nullptr, nullptr) != EGL_TRUE) {
      error = "EGL: no usable display (tried surfaceless, device and default platforms)";
      return nullptr;
    }
    self->platform_name_ = "default";
  }
  self->display_ = display;
  if (gladLoaderLoadEGL(display) == 0) {
    error = "EGL: cannot load the display's entry points";
    return nullptr;
  }
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, surfaceless ? 0 : EGL_PBUFFER_BIT,
                                      EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &config_count) != EGL_TRUE || config_count < 1) {
    error = "EGL: no config with desktop OpenGL on the " + self->platform_name_ + " platform";
    return nullptr;
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    error = "EGL: desktop OpenGL API not available";
    return nullptr;
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT) {
    error = "EGL: cannot create a GL 4.5 core context (error 0x" + std::to_string(eglGetError()) + ")";
    return nullptr;
  }
  self->context_ = context;
  EGLSurface surface = EGL_NO_SURFACE;
  if (!surfaceless) {
    const EGLint pbuffer_attributes[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    surface = eglCreatePbufferSurface(display, config, pbuffer_attributes);
    self->surface_ = surface;
  }
  if (eglMakeCurrent(display, surface, surface, context) != EGL_TRUE) {
    error = "EGL: cannot make the context current";
    return nullptr;
  }
  if (gladLoadGL(load_gl_symbol) == 0) {
    error = "EGL: cannot load GL 4.5 entry points";
    return nullptr;
  }
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  self->renderer_name_ = renderer != nullptr ? renderer : "unknown";
  return self;
}

EglContext::~EglContext() {
  if (display_ == nullptr) return;
  EGLDisplay display = display_;
  eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (surface_ != nullptr) eglDestroySurface(display, static_cast<EGLSurface>(surface_));
  if (context_ != nullptr) eglDestroyContext(display, static_cast<EGLContext>(context_));
  eglTerminate(display);
  // libEGL stays loaded: unloading it gains nothing at exit and would hide Mesa's lifetime
  // allocations from the leak checker's suppressions (they would come from an unknown module).
}

}  // namespace fluidcast::platform
