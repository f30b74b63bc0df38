#include "engine/render/gl_context.h"

#define GL_GLEXT_PROTOTYPES
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/core/error.h"

namespace skytopia::render {
namespace {

std::string egl_error_name(EGLint error) {
  static constexpr std::pair<EGLint, const char*> kNames[] = {
      {EGL_SUCCESS, "EGL_SUCCESS"},
      {EGL_NOT_INITIALIZED, "EGL_NOT_INITIALIZED"},
      {EGL_BAD_ACCESS, "EGL_BAD_ACCESS"},
      {EGL_BAD_ALLOC, "EGL_BAD_ALLOC"},
      {EGL_BAD_ATTRIBUTE, "EGL_BAD_ATTRIBUTE"},
      {EGL_BAD_CONFIG, "EGL_BAD_CONFIG"},
      {EGL_BAD_CONTEXT, "EGL_BAD_CONTEXT"},
      {EGL_BAD_CURRENT_SURFACE, "EGL_BAD_CURRENT_SURFACE"},
      {EGL_BAD_DISPLAY, "EGL_BAD_DISPLAY"},
      {EGL_BAD_MATCH, "EGL_BAD_MATCH"},
      {EGL_BAD_NATIVE_PIXMAP, "EGL_BAD_NATIVE_PIXMAP"},
      {EGL_BAD_NATIVE_WINDOW, "EGL_BAD_NATIVE_WINDOW"},
      {EGL_BAD_PARAMETER, "EGL_BAD_PARAMETER"},
      {EGL_BAD_SURFACE, "EGL_BAD_SURFACE"},
      {EGL_CONTEXT_LOST, "EGL_CONTEXT_LOST"},
  };
  for (const auto& [code, name] : kNames) {
    if (code == error) return name;
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%04X", static_cast<unsigned>(error));
  return hex;
}

std::string egl_failure(const char* call) {
  return std::string(call) + " failed (" + egl_error_name(eglGetError()) + ")";
}

/// Whether the space-separated extension list `list` (may be null) names `name`.
bool has_extension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::istringstream words(list);
  std::string word;
  while (words >> word) {
    if (word == name) return true;
  }
  return false;
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(s));
}

struct Made {
  EGLContext context = EGL_NO_CONTEXT;
  std::string vendor;  // EGL_VENDOR
  std::string gl_vendor, gl_renderer, gl_version;
};

/// Makes an OpenGL 4.5 core context on `display` and reads its GL strings. Returns "" on success,
/// otherwise the reason.
///
/// Displays are initialised here and never terminated. EGL hands every caller the same EGLDisplay
/// for a device, so one eglTerminate would end the contexts of every other renderer in the process;
/// and Mesa unloads its driver on terminate, dropping llvmpipe's LLVM state unfreed (which
/// LeakSanitizer reports) only to load it again, at some 100 ms, on the next eglInitialize.
std::string make_context(EGLDisplay display, Made* made) {
  if (!eglInitialize(display, nullptr, nullptr)) return egl_failure("eglInitialize");
  if (const char* vendor = eglQueryString(display, EGL_VENDOR)) made->vendor = vendor;
  if (!has_extension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    return "no EGL_KHR_surfaceless_context";
  }
  if (!eglBindAPI(EGL_OPENGL_API)) return egl_failure("eglBindAPI(EGL_OPENGL_API)");

  // Rendering goes to framebuffer objects, so any surface type (0 matches every config) will do.
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(display, config_attribs, &config, 1, &configs)) {
    return egl_failure("eglChooseConfig");
  }
  if (configs == 0) return "no config with EGL_OPENGL_BIT";

  // clang-format off
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  // clang-format on
  made->context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (made->context == EGL_NO_CONTEXT) {
    return egl_failure("eglCreateContext(OpenGL 4.5 core)");
  }
  const EGLDisplay previous_display = eglGetCurrentDisplay();
  const EGLSurface previous_draw = eglGetCurrentSurface(EGL_DRAW);
  const EGLSurface previous_read = eglGetCurrentSurface(EGL_READ);
  const EGLContext previous_context = eglGetCurrentContext();
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, made->context)) {
    const std::string why = egl_failure("eglMakeCurrent(EGL_NO_SURFACE)");
    eglDestroyContext(display, made->context);
    return why;
  }
  made->gl_vendor = gl_string(GL_VENDOR);
  made->gl_renderer = gl_string(GL_RENDERER);
  made->gl_version = gl_string(GL_VERSION);
  if (previous_context != EGL_NO_CONTEXT) {
    eglMakeCurrent(previous_display, previous_draw, previous_read, previous_context);
  } else {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  return "";
}

template <typename F>
F egl_proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

}  // namespace

