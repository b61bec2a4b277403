// peakcast — GLSL sources: the shader files embedded at build time, #include expanded by the
// host (GLSL has no #include), and compiler logs mapped back to file:line.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gpu/host/gl_api.h"
#include "peakcast/status.h"

namespace peakcast::gpu {

/// gpu/shaders/*.glsl and src/glsl_shared/pc_shared.h by file name, embedded at build time.
const std::map<std::string, std::string>& embeddedShaderFiles();

/// A program's expanded source and the file behind each GLSL source-string number.
struct ExpandedSource {
  std::string text;
  std::vector<std::string> files;  ///< files[k] is source-string number k of `#line L k`
};

/// Expands `root` (a key of `files`): `#version 450`, then `preamble` (defines), then the
/// file with every `#include "name"` replaced by that file (once per file, recursively), each
/// piece opened by `#line N k` so the compiler's log names file k, line N. An unknown
/// include is bad input naming the including file and line.
Expected<ExpandedSource> expandShader(const std::string& root, const std::map<std::string, std::string>& files,
                                      const std::string& preamble);

/// Rewrites "k:L(C): error: …" (Mesa) and "k(L) : error …" (NVIDIA) to "file:L: …" and appends
/// the offending source line.
std::string mapShaderLog(const std::string& log, const ExpandedSource& src,
                         const std::map<std::string, std::string>& files);

/// Compiles and links a compute program; on failure kFailure with the mapped log.
Expected<GLuint> buildComputeProgram(const GlApi& gl, const ExpandedSource& src,
                                     const std::map<std::string, std::string>& files);

}  // namespace peakcast::gpu
