// peakcast — the OpenGL 4.5 core entry points the GLSL path calls, loaded through the
// context's GetProcAddress (OSMesa or EGL), never linked: the binary runs, and says why, on a
// machine without any GL library.
#pragma once

#include <string>

#include <GL/glcorearb.h>

namespace peakcast::gpu {

#define PEAKCAST_GL_FUNCTIONS(X)                                              \
  X(PFNGLGETSTRINGPROC, GetString)                                            \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                        \
  X(PFNGLGETINTEGERI_VPROC, GetIntegeri_v)                                    \
  X(PFNGLGETERRORPROC, GetError)                                              \
  X(PFNGLCREATESHADERPROC, CreateShader)                                      \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                      \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                    \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                        \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                              \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                      \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                    \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                      \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                        \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                      \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                            \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                          \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                    \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                          \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                          \
  X(PFNGLBUFFERDATAPROC, BufferData)                                          \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                    \
  X(PFNGLBINDBUFFERBASEPROC, BindBufferBase)                                  \
  X(PFNGLGETBUFFERSUBDATAPROC, GetBufferSubData)                              \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                    \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                        \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                        \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                    \
  X(PFNGLTEXIMAGE1DPROC, TexImage1D)                                          \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                          \
  X(PFNGLTEXIMAGE3DPROC, TexImage3D)                                          \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                    \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                  \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                        \
  X(PFNGLDISPATCHCOMPUTEPROC, DispatchCompute)                                \
  X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)                                    \
  X(PFNGLFINISHPROC, Finish)

/// The loaded entry points (gl.CreateShader(…) for glCreateShader(…)).
struct GlApi {
#define PEAKCAST_GL_MEMBER(type, name) type name = nullptr;
  PEAKCAST_GL_FUNCTIONS(PEAKCAST_GL_MEMBER)
#undef PEAKCAST_GL_MEMBER

  /// Loads every entry point with `getProc` ("glCreateShader" → address). Returns the name of
  /// the first missing one, or an empty string when all were found.
  template <class GetProc>
  std::string load(GetProc&& getProc) {
#define PEAKCAST_GL_LOAD(type, name)                                         \
  name = reinterpret_cast<type>(getProc("gl" #name));                        \
  if (name == nullptr) return "gl" #name;
    PEAKCAST_GL_FUNCTIONS(PEAKCAST_GL_LOAD)
#undef PEAKCAST_GL_LOAD
    return {};
  }
};

}  // namespace peakcast::gpu