GlContext::GlContext() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const auto get_platform_display =
      egl_proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  std::vector<std::string> tried;

  // Tries one display; on success the context is this object's.
  auto attempt = [&](EGLDisplay display, std::string label) {
    if (display == EGL_NO_DISPLAY) {
      tried.push_back(label + ": " + egl_failure("eglGetPlatformDisplayEXT"));
      return false;
    }
    Made made;
    const std::string failure = make_context(display, &made);
    label += " (" + (made.vendor.empty() ? std::string("unknown vendor") : made.vendor) + ")";
    if (!failure.empty()) {
      tried.push_back(label + ": " + failure);
      return false;
    }
    display_ = display;
    context_ = made.context;
    platform_ = label;
    gl_vendor_ = made.gl_vendor;
    gl_renderer_ = made.gl_renderer;
    gl_version_ = made.gl_version;
    return true;
  };

  if (get_platform_display == nullptr || !has_extension(client, "EGL_EXT_platform_base")) {
    tried.push_back("EGL: no EGL_EXT_platform_base");
  } else {
    const auto query_devices = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    const auto query_device_string =
        egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    EGLint count = 0;
    if (!has_extension(client, "EGL_EXT_device_enumeration") || query_devices == nullptr) {
      tried.push_back("EGL devices: no EGL_EXT_device_enumeration");
    } else if (!query_devices(0, nullptr, &count) || count == 0) {
      tried.push_back("EGL devices: none found");
    } else {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
      query_devices(count, devices.data(), &count);
      devices.resize(static_cast<size_t>(count));
      // Hardware devices first: Mesa lists its software rasterizer as a device too.
      std::vector<int> order(devices.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      auto software = [&](int i) {
        return query_device_string != nullptr &&
               has_extension(query_device_string(devices[static_cast<size_t>(i)], EGL_EXTENSIONS),
                             "EGL_MESA_device_software");
      };
      std::stable_partition(order.begin(), order.end(), [&](int i) { return !software(i); });
      for (int i : order) {
        const EGLDisplay display =
            get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[static_cast<size_t>(i)], nullptr);
        if (attempt(display, "EGL device " + std::to_string(i))) return;
      }
    }
    if (!has_extension(client, "EGL_MESA_platform_surfaceless")) {
      tried.push_back("Mesa surfaceless: no EGL_MESA_platform_surfaceless");
    } else {
      const EGLDisplay display =
          get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (attempt(display, "Mesa surfaceless")) return;
    }
  }
  std::string list;
  for (const std::string& t : tried) list += (list.empty() ? "" : "; ") + t;
  throw core::InputError("--renderer gl", "no OpenGL 4.5 core context; tried " + list);
}

GlContext::~GlContext() {
  eglBindAPI(EGL_OPENGL_API);
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display_, context_);
}

bool GlContext::is_software() const {
  for (const char* name : {"llvmpipe", "softpipe", "swrast"}) {
    if (gl_renderer_.find(name) != std::string::npos) return true;
  }
  return false;
}

GlContext::Current::Current(const GlContext& context) {
  // The current context that EGL reports, and the one eglMakeCurrent releases, are per client API,
  // and a thread starts with OpenGL ES bound.
  eglBindAPI(EGL_OPENGL_API);
  display_ = eglGetCurrentDisplay();
  draw_ = eglGetCurrentSurface(EGL_DRAW);
  read_ = eglGetCurrentSurface(EGL_READ);
  context_ = eglGetCurrentContext();
  if (context_ == context.context_) return;
  if (!eglMakeCurrent(context.display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context.context_)) {
    throw core::InternalError(egl_failure("eglMakeCurrent") + " for " + context.platform_);
  }
}

GlContext::Current::~Current() {
  if (eglGetCurrentContext() == context_) return;
  if (context_ != EGL_NO_CONTEXT) {
    eglMakeCurrent(display_, draw_, read_, context_);
  } else {
    eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
}

bool hardware_gl_available() {
  try {
    return !GlContext().is_software();
  } catch (...) {
    return false;
  }
}

namespace {

std::string stage_name(GLenum type) {
  switch (type) {
    case GL_COMPUTE_SHADER:
      return "compute";
    case GL_VERTEX_SHADER:
      return "vertex";
    case GL_FRAGMENT_SHADER:
      return "fragment";
    default:
      return "shader";
  }
}

}  // namespace

unsigned link_program(std::initializer_list<ShaderStage> stages) {
  const GLuint program = glCreateProgram();
  std::vector<GLuint> shaders;
  auto discard = [&] {
    for (GLuint s : shaders) glDeleteShader(s);
    glDeleteProgram(program);
  };
  for (const ShaderStage& stage : stages) {
    const GLuint shader = glCreateShader(stage.type);
    shaders.push_back(shader);
    glShaderSource(shader, 1, &stage.source, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
      GLint length = 0;
      glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
      std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
      glGetShaderInfoLog(shader, length, nullptr, log.data());
      discard();
      throw core::InternalError(stage_name(stage.type) + " shader does not compile: " + log);
    }
    glAttachShader(program, shader);
  }
  glLinkProgram(program);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    discard();
    throw core::InternalError("GL program does not link: " + log);
  }
  for (GLuint s : shaders) glDeleteShader(s);  // the program keeps them alive while it needs them
  check_gl("link_program");
  return program;
}

void check_gl(const char* what) {
  const GLenum error = glGetError();
  if (error == GL_NO_ERROR) return;
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%04X", error);
  throw core::InternalError(std::string(what) + ": OpenGL error " + hex);
}

}  // namespace skytopia::render
