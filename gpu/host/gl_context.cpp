#include "gpu/host/gl_context.h"

#include <dlfcn.h>

#include <cstdio>
#include <sstream>
#include <vector>

#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>

namespace peakcast::gpu {

namespace {

// OSMesa, from GL/osmesa.h (not included: it pulls in the legacy GL/gl.h beside glcorearb.h).
constexpr int kOsmesaFormat = 0x22, kOsmesaRgba = 0x1908, kOsmesaDepthBits = 0x30, kOsmesaStencilBits = 0x31,
              kOsmesaAccumBits = 0x32, kOsmesaProfile = 0x33, kOsmesaCoreProfile = 0x34,
              kOsmesaMajor = 0x36, kOsmesaMinor = 0x37;
using OSMesaContext = void*;
using PfnOsmesaCreateContextAttribs = OSMesaContext (*)(const int*, OSMesaContext);
using PfnOsmesaDestroyContext = void (*)(OSMesaContext);
using PfnOsmesaMakeCurrent = unsigned char (*)(OSMesaContext, void*, unsigned int, int, int);
using PfnOsmesaGetProcAddress = void (*(*)(const char*))();

void* openFirst(const std::vector<const char*>& names, std::string& tried) {
  for (const char* n : names) {
    if (void* h = dlopen(n, RTLD_NOW | RTLD_LOCAL)) return h;
    if (!tried.empty()) tried += ", ";
    tried += n;
  }
  return nullptr;
}

/// Parses "4.5 (Core Profile) Mesa 22.3.6" or "4.6.0 NVIDIA 550.54" into major, minor.
bool parseVersion(const std::string& v, int& major, int& minor) {
  return std::sscanf(v.c_str(), "%d.%d", &major, &minor) == 2;
}

}  // namespace

const char* glPlatformName(GlPlatform p) {
  switch (p) {
    case GlPlatform::kAuto: return "auto";
    case GlPlatform::kOsmesa: return "osmesa";
    case GlPlatform::kEglDevice: return "egl-device";
    case GlPlatform::kEglSurfaceless: return "egl-surfaceless";
  }
  return "?";
}

bool parseGlPlatform(const std::string& name, GlPlatform& out) {
  for (GlPlatform p : {GlPlatform::kAuto, GlPlatform::kOsmesa, GlPlatform::kEglDevice, GlPlatform::kEglSurfaceless})
    if (name == glPlatformName(p)) {
      out = p;
      return true;
    }
  return false;
}

struct GlContext::Impl {
  void* lib = nullptr;
  // OSMesa
  OSMesaContext osmesa = nullptr;
  PfnOsmesaDestroyContext osmesaDestroy = nullptr;
  PfnOsmesaMakeCurrent osmesaMakeCurrent = nullptr;
  std::vector<unsigned char> osmesaBuffer;
  // EGL
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  PFNEGLMAKECURRENTPROC eglMakeCurrent = nullptr;
  PFNEGLDESTROYCONTEXTPROC eglDestroyContext = nullptr;
  PFNEGLTERMINATEPROC eglTerminate = nullptr;

  ~Impl() {
    if (osmesa && osmesaDestroy) osmesaDestroy(osmesa);
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    if (display != EGL_NO_DISPLAY && eglTerminate) eglTerminate(display);
    // The library stays loaded: Mesa registers atexit handlers and thread-local state that
    // must outlive the context (dlclose here crashes at exit on some versions).
  }
};

/// Creates contexts; a friend of GlContext.
struct ContextFactory {
  using Result = Expected<std::unique_ptr<GlContext>>;

  static Status finish(GlContext& c, const GlContextOptions& o, const std::string& platform) {
    auto str = [&](GLenum e) {
      const GLubyte* s = c.gl_.GetString(e);
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
    };
    c.platform_ = platform;
    c.renderer_ = str(GL_RENDERER);
    c.version_ = str(GL_VERSION);
    c.vendor_ = str(GL_VENDOR);
    c.glsl_ = str(GL_SHADING_LANGUAGE_VERSION);
    int major = 0, minor = 0;
    if (!parseVersion(c.version_, major, minor) || major * 10 + minor < o.major * 10 + o.minor) {
      std::ostringstream s;
      s << platform << " gave OpenGL '" << c.version_ << "' (" << c.renderer_ << "), older than the " << o.major
        << "." << o.minor << " core profile the GLSL path needs";
      return Status::failure(s.str());
    }
    return Status::ok();
  }

