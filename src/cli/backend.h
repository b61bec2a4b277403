// peakcast — the renderer a command runs on, chosen once from --backend (cpu | gpu) and the GL
// options: the only place that knows whether this build has the GLSL path (gpu/), so the
// commands (render, probe, sweep, conformance) carry no #ifdef.
#pragma once

#include <memory>
#include <string>

#include "core/json_reader.h"
#include "peakcast/image.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::cli {

/// The command-line choice: --backend, --gl-platform, --gpu-exact-trilinear.
struct BackendChoice {
  std::string name = "cpu";          ///< cpu | gpu
  std::string glPlatform = "auto";   ///< auto | osmesa | egl-device | egl-surfaceless
  bool exactTrilinear = false;       ///< gpu: texelFetch and the CPU's lerp order instead of GL_LINEAR
};

class Backend {
 public:
  /// Validates the choice: kBadInput naming --backend or --gl-platform for a bad value, kFailure
  /// for "gpu" in a build without the GLSL path. The GL context is created on the first render
  /// or probe (a sweep whose rows are all CPU rows never opens one), then kept for every call.
  static Expected<std::unique_ptr<Backend>> create(const BackendChoice& choice);
  ~Backend();

  bool gpu() const { return gpu_; }
  const char* name() const { return gpu_ ? "gpu" : "cpu"; }

  /// Renders on the chosen path (GLSL: always float, whatever render.precision says).
  Expected<Film> render(const Scene& scene, RenderStats* stats = nullptr, const RenderProgress* progress = nullptr);
  /// Traces pixel (x, y) on the chosen path.
  Expected<ProbeResult> probe(const Scene& scene, int x, int y);
  /// The GL context and the last render's setup times (platform, renderer, version, vendor,
  /// GLSL version, compile and upload seconds); null on the CPU path.
  const io::Json& info() const { return info_; }

  struct Gl;  ///< the GLSL renderer (backend.cpp)

 private:
  Backend() = default;
  Status openGl();
  bool gpu_ = false;
  BackendChoice choice_;
  std::unique_ptr<Gl> gl_;
  io::Json info_;
};

}  // namespace peakcast::cli
