#pragma once

// The OpenGL 3.3 core entry points the renderer uses, loaded at run time
// through the active backend's GetProcAddress. Nothing links libGL: under
// Debian 12 linking -lGL beside OSMesa routes calls to libglvnd and breaks
// the context (DESIGN §9), and GLEW does not work under OSMesa.

#include <GL/glcorearb.h>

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

// Function table; members are named like the GL functions without "gl":
// gl.Clear(...), gl.ReadPixels(...).
struct GlApi {
#define MF_GL_DECLARE(type, name) type name = nullptr;
  MF_GL_FUNCTIONS(MF_GL_DECLARE)
#undef MF_GL_DECLARE

  using ProcLoader = void* (*)(const char* name);
  // Loads every entry point; the error names the first missing one.
  Status Load(ProcLoader loader);
};

}  // namespace monofrontier::renderer
