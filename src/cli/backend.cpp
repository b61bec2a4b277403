#include "cli/backend.h"

#ifdef PEAKCAST_HAVE_GPU
#include "gpu/host/gpu_renderer.h"
#endif

namespace peakcast::cli {

namespace {
const char* const kNoGlsl =
    "--backend gpu: this peakcast was built without the GLSL path (configure with libosmesa6-dev or libegl-dev "
    "installed)";
}  // namespace

#ifdef PEAKCAST_HAVE_GPU
struct Backend::Gl {
  gpu::GpuOptions options;
  std::unique_ptr<gpu::GpuRenderer> renderer;
  Status failed;  ///< a context that could not be created is not retried
};
#else
struct Backend::Gl {};
#endif

Backend::~Backend() = default;

Expected<std::unique_ptr<Backend>> Backend::create(const BackendChoice& choice) {
  if (choice.name != "cpu" && choice.name != "gpu")
    return Status::badInput("--backend " + choice.name + ": must be cpu or gpu");
  std::unique_ptr<Backend> b(new Backend());
  b->choice_ = choice;
  b->gpu_ = choice.name == "gpu";
  if (!b->gpu_) return b;
#ifdef PEAKCAST_HAVE_GPU
  b->gl_ = std::make_unique<Gl>();
  if (!gpu::parseGlPlatform(choice.glPlatform, b->gl_->options.context.platform))
    return Status::badInput("--gl-platform " + choice.glPlatform + ": must be auto, osmesa, egl-device or egl-surfaceless");
  b->gl_->options.exactTrilinear = choice.exactTrilinear;
  return b;
#else
  return Status::failure(kNoGlsl);
#endif
}

Status Backend::openGl() {
#ifdef PEAKCAST_HAVE_GPU
  if (gl_->renderer) return Status::ok();
  if (!gl_->failed) return gl_->failed;
  Expected<std::unique_ptr<gpu::GpuRenderer>> r = gpu::GpuRenderer::create(gl_->options);
  if (!r) return gl_->failed = r.status();
  gl_->renderer = std::move(*r);
  return Status::ok();
#else
  return Status::failure(kNoGlsl);
#endif
}

Expected<Film> Backend::render(const Scene& scene, RenderStats* stats, const RenderProgress* progress) {
  if (!gpu_) return peakcast::render(scene, stats, progress);
#ifdef PEAKCAST_HAVE_GPU
  if (Status s = openGl(); !s) return s;
  gpu::GpuInfo gi;
  Expected<Film> f = gl_->renderer->render(scene, stats, &gi);
  if (f)
    info_ = {{"platform", gi.platform}, {"renderer", gi.renderer}, {"version", gi.version},
             {"vendor", gi.vendor}, {"glsl_version", gi.glsl}, {"precision", "float"},
             {"exact_trilinear", gi.exactTrilinear}, {"context_seconds", gi.contextSeconds},
             {"compile_seconds", gi.compileSeconds}, {"upload_seconds", gi.uploadSeconds}};
  return f;
#else
  return Status::failure(kNoGlsl);
#endif
}

Expected<ProbeResult> Backend::probe(const Scene& scene, int x, int y) {
  if (!gpu_) return probePixel(scene, x, y);
#ifdef PEAKCAST_HAVE_GPU
  if (Status s = openGl(); !s) return s;
  return gl_->renderer->probe(scene, x, y);
#else
  return Status::failure(kNoGlsl);
#endif
}

}  // namespace peakcast::cli
