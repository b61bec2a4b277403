// peakcast — a headless OpenGL core-profile context for the GLSL path: an EGL device context
// on a GPU (NVIDIA), OSMesa (Mesa llvmpipe) anywhere, or EGL's surfaceless platform (Mesa:
// llvmpipe too). The libraries are opened at run time (dlopen), so a machine without them
// gets a message, not a loader error.
#pragma once

#include <memory>
#include <string>

#include "gpu/host/gl_api.h"
#include "peakcast/status.h"

namespace peakcast::gpu {

/// Which context to create. `auto`: a hardware EGL device if there is one, else OSMesa, else
/// EGL surfaceless. `egl-device` accepts a software device too (Mesa's), for testing the
/// device path here.
enum class GlPlatform { kAuto, kOsmesa, kEglDevice, kEglSurfaceless };
const char* glPlatformName(GlPlatform p);
/// "auto", "osmesa", "egl-device", "egl-surfaceless"; nullopt-like false for anything else.
bool parseGlPlatform(const std::string& name, GlPlatform& out);

struct GlContextOptions {
  GlPlatform platform = GlPlatform::kAuto;
  int major = 4, minor = 5;  ///< the core-profile version asked for (4.3 at least: compute shaders)
};

/// A current GL context on the calling thread, destroyed with the object. Not copyable.
class GlContext {
 public:
  /// Creates and makes current a core-profile context of at least options.major.minor.
  /// Fails (kFailure, exit code 1) with every platform's reason when none can be created, or
  /// when the context's version is older than asked; never crashes on a missing library.
  static Expected<std::unique_ptr<GlContext>> create(const GlContextOptions& options);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  const GlApi& gl() const { return gl_; }
  /// Makes this context current on the calling thread again (another context may have been
  /// made current since). False if the platform refuses.
  bool makeCurrent() const;
  const std::string& platform() const { return platform_; }  ///< "osmesa", "egl-device", "egl-surfaceless"
  const std::string& renderer() const { return renderer_; }  ///< GL_RENDERER
  const std::string& version() const { return version_; }    ///< GL_VERSION
  const std::string& vendor() const { return vendor_; }      ///< GL_VENDOR
  const std::string& glslVersion() const { return glsl_; }   ///< GL_SHADING_LANGUAGE_VERSION

  struct Impl;

 private:
  GlContext() = default;
  std::unique_ptr<Impl> impl_;
  GlApi gl_;
  std::string platform_, renderer_, version_, vendor_, glsl_;
  friend struct ContextFactory;
};

}  // namespace peakcast::gpu
