// A headless OpenGL 4.5 core context through EGL, with no window and no surface: rendering goes
// into framebuffer objects.
//
//   render::GlContext gl;                  // throws core::InputError when there is none
//   render::GlContext::Current bound(gl);  // current on this thread while `bound` lives
//   unsigned program = render::link_program({{GL_COMPUTE_SHADER, kSource}});
//   if (gl.is_software()) ...              // Mesa's llvmpipe, softpipe or swrast
//   bool gpu = render::hardware_gl_available();  // never throws
//
// EGL devices (EGL_EXT_device_enumeration) are tried first, hardware before Mesa's software device,
// then Mesa's surfaceless platform. The EGL and GL headers stay out of this header: handles are
// stored as void* (EGLDisplay, EGLContext) and GL names and enums as unsigned (GLuint, GLenum). A
// context is used from one thread at a time; Current makes it current on whichever thread holds it.
#pragma once

#include <initializer_list>
#include <string>

namespace skytopia::render {

class GlContext {
 public:
  /// Creates the context. Throws core::InputError("--renderer gl", ...) listing every platform and
  /// device tried, with its EGL vendor and why it failed.
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// Makes the context current on the calling thread for its lifetime, then restores what was
  /// current before (usually nothing), so that the next Current may be on another thread.
  class Current {
   public:
    explicit Current(const GlContext& context);
    ~Current();
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;

   private:
    void* display_;  // the previous binding: EGLDisplay, EGLSurface (draw, read), EGLContext
    void* draw_;
    void* read_;
    void* context_;
  };

  const std::string& gl_vendor() const { return gl_vendor_; }      ///< GL_VENDOR
  const std::string& gl_renderer() const { return gl_renderer_; }  ///< GL_RENDERER
  const std::string& gl_version() const { return gl_version_; }    ///< GL_VERSION
  /// The EGL platform that worked, e.g. "EGL device 0 (NVIDIA)" or "Mesa surfaceless (Mesa
  /// Project)".
  const std::string& platform() const { return platform_; }
  /// True for Mesa's software rasterizers (llvmpipe, softpipe, swrast).
  bool is_software() const;

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string gl_vendor_, gl_renderer_, gl_version_, platform_;
};

/// True when an OpenGL 4.5 context can be made on a GPU (not a software rasterizer). Never throws.
bool hardware_gl_available();

/// One stage of a GL program: its type (GL_COMPUTE_SHADER, GL_VERTEX_SHADER, ...) and GLSL source.
struct ShaderStage {
  unsigned type;
  const char* source;
};

/// Compiles and links the stages into a program with the current context and returns its name.
/// Throws core::InternalError with the compiler's or linker's log on failure.
unsigned link_program(std::initializer_list<ShaderStage> stages);

/// Throws core::InternalError naming `what` and the error code if glGetError() reports one.
void check_gl(const char* what);

}  // namespace skytopia::render
