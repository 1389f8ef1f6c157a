#include "renderer/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <mutex>
#include <string>
#include <vector>

namespace monofrontier::renderer {
namespace {

std::string GetGlString(const GlApi& gl, GLenum name) {
  const GLubyte* s = gl.GetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

// ---------------------------------------------------------------- OSMesa --

void* OsMesaProc(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

class OsMesaContext final : public GlContext {
 public:
  ~OsMesaContext() override {
    if (context_ == nullptr) return;
    std::lock_guard<std::mutex> lock(GlCallMutex());
    OSMesaDestroyContext(context_);
  }

  static Result<std::unique_ptr<GlContext>> Create() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    std::unique_ptr<OsMesaContext> ctx(new OsMesaContext());
    {
      std::lock_guard<std::mutex> lock(GlCallMutex());
      ctx->context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    }
    if (ctx->context_ == nullptr) {
      return Error{
          "gl backend osmesa: OSMesaCreateContextAttribs failed to create an "
          "OpenGL 3.3 core context; install Debian's libosmesa6 (Mesa 22.3 "
          "llvmpipe) or try --gl egl"};
    }
    MF_RETURN_IF_ERROR(ctx->MakeCurrent());
    const Status loaded = ctx->gl_.Load(&OsMesaProc);
    if (!loaded.ok()) return Error{"gl backend osmesa: " + loaded.error().message};
    return std::unique_ptr<GlContext>(std::move(ctx));
  }

  GlBackend backend() const override { return GlBackend::kOsMesa; }

  Status MakeCurrent() override {
    // The renderer draws into its own framebuffer object; the default buffer
    // only has to exist.
    std::lock_guard<std::mutex> lock(GlCallMutex());
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSize, kSize)) {
      return Error{"gl backend osmesa: OSMesaMakeCurrent failed"};
    }
    return Status::Ok();
  }

 private:
  static constexpr int kSize = 16;
  OsMesaContext() : buffer_(kSize * kSize * 4) {}
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

// ------------------------------------------------------------------- EGL --

void* EglProc(const char* name) { return reinterpret_cast<void*>(eglGetProcAddress(name)); }

std::string EglErrorName(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    default: return "EGL error " + std::to_string(e);
  }
}

constexpr const char* kEglHint =
    "; install Debian's libegl1 and libegl-mesa0 (Mesa 22.3) or try --gl osmesa";

// The process's one surfaceless EGL display: initialized on first use, never
// terminated. An EGL display is per process (eglInitialize of an initialized
// display does nothing, and one eglTerminate ends it for every context of
// the process), so a context's destructor must not terminate it while the
// contexts of other worker threads still use it. Kept, it also keeps Mesa's
// driver (swrast_dri.so) loaded: eglTerminate unloaded it, and LeakSanitizer
// then reported the driver's own process-lifetime allocations from an
// "<unknown module>" that no suppression can name (tests/sanitize/lsan.supp).
struct EglDisplay {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string error;  // why there is none
};

const EglDisplay& SharedEglDisplay() {
  static const EglDisplay shared = [] {
    EglDisplay d;
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) {
      d.error = std::string("gl backend egl: eglGetPlatformDisplayEXT is missing") + kEglHint;
      return d;
    }
    const EGLDisplay display =
        get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) {
      d.error = std::string("gl backend egl: no EGL_PLATFORM_SURFACELESS_MESA display") + kEglHint;
      return d;
    }
    EGLint major = 0, minor = 0;
    std::unique_lock<std::mutex> lock(GlCallMutex());
    const EGLBoolean initialized = eglInitialize(display, &major, &minor);
    lock.unlock();
    if (!initialized) {
      d.error = "gl backend egl: eglInitialize failed (" + EglErrorName(eglGetError()) + ")" +
                kEglHint;
      return d;
    }
    d.display = display;
    return d;
  }();
  return shared;
}

class EglContext final : public GlContext {
 public:
  ~EglContext() override {
    if (display_ != EGL_NO_DISPLAY) {
      std::lock_guard<std::mutex> lock(GlCallMutex());
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    }
  }

  static Result<std::unique_ptr<GlContext>> Create() {
    const std::string hint = kEglHint;
    const EglDisplay& shared = SharedEglDisplay();
    if (shared.display == EGL_NO_DISPLAY) return Error{shared.error};
    std::unique_ptr<EglContext> ctx(new EglContext());
    ctx->display_ = shared.display;
    if (!eglBindAPI(EGL_OPENGL_API)) {
      return Error{"gl backend egl: desktop OpenGL API unavailable" + hint};
    }
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint num_configs = 0;
    if (!eglChooseConfig(ctx->display_, config_attribs, &config, 1, &num_configs) ||
        num_configs < 1) {
      config = nullptr;  // EGL_KHR_no_config_context: Mesa accepts no config
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    {
      std::lock_guard<std::mutex> lock(GlCallMutex());
      ctx->context_ = eglCreateContext(ctx->display_, config, EGL_NO_CONTEXT, context_attribs);
    }
    if (ctx->context_ == EGL_NO_CONTEXT) {
      return Error{"gl backend egl: eglCreateContext failed for OpenGL 3.3 core (" +
                   EglErrorName(eglGetError()) + ")" + hint};
    }
    MF_RETURN_IF_ERROR(ctx->MakeCurrent());
    const Status loaded = ctx->gl_.Load(&EglProc);
    if (!loaded.ok()) return Error{"gl backend egl: " + loaded.error().message};
    return std::unique_ptr<GlContext>(std::move(ctx));
  }

  GlBackend backend() const override { return GlBackend::kEgl; }

  Status MakeCurrent() override {
    std::lock_guard<std::mutex> lock(GlCallMutex());
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      return Error{"gl backend egl: eglMakeCurrent without a surface failed (" +
                   EglErrorName(eglGetError()) + ")"};
    }
    return Status::Ok();
  }

 private:
  EglContext() = default;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

const char* GlBackendName(GlBackend backend) {
  return backend == GlBackend::kOsMesa ? "osmesa" : "egl";
}

Result<GlBackend> ParseGlBackend(const std::string& name) {
  if (name == "osmesa") return GlBackend::kOsMesa;
  if (name == "egl") return GlBackend::kEgl;
  return Error{"--gl: must be one of: osmesa, egl; got '" + name + "'"};
}

std::string GlContext::Vendor() const { return GetGlString(gl_, GL_VENDOR); }
std::string GlContext::Renderer() const { return GetGlString(gl_, GL_RENDERER); }
std::string GlContext::Version() const { return GetGlString(gl_, GL_VERSION); }

Result<std::unique_ptr<GlContext>> TryCreateGlContext(GlBackend backend) {
  switch (backend) {
    case GlBackend::kOsMesa: return OsMesaContext::Create();
    case GlBackend::kEgl: return EglContext::Create();
  }
  return Error{"unknown GL backend"};
}

}  // namespace monofrontier::renderer
