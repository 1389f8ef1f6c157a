#pragma once

// The OpenGL 3.3 core entry points the renderer uses, loaded at run time
// through the active backend's GetProcAddress. Nothing links libGL: under
// Debian 12 linking -lGL beside OSMesa routes calls to libglvnd and breaks
// the context (DESIGN §9), and GLEW does not work under OSMesa.
//
// One GL call at a time in the process (DESIGN §8.10): every entry point of
// GlApi holds GlCallMutex() for the length of the call, and so do the
// backends' context calls (create, make current, destroy; gl_context.cc).
// Mesa 22.3's llvmpipe keeps all contexts of a process on one screen, and a
// call that maps or flushes a resource (glReadPixels, glMapBufferRange,
// glTexImage2D, glBufferData, ...) walks the scenes of *every* context on
// that screen (llvmpipe_flush_resource -> lp_setup_is_resource_referenced ->
// lp_scene_is_resource_referenced) without their lock, while the thread that
// owns another context frees, resets and refills those scenes in its own
// draw, clear and flush calls. Two threads rendering at once read stale scene
// memory: `suite --jobs 2` died of SIGSEGV at libOSMesa.so.8.0.0 offset
// 0x68fa19, that resource-list loop (later Mesa releases lock the scene
// there). The scenes change only inside GL calls of their own thread
// (llvmpipe's rasterizer threads only read them), so no two calls at once is
// enough. The waits inside a call (glReadPixels waiting for the rasterizer)
// then block the other thread's calls; that costs little, since all
// contexts of the screen share its rasterizer threads anyway (figures:
// DESIGN §8.10).

#include <GL/glcorearb.h>

#include <mutex>
#include <string>

#include "core/status.h"

namespace monofrontier::renderer {

#define MF_GL_FUNCTIONS(X)                                              \
  X(PFNGLGETSTRINGPROC, GetString)                                      \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                  \
  X(PFNGLGETERRORPROC, GetError)                                        \
  X(PFNGLVIEWPORTPROC, Viewport)                                        \
  X(PFNGLENABLEPROC, Enable)                                            \
  X(PFNGLDISABLEPROC, Disable)                                          \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                      \
  X(PFNGLSCISSORPROC, Scissor)                                          \
  X(PFNGLCLEARPROC, Clear)                                              \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                              \
  X(PFNGLCLEARBUFFERUIVPROC, ClearBufferuiv)                            \
  X(PFNGLFINISHPROC, Finish)                                            \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                  \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                    \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                    \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                  \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                          \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                    \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                          \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)          \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)            \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                        \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                  \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                        \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                  \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                  \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                            \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                  \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                              \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                    \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                              \
  X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                            \
  X(PFNGLCREATESHADERPROC, CreateShader)                                \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                              \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                  \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                        \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                              \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                              \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                  \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                      \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                    \
  X(PFNGLBINDFRAGDATALOCATIONPROC, BindFragDataLocation)                \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                    \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                      \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                                    \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                      \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                      \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                      \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                      \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                    \
  X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                    \
  X(PFNGLUNIFORM1FVPROC, Uniform1fv)                                    \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                        \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                          \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                    \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                          \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                    \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                              \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                    \
  X(PFNGLBUFFERDATAPROC, BufferData)                                    \
  X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)                            \
  X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)                                  \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                  \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)          \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)

// The process's GL call lock (see the top of this file). Held only for
// the length of one call into the driver, never across calls; a caller
// that holds it must not call through GlApi (std::mutex, not recursive).
std::mutex& GlCallMutex();

// One entry point: called like the GL function, it holds GlCallMutex()
// for the call. `raw` is the driver's function (nullptr until loaded).
template <typename Pointer>
struct GlEntry;
template <typename R, typename... Args>
struct GlEntry<R (*)(Args...)> {
  R operator()(Args... args) const {
    std::lock_guard<std::mutex> lock(GlCallMutex());
    return raw(args...);
  }
  R (*raw)(Args...) = nullptr;
};

// Function table; members are named like the GL functions without "gl":
// gl.Clear(...), gl.ReadPixels(...).
struct GlApi {
#define MF_GL_DECLARE(type, name) GlEntry<type> name;
  MF_GL_FUNCTIONS(MF_GL_DECLARE)
#undef MF_GL_DECLARE

  using ProcLoader = void* (*)(const char* name);
  // Loads every entry point; the error names the first missing one.
  Status Load(ProcLoader loader);
};

}  // namespace monofrontier::renderer
