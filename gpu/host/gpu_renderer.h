// peakcast — the GLSL ray caster's public entry point: renders a Scene on an OpenGL 4.5
// compute shader (OSMesa/llvmpipe anywhere, EGL on a GPU) into the same Film the CPU
// renderer fills, for checking a GPU implementation against the CPU reference (gpu/README.md).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gpu/host/gl_context.h"
#include "peakcast/image.h"
#include "peakcast/modes.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::gpu {

struct GpuOptions {
  GlContextOptions context;
  /// Reconstruct channels (and the preclass table) with texelFetch and the CPU's lerp order
  /// instead of GL_LINEAR: removes the texture unit's weight rounding (8-bit fractions on
  /// NVIDIA) from comparisons. Off by default: the issue asks for hardware filtering.
  bool exactTrilinear = false;
  int tileSize = 256;  ///< pixels per dispatch side (keeps single dispatches short)
};

/// What the GPU run was and what it cost, recorded beside the image.
struct GpuInfo {
  std::string platform, renderer, version, vendor, glsl;
  double contextSeconds = 0.0, compileSeconds = 0.0, uploadSeconds = 0.0, renderSeconds = 0.0;
  bool exactTrilinear = false;
};

/// The DVR modes the GLSL path implements, in DESIGN.md's order.
const std::vector<Mode>& gpuModes();
bool gpuSupportsMode(Mode mode);
/// "postclass, preclass, …" for messages.
std::string gpuModeList();

/// A context plus compiled programs, reused across renders (a test renders many scenes).
class GpuRenderer {
 public:
  /// Creates the GL context (kFailure with every platform's reason when there is none).
  static Expected<std::unique_ptr<GpuRenderer>> create(const GpuOptions& options = {});
  ~GpuRenderer();

  /// Renders `scene` in float (whatever render.precision says). Fails with kBadInput for a
  /// scene the CPU renderer refuses, and for a mode or TF the GLSL path does not implement
  /// (the message lists the GPU's modes); kFailure for GL errors (shader log with file:line).
  /// Fills `stats` like render().
  Expected<Film> render(const Scene& scene, RenderStats* stats = nullptr, GpuInfo* info = nullptr);

  /// `peakcast probe --backend gpu`: traces pixel (x, y) (row 0 at the top) with the GLSL
  /// path — the same program as render() plus a debug SSBO (PC_PROBE) that the probed
  /// invocation fills — and returns its ray (t_in, t_out, the lattice, as the shader computed
  /// them) and, per segment, t0, t1, ℓ, last, f0, f1 (re-read through the shader's pcPoint),
  /// the spline stencil, TF samples, solver iterations, capped, α, premultiplied colour,
  /// t_shade, the running colour and T. Not recorded on the GPU: the composited peaks (listed
  /// in ProbeResult::nullFields for the peak modes). At most `maxSegments` records: beyond,
  /// segmentsTruncated is set and segmentCount still counts every segment marched. `rgba`,
  /// `depth`, `samples` are the probed invocation's pixel. kBadInput for a pixel outside the
  /// image or a scene render() refuses.
  Expected<ProbeResult> probe(const Scene& scene, int x, int y, int maxSegments = 1 << 16, GpuInfo* info = nullptr);

  const GlContext& context() const;

  struct Impl;

 private:
  GpuRenderer() = default;
  std::unique_ptr<Impl> impl_;
};

/// One-shot: creates a renderer and renders (the CLI's `--backend gpu`).
Expected<Film> renderGpu(const Scene& scene, const GpuOptions& options, RenderStats* stats = nullptr,
                         GpuInfo* info = nullptr);

/// One-shot probe (the CLI's `probe --backend gpu`).
Expected<ProbeResult> probeGpu(const Scene& scene, const GpuOptions& options, int x, int y, GpuInfo* info = nullptr);

}  // namespace peakcast::gpu
