#pragma once

// Off-screen OpenGL contexts behind one interface (DESIGN §8.10):
//  - OSMesa (default): Mesa's software off-screen API, llvmpipe, no display.
//  - EGL surfaceless: EGL_PLATFORM_SURFACELESS_MESA, no surface at all; the
//    renderer draws into its own framebuffer object. This is the path that
//    survives OSMesa's removal from Mesa 25.1.
// Contexts are RAII objects that can be neither copied nor moved: own them
// through the std::unique_ptr TryCreateGlContext returns; destroying one
// destroys its GL context. TryCreateGlContext never throws or exits.
// Several contexts may live at once, one per worker thread, each used on
// the thread that made it current; their GL calls take turns, one call at
// a time in the process (GlCallMutex, renderer/gl_api.h: Mesa 22.3's
// llvmpipe crashes when two contexts call at once).

#include <memory>
#include <string>

#include "core/status.h"
#include "renderer/gl_api.h"

namespace monofrontier::renderer {

enum class GlBackend { kOsMesa, kEgl };
const char* GlBackendName(GlBackend backend);  // "osmesa" / "egl"
// Parses "osmesa" or "egl"; the error lists the accepted names.
Result<GlBackend> ParseGlBackend(const std::string& name);

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  virtual GlBackend backend() const = 0;
  // Makes this context current on the calling thread.
  virtual Status MakeCurrent() = 0;
  // Entry points of this context (valid while it lives).
  const GlApi& gl() const { return gl_; }

  // GL_VENDOR, GL_RENDERER, GL_VERSION of the live context.
  std::string Vendor() const;
  std::string Renderer() const;
  std::string Version() const;

 protected:
  GlContext() = default;
  GlApi gl_;
};

// Creates a 3.3+ core context with the given backend and makes it current.
// On failure the message names the backend and the package to install.
Result<std::unique_ptr<GlContext>> TryCreateGlContext(GlBackend backend);

}  // namespace monofrontier::renderer