  static Result osmesa(const GlContextOptions& o) {
    std::string tried;
    void* lib = openFirst({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}, tried);
    if (!lib) return Status::failure("OSMesa: cannot open " + tried + " (apt-get install libosmesa6)");
    auto create = reinterpret_cast<PfnOsmesaCreateContextAttribs>(dlsym(lib, "OSMesaCreateContextAttribs"));
    auto destroy = reinterpret_cast<PfnOsmesaDestroyContext>(dlsym(lib, "OSMesaDestroyContext"));
    auto makeCurrent = reinterpret_cast<PfnOsmesaMakeCurrent>(dlsym(lib, "OSMesaMakeCurrent"));
    auto getProc = reinterpret_cast<PfnOsmesaGetProcAddress>(dlsym(lib, "OSMesaGetProcAddress"));
    if (!create || !destroy || !makeCurrent || !getProc)
      return Status::failure("OSMesa: the library lacks OSMesaCreateContextAttribs (Mesa ≥ 12 needed)");
    const int attribs[] = {kOsmesaFormat, kOsmesaRgba, kOsmesaDepthBits, 0, kOsmesaStencilBits, 0, kOsmesaAccumBits, 0,
                           kOsmesaProfile, kOsmesaCoreProfile, kOsmesaMajor, o.major, kOsmesaMinor, o.minor, 0};
    std::unique_ptr<GlContext> c(new GlContext());
    c->impl_ = std::make_unique<GlContext::Impl>();
    c->impl_->lib = lib;
    c->impl_->osmesa = create(attribs, nullptr);
    if (!c->impl_->osmesa) {
      std::ostringstream s;
      s << "OSMesa: no OpenGL " << o.major << "." << o.minor << " core-profile context (OSMesaCreateContextAttribs failed)";
      return Status::failure(s.str());
    }
    c->impl_->osmesaDestroy = destroy;
    c->impl_->osmesaMakeCurrent = makeCurrent;
    c->impl_->osmesaBuffer.assign(4 * 4 * 4, 0);  // a 4×4 RGBA8 buffer: the caster renders into buffers, not here
    if (!makeCurrent(c->impl_->osmesa, c->impl_->osmesaBuffer.data(), GL_UNSIGNED_BYTE, 4, 4))
      return Status::failure("OSMesa: OSMesaMakeCurrent failed");
    const std::string missing = c->gl_.load([&](const char* n) { return reinterpret_cast<void*>(getProc(n)); });
    if (!missing.empty()) return Status::failure("OSMesa: the context lacks " + missing);
    if (Status s = finish(*c, o, "osmesa"); !s) return s;
    return c;
  }

  static Result egl(const GlContextOptions& o, bool device) {
    const std::string what = device ? "EGL device" : "EGL surfaceless";
    std::string tried;
    void* lib = openFirst({"libEGL.so.1", "libEGL.so"}, tried);
    if (!lib) return Status::failure(what + ": cannot open " + tried + " (apt-get install libegl1)");
    auto getProcAddress = reinterpret_cast<PFNEGLGETPROCADDRESSPROC>(dlsym(lib, "eglGetProcAddress"));
    if (!getProcAddress) return Status::failure(what + ": libEGL lacks eglGetProcAddress");
    auto sym = [&](const char* n) -> void* {
      if (void* p = dlsym(lib, n)) return p;
      return reinterpret_cast<void*>(getProcAddress(n));
    };
    auto queryString = reinterpret_cast<PFNEGLQUERYSTRINGPROC>(sym("eglQueryString"));
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(sym("eglGetPlatformDisplayEXT"));
    auto initialize = reinterpret_cast<PFNEGLINITIALIZEPROC>(sym("eglInitialize"));
    auto bindApi = reinterpret_cast<PFNEGLBINDAPIPROC>(sym("eglBindAPI"));
    auto chooseConfig = reinterpret_cast<PFNEGLCHOOSECONFIGPROC>(sym("eglChooseConfig"));
    auto createContext = reinterpret_cast<PFNEGLCREATECONTEXTPROC>(sym("eglCreateContext"));
    auto makeCurrent = reinterpret_cast<PFNEGLMAKECURRENTPROC>(sym("eglMakeCurrent"));
    auto destroyContext = reinterpret_cast<PFNEGLDESTROYCONTEXTPROC>(sym("eglDestroyContext"));
    auto terminate = reinterpret_cast<PFNEGLTERMINATEPROC>(sym("eglTerminate"));
    if (!queryString || !getPlatformDisplay || !initialize || !bindApi || !chooseConfig || !createContext ||
        !makeCurrent || !destroyContext || !terminate)
      return Status::failure(what + ": libEGL lacks EGL 1.4 entry points or eglGetPlatformDisplayEXT");

    std::unique_ptr<GlContext> c(new GlContext());
    c->impl_ = std::make_unique<GlContext::Impl>();
    c->impl_->lib = lib;
    c->impl_->eglMakeCurrent = makeCurrent;
    c->impl_->eglDestroyContext = destroyContext;
    c->impl_->eglTerminate = terminate;
    std::string platformName;
    if (device) {
      auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(sym("eglQueryDevicesEXT"));
      auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(sym("eglQueryDeviceStringEXT"));
      if (!queryDevices) return Status::failure(what + ": no EGL_EXT_device_enumeration");
      EGLDeviceEXT devices[16];
      EGLint n = 0;
      if (!queryDevices(16, devices, &n) || n == 0) return Status::failure(what + ": no EGL device");
      // A hardware device first: Mesa lists its software rasteriser as a device too.
      int chosen = -1, software = -1;
      for (int i = 0; i < n; ++i) {
        const char* ext = queryDeviceString ? queryDeviceString(devices[i], EGL_EXTENSIONS) : nullptr;
        const bool sw = ext && std::string(ext).find("EGL_MESA_device_software") != std::string::npos;
        if (sw && software < 0) software = i;
        if (!sw && chosen < 0) chosen = i;
      }
      if (chosen < 0 && o.platform == GlPlatform::kEglDevice) chosen = software;
      if (chosen < 0) return Status::failure(what + ": only software EGL devices");
      c->impl_->display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[chosen], nullptr);
      platformName = "egl-device";
    } else {
      c->impl_->display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      platformName = "egl-surfaceless";
    }
    if (c->impl_->display == EGL_NO_DISPLAY) return Status::failure(what + ": no display");
    EGLint eglMajor = 0, eglMinor = 0;
    if (!initialize(c->impl_->display, &eglMajor, &eglMinor)) {
      c->impl_->display = EGL_NO_DISPLAY;
      return Status::failure(what + ": eglInitialize failed");
    }
    if (!bindApi(EGL_OPENGL_API)) return Status::failure(what + ": eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint nConfigs = 0;
    const bool haveConfig = chooseConfig(c->impl_->display, configAttribs, &config, 1, &nConfigs) && nConfigs > 0;
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, o.major, EGL_CONTEXT_MINOR_VERSION, o.minor,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    // EGL_KHR_no_config_context lets a surfaceless context go without a config.
    c->impl_->context = createContext(c->impl_->display, haveConfig ? config : EGLConfig(nullptr), EGL_NO_CONTEXT,
                                      contextAttribs);
    if (c->impl_->context == EGL_NO_CONTEXT) {
      std::ostringstream s;
      s << what << ": no OpenGL " << o.major << "." << o.minor << " core-profile context (eglCreateContext failed)";
      return Status::failure(s.str());
    }
    if (!makeCurrent(c->impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, c->impl_->context))
      return Status::failure(what + ": eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context)");
    const std::string missing = c->gl_.load([&](const char* n) { return reinterpret_cast<void*>(getProcAddress(n)); });
    if (!missing.empty()) return Status::failure(what + ": the context lacks " + missing);
    if (Status s = finish(*c, o, platformName); !s) return s;
    return c;
  }
};

GlContext::~GlContext() = default;

bool GlContext::makeCurrent() const {
  if (!impl_) return false;
  if (impl_->osmesa)
    return impl_->osmesaMakeCurrent(impl_->osmesa, impl_->osmesaBuffer.data(), GL_UNSIGNED_BYTE, 4, 4) != 0;
  if (impl_->context != EGL_NO_CONTEXT)
    return impl_->eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context) != 0;
  return false;
}

Expected<std::unique_ptr<GlContext>> GlContext::create(const GlContextOptions& options) {
  if (options.major * 10 + options.minor < 43)
    return Status::badInput("the GLSL path needs OpenGL 4.3 or newer (compute shaders); asked for " +
                            std::to_string(options.major) + "." + std::to_string(options.minor));
  std::vector<GlPlatform> order;
  switch (options.platform) {
    case GlPlatform::kAuto: order = {GlPlatform::kEglDevice, GlPlatform::kOsmesa, GlPlatform::kEglSurfaceless}; break;
    default: order = {options.platform};
  }
  std::string reasons;
  for (GlPlatform p : order) {
    Expected<std::unique_ptr<GlContext>> c = p == GlPlatform::kOsmesa ? ContextFactory::osmesa(options)
                                                                       : ContextFactory::egl(options, p == GlPlatform::kEglDevice);
    if (c) return c;
    reasons += (reasons.empty() ? "" : "; ") + c.status().message();
  }
  std::ostringstream s;
  s << "no OpenGL " << options.major << "." << options.minor << " core-profile context for the GLSL path ("
    << glPlatformName(options.platform) << "): " << reasons;
  return Status::failure(s.str());
}

}  // namespace peakcast::gpu
