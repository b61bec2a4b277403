#include "gpu/host/gpu_renderer.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <map>
#include <sstream>
#include <variant>

#include "gpu/host/pc_layout.h"
#include "glsl_shared/pc_camera.h"
#include "gpu/host/shader_program.h"
#include "gpu/host/tf_codegen.h"
#include "integrators/registry.h"
#include "volume/analytic.h"

namespace peakcast::gpu {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// docs/algorithms.md §14.1 (as the CPU renderer): a ray with more than 2^31 segments is refused.
constexpr double kMaxSegmentsPerRay = 2147483648.0;

/// The mode whose GLSL file (ModeT::kGlsl, gpu/shaders/modes/) renders `o`: the mode itself, but
/// preint `exact` is chord-integrate's computation with M = 1 (I3), as on the CPU.
Mode glslKernel(const RenderOptions& o) {
  return o.mode == Mode::kPreint && o.preint.variant == PreintVariant::kExact ? Mode::kChordIntegrate : o.mode;
}

std::string_view glslFile(Mode m) {
  return dispatchMode(m, [](auto tag) { return glslFileOf<decltype(tag)>(); });
}

int pcLaw(OpacityLawKind k) {
  switch (k) {
    case OpacityLawKind::kNative: return PC_LAW_NATIVE;
    case OpacityLawKind::kVtk: return PC_LAW_VTK;
    case OpacityLawKind::kOspray: return PC_LAW_OSPRAY;
    case OpacityLawKind::kVoreen: return PC_LAW_VOREEN;
    case OpacityLawKind::kInviwo: return PC_LAW_INVIWO;
  }
  return PC_LAW_NATIVE;
}

int pcCorrection(OpacityCorrection c) {
  switch (c) {
    case OpacityCorrection::kExact: return PC_CORR_EXACT;
    case OpacityCorrection::kPow: return PC_CORR_POW;
    case OpacityCorrection::kNone: return PC_CORR_NONE;
  }
  return PC_CORR_EXACT;
}

dvec4 d4(const glm::dvec3& v) { return dvec4(v.x, v.y, v.z, 0.0); }
vec4 f4(const glm::dvec3& v) { return vec4(float(v.x), float(v.y), float(v.z), 0.0f); }
float invRangeOf(double lo, double hi) { return float(hi > lo ? 1.0 / (hi - lo) : 0.0); }

/// Owns GL objects of one render; deletes them on scope exit.
struct GlObjects {
  const GlApi& gl;
  std::vector<GLuint> textures, buffers;
  explicit GlObjects(const GlApi& g) : gl(g) {}
  ~GlObjects() {
    if (!textures.empty()) gl.DeleteTextures(GLsizei(textures.size()), textures.data());
    if (!buffers.empty()) gl.DeleteBuffers(GLsizei(buffers.size()), buffers.data());
  }
  GLuint texture(GLenum unit, GLenum target) {
    GLuint t = 0;
    gl.GenTextures(1, &t);
    textures.push_back(t);
    gl.ActiveTexture(GL_TEXTURE0 + unit);
    gl.BindTexture(target, t);
    return t;
  }
  GLuint buffer(GLuint binding, const void* data, std::size_t bytes, GLenum usage) {
    GLuint b = 0;
    gl.GenBuffers(1, &b);
    buffers.push_back(b);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, b);
    gl.BufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(bytes), data, usage);
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, b);
    return b;
  }
};

/// Filtering and clamp-to-edge of the bound texture (§1.2/§1.3 conventions, gpu/README.md).
void setSampling(const GlApi& gl, GLenum target, bool linear) {
  const GLint f = linear ? GL_LINEAR : GL_NEAREST;
  gl.TexParameteri(target, GL_TEXTURE_MIN_FILTER, f);
  gl.TexParameteri(target, GL_TEXTURE_MAG_FILTER, f);
  gl.TexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(target, GL_TEXTURE_BASE_LEVEL, 0);
  gl.TexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
}

Status glStatus(const GlApi& gl, const std::string& what) {
  const GLenum e = gl.GetError();
  if (e == GL_NO_ERROR) return Status::ok();
  std::ostringstream s;
  s << "OpenGL error 0x" << std::hex << e << std::dec << " while " << what;
  return Status::failure(s.str());
}

/// Shader::Shader's choice of normal rule and channels (src/integrators/shading.h), as indices.
struct ShadeSetup {
  int rule = PC_NORMAL_CHANNEL;
  struct Ch {
    int channel;
    double lo, hi, delta;
  };
  std::vector<Ch> channels;
};

ShadeSetup shadeSetup(const Scene& scene) {
  ShadeSetup s;
  const ShadingOptions& o = scene.render.shading;
  if (!o.enabled) return s;
  const Volume& v = *scene.volume;
  const TfSpace& space = scene.tfSpace;
  if (o.normal == ShadingNormal::kTfGradient) {
    s.rule = PC_NORMAL_TF_GRADIENT;
    return s;
  }
  if (o.normal == ShadingNormal::kAverage) {
    s.rule = PC_NORMAL_AVERAGE;
    for (const TfAxis& a : space.axes) s.channels.push_back({a.channelIndex, a.valueLo(), a.valueHi(), 0.0});
    return s;
  }
  if (!o.gradientChannel.empty() || space.dims() == 1) {
    const int idx = o.gradientChannel.empty() ? space.axes[0].channelIndex : v.findChannel(o.gradientChannel);
    double lo = v.channels[std::size_t(idx)].lo, hi = v.channels[std::size_t(idx)].hi;
    for (const TfAxis& a : space.axes)
      if (a.channelIndex == idx) lo = a.valueLo(), hi = a.valueHi();
    s.channels.push_back({idx, lo, hi, 0.0});
    return s;
  }
  s.rule = PC_NORMAL_SELECT;
  for (int m = 0; m < space.dims(); ++m) {
    const TfAxis& a = space.axes[std::size_t(m)];
    s.channels.push_back({a.channelIndex, a.valueLo(), a.valueHi(), 1.0 / tfAxisResolution(scene.tf, m)});
  }
  return s;
}

/// The scene's reconstruction as GLSL with constant slots (so each texture() has one sampler
/// and only the fields present are compiled): pcChannelValue over the slots, pcPoint over the
/// axes (TfSpaceSampler::eval).
std::string sceneCode(const PcParams& P, int M, int slots, bool halfTexel) {
  // Under render.volume_box opengl-half-texel analytic fields read the point clamped onto the
  // node hull (pcAnalyticPoint); the default program text is unchanged.
  const char* at = halfTexel ? "pcAnalyticPoint(p)" : "p";
  std::ostringstream c;
  c << "// Generated for this scene's channels and TF-space axes (gpu/host/gpu_renderer.cpp).\n";
  c << "float pcChannelValue(int slot, vec3 p) {\n";
  for (int s = 0; s < slots; ++s) {
    c << "  if (slot == " << s << ") return ";
    switch (P.channels[s].info.x) {
      case PC_FIELD_GRID: c << "pcGridValue(" << s << ", uChannel[" << s << "], p)"; break;
      case PC_FIELD_MARSCHNER_LOBB: c << "pcMarschnerLobb(" << s << ", " << at << ")"; break;
      case PC_FIELD_RAMP: c << "pcRamp(" << s << ", " << at << ")"; break;
      default: c << "pcSphere(" << s << ", " << at << ")"; break;
    }
    c << ";\n";
  }
  c << "  return 0.0f;\n}\n\n";
  c << "vec4 pcPoint(vec3 p) {\n  vec4 u = vec4(0.0f);\n  float g = 0.0f;\n";
  for (int m = 0; m < M; ++m) {
    const ivec4 info = P.axes[m].info;
    const std::string norm = "P.axes[" + std::to_string(m) + "].norm";
    if (info.y == PC_AXIS_CHANNEL) {
      c << "  u[" << m << "] = pcNormalise(" << norm << ".x, " << norm << ".y, pcChannelValue(" << info.x << ", p));\n";
      continue;
    }
    if (info.z == 0) c << "  g = pcGradientMagnitudePerVoxel(" << info.x << ", " << norm << ".z, p);\n";
    c << "  u[" << m << "] = " << (info.y == PC_AXIS_INVERSE_GRADIENT ? "1.0f - " : "") << "pcNormalise(" << norm
      << ".x, " << norm << ".y, g);\n";
  }
  c << "  return u;\n}\n\n";
  return c.str();
}

}  // namespace

const std::vector<Mode>& gpuModes() {
  // Every DVR mode with a GLSL file, in modes.h's order.
  static const std::vector<Mode> modes = [] {
    std::vector<Mode> out;
    for (const ModeInfo& m : kModes)
      if (!glslFile(m.mode).empty()) out.push_back(m.mode);
    return out;
  }();
  return modes;
}

bool gpuSupportsMode(Mode mode) {
  return std::find(gpuModes().begin(), gpuModes().end(), mode) != gpuModes().end();
}

std::string gpuModeList() {
  std::string s;
  for (Mode m : gpuModes()) s += (s.empty() ? "" : ", ") + std::string(modeName(m));
  return s;
}

struct GpuRenderer::Impl {
  GpuOptions options;
  std::unique_ptr<GlContext> context;
  std::map<std::string, GLuint> programs;  // by expanded source text
  ~Impl() {
    if (context && context->makeCurrent())
      for (auto& [text, program] : programs) context->gl().DeleteProgram(program);
  }
};

GpuRenderer::~GpuRenderer() = default;

namespace {

/// A probe request (GpuRenderer::probe): the pixel, the record capacity and the result.
struct ProbeTarget {
  int x = 0, y = 0;
  int capacity = 0;
  ProbeResult* out = nullptr;
};

/// The context's identity and the setup times, for GpuInfo (nothing when info is null).
void fillGpuInfo(const GpuRenderer::Impl& impl, double compileSeconds, double uploadSeconds, GpuInfo* info) {
  if (!info) return;
  const GlContext& c = *impl.context;
  info->platform = c.platform();
  info->renderer = c.renderer();
  info->version = c.version();
  info->vendor = c.vendor();
  info->glsl = c.glslVersion();
  info->compileSeconds = compileSeconds;
  info->uploadSeconds = uploadSeconds;
  info->exactTrilinear = impl.options.exactTrilinear;
}

/// render() and probe(): one body, so a probe runs the render's program, tables and uploads
/// (plus PC_PROBE). With `probe`, only its pixel is dispatched and the film stays empty.
Expected<Film> runGlsl(GpuRenderer::Impl& impl, const Scene& scene, RenderStats* stats, GpuInfo* info,
                       const ProbeTarget* probe);

}  // namespace

const GlContext& GpuRenderer::context() const { return *impl_->context; }

Expected<std::unique_ptr<GpuRenderer>> GpuRenderer::create(const GpuOptions& options) {
  Expected<std::unique_ptr<GlContext>> c = GlContext::create(options.context);
  if (!c) return c.status();
  std::unique_ptr<GpuRenderer> r(new GpuRenderer());
  r->impl_ = std::make_unique<Impl>();
  r->impl_->options = options;
  r->impl_->context = std::move(*c);
  return r;
}

Expected<Film> GpuRenderer::render(const Scene& scene, RenderStats* stats, GpuInfo* info) {
  return runGlsl(*impl_, scene, stats, info, nullptr);
}

Expected<ProbeResult> GpuRenderer::probe(const Scene& scene, int x, int y, int maxSegments, GpuInfo* info) {
  if (Status st = checkProbePixel(scene, x, y); !st) return st;
  ProbeResult result;
  result.x = x;
  result.y = y;
  const ProbeTarget target{x, y, std::max(1, maxSegments), &result};
  Expected<Film> f = runGlsl(*impl_, scene, nullptr, info, &target);
  if (!f) return f.status();
  return result;
}

namespace {

/// What the GLSL path refuses before any GL call: a mode it has no file for, and rays whose
/// segment count or lattice index its arithmetic cannot hold.
Status checkGlslScene(const Scene& scene, const std::string& where, Mode kernel) {
  const RenderOptions& opt = scene.render;
  if (opt.isosurfaceMesh)
    return Status::badInput(where + ": render.mode = isosurface-mesh: not a DVR mode: the isosurface-mesh oracle runs "
                            "on the CPU only (GLSL modes: " + gpuModeList() + ")");
  if (glslFile(kernel).empty())
    return Status::badInput(where + ": render.mode = " + std::string(modeName(opt.mode)) +
                            ": not implemented on the GPU backend (GLSL modes: " + gpuModeList() +
                            "); render it with --backend cpu");
  const Volume& vol = *scene.volume;
  // The box rays are clipped to and gradient stencils clamp into (render.volume_box, §1.2).
  const glm::dvec3 boxLo = vol.boxLo(opt.volumeBox), boxHi = vol.boxHi(opt.volumeBox);
  const glm::dvec3 diag = boxHi - boxLo;
  if (std::sqrt(diag.x * diag.x + diag.y * diag.y + diag.z * diag.z) / opt.dt + 2.0 > kMaxSegmentsPerRay)
    return Status::badInput(where + ": render.dt: a ray through the box would have more than 2^31 segments (docs/algorithms.md §14.1)");
  {
    // pcLatticeRange holds k in a double: exact while |t/Δt| < 2^52. t never exceeds the
    // distance from the eye (or the image plane) to the farthest box corner.
    double tMax = 0.0;
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? boxHi.x : boxLo.x, (c & 2) ? boxHi.y : boxLo.y, (c & 4) ? boxHi.z : boxLo.z);
      tMax = std::max(tMax, glm::length(corner - scene.camera.eye));
    }
    if (!(tMax / opt.dt < 4503599627370496.0))
      return Status::badInput(where + ": render.dt: the box lies more than 2^52·Δt from the eye; the GLSL path's "
                                      "lattice index (a double) would not be exact there");
  }
  return Status::ok();
}

/// What the mode's own buildTables (src/integrators) produced, in the forms the GLSL path
/// uploads: the same validation as the CPU renderer (M = 1 for preint, a texture TF for the
/// scanline modes, …) and the same tables.
struct GlslTables {
  std::vector<float> preclassNodes, preintEntries;
  std::vector<double> boxData;  ///< preint-box: sat, rows, cols, texel (pcBox*Base in modes/preint_box.glsl)
  int boxW0 = 0, boxW1 = 0;
  PeakTable peakTable;                    ///< peak1d
  std::vector<PeakTable> separablePeaks;  ///< peak-separable, per axis
  int preintW = 0;
  double preintDt = 0.0;
  double seconds = 0.0;
};

Expected<GlslTables> buildGlslTables(const Scene& scene, Mode kernel) {
  const RenderOptions& opt = scene.render;
  // ---- tables the mode needs, built by the CPU modes' own code --------------------------
  const auto tTables = Clock::now();
  GlslTables out;
  // Named references, not a structured binding: lambdas capture these (clang 14 refuses bindings).
  std::vector<float>& preclassNodes = out.preclassNodes;
  std::vector<float>& preintEntries = out.preintEntries;
  std::vector<double>& boxData = out.boxData;
  int& boxW0 = out.boxW0;
  int& boxW1 = out.boxW1;
  PeakTable& peakTable = out.peakTable;
  std::vector<PeakTable>& separablePeaks = out.separablePeaks;
  int& preintW = out.preintW;
  double& preintDt = out.preintDt;
  double& seconds = out.seconds;
  Status tableStatus;
  // Every mode's own buildTables (src/integrators): the same validation as the CPU renderer
  // (M = 1 for preint, a texture TF for the scanline modes, …) and the same tables.
  dispatchMode(opt.mode, [&](auto modeTag) {
    using ModeT = decltype(modeTag);
    std::visit(
        [&](const auto& tf) {
          Expected<typename ModeT::Tables> t = ModeT::buildTables(scene, tf);
          if (!t) return void(tableStatus = t.status());
          if constexpr (std::is_same_v<ModeT, Peak1d>) {
            peakTable = t->peaks;
          } else if constexpr (std::is_same_v<ModeT, PeakSeparable>) {
            separablePeaks = t->channels;
          } else if constexpr (std::is_same_v<ModeT, PreintBox>) {
            boxW0 = t->w0;
            boxW1 = t->w1;
            for (const auto* part : {&t->sat, &t->rows, &t->cols, &t->texel})
              for (int c = 0; c < 4; ++c) boxData.insert(boxData.end(), (*part)[c].begin(), (*part)[c].end());
          } else if constexpr (std::is_same_v<ModeT, Preclass>) {
            preclassNodes.assign(t->nodes.begin(), t->nodes.end());
          } else if constexpr (std::is_same_v<ModeT, Preint>) {
            if (kernel != Mode::kPreint) return;  // variant exact: no table
            const PreintTable& pt = t->table;
            preintW = pt.resolution;
            preintDt = pt.dt;
            preintEntries.resize(std::size_t(preintW) * preintW * 4);
            for (std::size_t k = 0; k < pt.entries.size(); ++k) {
              const PreintEntry& e = pt.entries[k];
              preintEntries[4 * k + 0] = float(e.color[0]);
              preintEntries[4 * k + 1] = float(e.color[1]);
              preintEntries[4 * k + 2] = float(e.color[2]);
              preintEntries[4 * k + 3] = float(e.alpha);
            }
          }
        },
        scene.tf);
  });
  if (!tableStatus) return tableStatus;
  seconds = since(tTables);
  return out;
}

/// The parameter block and the channel slots it binds: every channel an axis, a derived axis or
/// the shading reads, once.
struct GlslParams {
  PcParams P{};
  std::map<int, int> slotOf;
  std::vector<int> slotChannel;
  ShadeSetup shade;
};

Expected<GlslParams> fillGlslParams(const Scene& scene, const GlslTables& tables, const std::string& where) {
  const RenderOptions& opt = scene.render;
  const Volume& vol = *scene.volume;
  const glm::dvec3 boxLo = vol.boxLo(opt.volumeBox), boxHi = vol.boxHi(opt.volumeBox);
  const int M = scene.tfSpace.dims();
  const int preintW = tables.preintW;
  const double preintDt = tables.preintDt;
  GlslParams out;
  PcParams& P = out.P;
  std::map<int, int>& slotOf = out.slotOf;
  std::vector<int>& slotChannel = out.slotChannel;
  const Camera& cam = scene.camera;
  P.camera = pcCameraOf(cam);
  P.boxLo = d4(boxLo);
  P.boxHi = d4(boxHi);
  P.march = dvec4(opt.dt, scene.dtRef(), opt.ds, opt.ert);
  P.texExtent = d4(glm::dvec3(vol.dims) * vol.spacing);
  P.gridOrigin = f4(vol.origin);
  P.gridInvSpacing = f4(1.0 / vol.spacing);
  P.gridSpacing = f4(vol.spacing);
  P.gridBoxLo = f4(boxLo);
  P.gridBoxHi = f4(boxHi);
  P.nodeLo = f4(vol.boxLo());
  P.nodeHi = f4(vol.boxHi());
  P.gridDims = vec4(float(vol.dims.x), float(vol.dims.y), float(vol.dims.z), 0.0f);
  P.dims = ivec4(vol.dims.x, vol.dims.y, vol.dims.z, 0);
  for (int m = 0; m < M; ++m) P.tfRes[m] = float(tfAxisResolution(scene.tf, m));
  P.background = vec4(f4(opt.background));
  P.dtRef = float(scene.dtRef());
  P.vtkUnitDistance = float(opt.vtkUnitDistance);
  P.osprayDensityScale = float(opt.osprayDensityScale);
  P.ds = float(opt.ds);
  P.shading = vec4(float(opt.shading.ka), float(opt.shading.kd), float(opt.shading.ks), float(opt.shading.shininess));
  P.preintRes = float(preintW);
  P.preintDt = float(preintDt);
  P.ert = float(opt.ert);
  P.image = ivec4(cam.width, cam.height, 0, 0);
  P.opacityLaw = pcLaw(opt.opacityLaw);
  P.correction = pcCorrection(opt.correction);
  P.tagMid = opt.tagRule == TagRule::kMid ? 1 : 0;
  P.peakCorrected = opt.peakOpacity == PeakOpacity::kCorrected ? 1 : 0;
  P.chordLiteral = opt.chordStepping == ChordStepping::kLiteral ? 1 : 0;
  P.splinePaperTangents = opt.splineTangents == SplineTangents::kPaperLiteral ? 1 : 0;
  P.splinePolygonLength = opt.splineLength == SplineLength::kPolygon ? 1 : 0;
  P.maxTfSamples = int(std::min<std::int64_t>(opt.maxTfSamples, INT_MAX));

  // Channel slots: every channel an axis, a derived axis or the shading reads, once.
  auto slot = [&](int channel) {
    auto it = slotOf.find(channel);
    if (it != slotOf.end()) return it->second;
    const int s = int(slotChannel.size());
    slotOf[channel] = s;
    slotChannel.push_back(channel);
    return s;
  };
  const TfAxis* previousDerived = nullptr;
  for (int m = 0; m < M; ++m) {
    const TfAxis& a = scene.tfSpace.axes[std::size_t(m)];
    PcAxis& pa = P.axes[m];
    pa.info = ivec4(slot(a.channelIndex),
                    a.kind == TfAxisKind::kChannel ? PC_AXIS_CHANNEL
                    : a.kind == TfAxisKind::kGradientMagnitude ? PC_AXIS_GRADIENT
                                                                : PC_AXIS_INVERSE_GRADIENT,
                    0, 0);
    pa.norm = vec4(float(a.lo), invRangeOf(a.lo, a.hi), 0.0f, 0.0f);
    if (a.derived()) {
      pa.norm.z = invRangeOf(a.baseLo, a.baseHi);
      // ĝ and 1 − ĝ of one base channel share one gradient (TfSpaceSampler).
      pa.info.z = previousDerived && previousDerived->channelIndex == a.channelIndex &&
                          previousDerived->baseLo == a.baseLo && previousDerived->baseHi == a.baseHi
                      ? 1
                      : 0;
      previousDerived = &a;
    }
  }
  out.shade = shadeSetup(scene);
  const ShadeSetup& shade = out.shade;
  P.shadingOn = opt.shading.enabled ? 1 : 0;
  P.normalRule = shade.rule;
  P.shadeChannelCount = int(shade.channels.size());
  P.preintNearest = opt.preint.lookup == PreintLookup::kNearest ? 1 : 0;
  for (std::size_t k = 0; k < shade.channels.size() && k < PC_MAX_DIMS; ++k) {
    P.shadeChannels[k].info = ivec4(slot(shade.channels[k].channel), 0, 0, 0);
    P.shadeChannels[k].norm = vec4(invRangeOf(shade.channels[k].lo, shade.channels[k].hi),
                                   float(shade.channels[k].delta), 0.0f, 0.0f);
  }
  if (slotChannel.size() > PC_MAX_CHANNELS)
    return Status::badInput(where + ": the GLSL path binds at most " + std::to_string(PC_MAX_CHANNELS) + " channels");
  for (std::size_t s = 0; s < slotChannel.size(); ++s) {
    const Channel& ch = vol.channels[std::size_t(slotChannel[s])];
    PcChannel& pc = P.channels[s];
    if (ch.kind == FieldKind::kGrid) {
      pc.info = ivec4(PC_FIELD_GRID, int(s), 0, 0);
      continue;
    }
    const AnalyticField f(vol, ch);
    pc.lo = f4(f.lo);
    pc.extent = f4(f.extent);
    pc.ramp = vec4(float(f.rampGradient.x), float(f.rampGradient.y), float(f.rampGradient.z), float(f.rampMin));
    pc.sphere = vec4(float(f.centre.x), float(f.centre.y), float(f.centre.z), float(f.rmax));
    pc.ml = vec4(float(2 * kPi * f.fM), float(kPi / 2), float(f.alpha), float(2 * (1 + f.alpha)));
    pc.misc = vec4(float(f.rampRange), 0.0f, 0.0f, 0.0f);
    const int kind = f.kind == FieldKind::kMarschnerLobb ? PC_FIELD_MARSCHNER_LOBB
                     : f.kind == FieldKind::kRamp        ? PC_FIELD_RAMP
                                                         : PC_FIELD_SPHERE;
    pc.info = ivec4(kind, int(s), f.permute ? 1 : 0, 0);
  }

  return out;
}

/// The program for this scene's structure: the defines (mode options, shading, channel slots),
/// the generated scene code and TF, the mode's own file as mode.glsl; compiled once per source
/// text and cached in `impl`. Appends the mode's peak records to `tfProgram`.
Expected<GLuint> glslProgram(GpuRenderer::Impl& impl, const Scene& scene, Mode kernel, const GlslParams& params,
                             const GlslTables& tables, TfProgram& tfProgram, bool probe, double* compileSeconds) {
  const RenderOptions& opt = scene.render;
  const GlApi& gl = impl.context->gl();
  const int M = scene.tfSpace.dims();
  const bool halfTexel = opt.volumeBox == VolumeBox::kOpenGlHalfTexel;
  const PcParams& P = params.P;
  const std::map<int, int>& slotOf = params.slotOf;
  const std::vector<int>& slotChannel = params.slotChannel;
  const ShadeSetup& shade = params.shade;
  const PeakTable& peakTable = tables.peakTable;
  const std::vector<PeakTable>& separablePeaks = tables.separablePeaks;
  TfProgram* tfp = &tfProgram;
  const auto tCompile = Clock::now();
  std::ostringstream defines;
  defines << "#define PC_M " << M << "\n#define PC_SHADING "
          << (opt.shading.enabled ? 1 : 0) << "\n#define PC_NORMAL " << shade.rule << "\n#define PC_NUM_SHADE "
          << shade.channels.size() << "\n";
  for (std::size_t k = 0; k < shade.channels.size(); ++k)
    defines << "#define PC_SHADE_SLOT" << k << " " << slotOf.at(shade.channels[k].channel) << "\n";
  if (impl.options.exactTrilinear) defines << "#define PC_EXACT_TRILINEAR 1\n";
  if (halfTexel) defines << "#define PC_VOLUME_BOX_HALF_TEXEL 1\n";
  if (probe) defines << "#define PC_PROBE 1\n";
  if (kernel == Mode::kPeak1d) {
    const Peak1dOptions& po = opt.peak1d;
    defines << "#define PC_PEAK_FIRST " << tfp->records.size() << "\n#define PC_PEAK_COUNT "
            << peakTable.peaks.size() << "\n#define PC_PEAK_MAX " << peakTable.maxPeaks << "\n#define PC_PEAK_TABLE "
            << (po.detection == PeakDetection::kTable ? 1 : 0) << "\n#define PC_PEAK_TABLE_RES "
            << std::max(1, peakTable.resolution) << "\n#define PC_PEAK_REFERENCE "
            << (po.solver == PeakSolver::kReference ? 1 : 0) << "\n#define PC_PEAK_ITERATIONS " << po.iterations
            << "\n#define PC_PEAK_REPLACES " << (po.peakReplacesRegular ? 1 : 0) << "\n";
    for (const Peak& p : peakTable.peaks) {
      PcLobe r;
      r.mean = vec4(float(p.value), p.dirac ? 1.0f : 0.0f, float(p.alpha), 0.0f);
      r.sigma = vec4(0.0f);
      r.colorHeight = vec4(float(p.color.x), float(p.color.y), float(p.color.z), 0.0f);
      tfp->records.push_back(r);
    }
  }
  if (kernel == Mode::kPeakSeparable) {
    defines << "#define PC_BISECT_REFERENCE " << (opt.bisectionSolver == PeakSolver::kReference ? 1 : 0)
            << "\n#define PC_BISECT_STEPS " << std::clamp(opt.bisectionSteps, 1, kBisectionMaxIter) << "\n";
    for (int m = 0; m < PC_MAX_DIMS; ++m) {
      const std::size_t first = tfp->records.size();
      std::size_t count = 0;
      if (m < int(separablePeaks.size()))
        for (const Peak& p : separablePeaks[std::size_t(m)].peaks) {
          PcLobe r;
          r.mean = vec4(float(p.value), 0.0f, 0.0f, 0.0f);
          r.sigma = r.colorHeight = vec4(0.0f);
          tfp->records.push_back(r);
          ++count;
        }
      defines << "#define PC_SEP_FIRST_" << m << " " << first << "\n#define PC_SEP_COUNT_" << m << " " << count << "\n";
    }
  }
  if (const TextureTf* t = std::get_if<TextureTf>(&scene.tf))  // the scanline modes' texture
    defines << "#define PC_TF_TEXDIMS " << t->dims << "\n#define PC_TF_EXTINCTION "
            << (t->alpha == AlphaMeaning::kExtinction ? 1 : 0) << "\n";
  std::map<std::string, std::string> files = embeddedShaderFiles();
  files["mode.glsl"] = "#include \"" + std::string(glslFile(kernel)) + "\"\n";
  files["generated_scene.glsl"] = sceneCode(P, M, int(slotChannel.size()), halfTexel) + tfp->glsl;
  Expected<ExpandedSource> src = expandShader("raycast.comp.glsl", files, defines.str());
  if (!src) return src.status();
  GLuint program = 0;
  if (auto it = impl.programs.find(src->text); it != impl.programs.end()) {
    program = it->second;
  } else {
    Expected<GLuint> p = buildComputeProgram(gl, *src, files);
    if (!p) return p.status();
    program = *p;
    impl.programs[src->text] = program;
  }
  *compileSeconds = since(tCompile);
  return program;
}

/// The probed pixel's ray and segment records, read back after its 1×1 dispatch.
Status readGlslProbe(const GlApi& gl, const Scene& scene, const ProbeTarget* probe, GLuint paramsBuffer,
                     GLuint pixelBuffer, GLuint probeBuffer, std::size_t probeRecords) {
  const RenderOptions& opt = scene.render;
  const Camera& cam = scene.camera;
  const int M = scene.tfSpace.dims();
  const ivec4 image(cam.width, cam.height, probe->x, probe->y);
  gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, paramsBuffer);
  gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, offsetof(PcParams, image), sizeof(image), &image);
  gl.DispatchCompute(1, 1, 1);
  gl.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
  PcPixel px{};
  gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, pixelBuffer);
  gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, GLsizeiptr(sizeof(PcPixel)), &px);
  PcProbeHeader header{};
  std::vector<PcProbeSegment> records(probeRecords);
  gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, probeBuffer);
  gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, GLsizeiptr(sizeof(header)), &header);
  if (!records.empty())
    gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, GLintptr(sizeof(header)),
                        GLsizeiptr(sizeof(PcProbeSegment) * records.size()), records.data());
  gl.UseProgram(0);
  if (Status s = glStatus(gl, "running the ray caster's probe"); !s) return s;
  ProbeResult& r = *probe->out;
  glm::dvec3 o, d;
  cam.ray(probe->x, probe->y, o, d);  // Camera::ray runs pcPixelRay: the shader's ray
  r.origin = {o.x, o.y, o.z};
  r.direction = {d.x, d.y, d.z};
  r.backend = "gpu";
  r.hit = header.info.y != 0;
  if (r.hit) {
    r.tIn = header.ray.x;
    r.tOut = header.ray.y;
    r.kFirst = std::int64_t(header.ray.z);
    r.kLast = std::int64_t(header.ray.w);
  }
  const std::size_t marched = std::size_t(std::max(0, header.info.x));
  r.segmentCount = std::int64_t(marched);
  r.segmentsTruncated = marched > records.size();
  auto widen = [M](const vec4& u) {
    std::vector<double> v(static_cast<std::size_t>(M));
    for (int m = 0; m < M; ++m) v[std::size_t(m)] = double(u[m]);
    return v;
  };
  for (std::size_t k = 0; k < std::min(marched, records.size()); ++k) {
    const PcProbeSegment& rec = records[k];
    ProbeSegment& ps = r.segments.emplace_back();
    ps.index = rec.counts.z;
    ps.t0 = double(rec.t.x);
    ps.t1 = double(rec.t.y);
    ps.ell = double(rec.t.z);
    ps.last = (rec.counts.w & PC_PROBE_LAST) != 0;
    ps.f0 = widen(rec.f0);
    ps.f1 = widen(rec.f1);
    if (rec.counts.w & PC_PROBE_STENCIL) {
      ps.hasStencil = true;
      ps.tm1 = double(rec.stencilT.x);
      ps.t2 = double(rec.stencilT.y);
      ps.fm1 = widen(rec.fm1);
      ps.f2 = widen(rec.f2);
    }
    ps.tfSamples = std::uint64_t(std::max(0, rec.counts.x));
    ps.solverIterations = std::uint64_t(std::max(0, rec.counts.y));
    ps.capped = (rec.counts.w & PC_PROBE_CAPPED) != 0;
    ps.alpha = double(rec.color.w);
    ps.color = {double(rec.color.x), double(rec.color.y), double(rec.color.z)};
    ps.tShade = double(rec.t.w);
    ps.accColor = {double(rec.acc.x), double(rec.acc.y), double(rec.acc.z)};
    ps.transmittance = double(rec.acc.w);
  }
  if (modeInfo(opt.mode).has(kPeaks)) r.nullFields = {"peaks"};
  r.rgba = {double(px.rgba[0]), double(px.rgba[1]), double(px.rgba[2]), double(px.rgba[3])};
  r.depth = double(px.depth);
  r.samples = px.samples;
  r.solverIterations = px.solverIterations;
  r.terminatedEarly = (px.flags & PC_PIXEL_TERMINATED_EARLY) != 0;
  return Status::ok();
}

Expected<Film> runGlsl(GpuRenderer::Impl& impl, const Scene& scene, RenderStats* stats, GpuInfo* info,
                       const ProbeTarget* probe) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, where); !st) return st;
  const RenderOptions& opt = scene.render;
  const Mode kernel = glslKernel(opt);
  if (Status st = checkGlslScene(scene, where, kernel); !st) return st;
  const Volume& vol = *scene.volume;
  const glm::dvec3 boxLo = vol.boxLo(opt.volumeBox), boxHi = vol.boxHi(opt.volumeBox);
  const GlApi& gl = impl.context->gl();
  if (!impl.context->makeCurrent()) return Status::failure("the GL context could not be made current again");

  const Expected<GlslTables> tables = buildGlslTables(scene, kernel);
  if (!tables) return tables.status();
  const double tableSeconds = tables->seconds;
  const std::vector<float>& preclassNodes = tables->preclassNodes;
  const std::vector<float>& preintEntries = tables->preintEntries;
  const int preintW = tables->preintW;
  const PeakTable& peakTable = tables->peakTable;
  std::vector<double> boxData = tables->boxData;

  // ---- the TF as code and parameters ----------------------------------------------------
  Expected<TfProgram> tfProgram = generateTf(scene.tf, where + ": transfer_function");
  if (!tfProgram) return tfProgram.status();

  Expected<GlslParams> params = fillGlslParams(scene, *tables, where);
  if (!params) return params.status();
  PcParams& P = params->P;
  const std::vector<int>& slotChannel = params->slotChannel;
  double compileSeconds = 0.0;
  const Expected<GLuint> programOrError =
      glslProgram(impl, scene, kernel, *params, *tables, *tfProgram, probe != nullptr, &compileSeconds);
  if (!programOrError) return programOrError.status();
  const GLuint program = *programOrError;
  const Camera& cam = scene.camera;

  // ---- uploads ---------------------------------------------------------------------------
  const auto tUpload = Clock::now();
  GlObjects objects(gl);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  GLint max3d = 0, max2d = 0;
  gl.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max2d);
  auto tooBig = [&](const std::string& what, int size, int limit) {
    return Status::badInput(where + ": " + what + " has " + std::to_string(size) + " texels on an axis; this GL (" +
                            impl.context->renderer() + ") allows " + std::to_string(limit));
  };
  const bool needsGrid = std::any_of(slotChannel.begin(), slotChannel.end(), [&](int c) {
    return vol.channels[std::size_t(c)].kind == FieldKind::kGrid;
  });
  if ((needsGrid || kernel == Mode::kPreclass) && std::max({vol.dims.x, vol.dims.y, vol.dims.z}) > max3d)
    return tooBig("the volume", std::max({vol.dims.x, vol.dims.y, vol.dims.z}), max3d);
  for (std::size_t s = 0; s < slotChannel.size(); ++s) {
    const Channel& ch = vol.channels[std::size_t(slotChannel[s])];
    if (ch.kind != FieldKind::kGrid) continue;
    objects.texture(PC_UNIT_CHANNEL0 + GLenum(s), GL_TEXTURE_3D);
    // R32F node values; GL_LINEAR with the node-centred coordinates of pcNodeTexcoord. A
    // texture is linear: a bricked channel is uploaded from a linear copy.
    std::vector<float> linear;
    if (vol.layout != ChannelLayout::kLinear) linear = linearValues(vol, ch);
    gl.TexImage3D(GL_TEXTURE_3D, 0, GL_R32F, vol.dims.x, vol.dims.y, vol.dims.z, 0, GL_RED, GL_FLOAT,
                  vol.layout == ChannelLayout::kLinear ? ch.data.data() : linear.data());
    setSampling(gl, GL_TEXTURE_3D, true);
  }
  for (const TfTextureUpload& t : tfProgram->textures) {
    const TextureTf& tex = *t.texture;
    const bool linear = tex.filter == TfFilter::kLinear;
    for (int m = 0; m < t.dims; ++m)
      if (tex.res[std::size_t(m)] > (t.dims == 3 ? max3d : max2d))
        return tooBig("a TF texture", tex.res[std::size_t(m)], t.dims == 3 ? max3d : max2d);
    if (t.dims == 1) {
      objects.texture(PC_UNIT_TF1D0 + GLenum(t.slot), GL_TEXTURE_1D);
      gl.TexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, tex.res[0], 0, GL_RGBA, GL_FLOAT, tex.texels.data());
      setSampling(gl, GL_TEXTURE_1D, linear);
    } else if (t.dims == 2) {
      objects.texture(PC_UNIT_TF2D0 + GLenum(t.slot), GL_TEXTURE_2D);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, tex.res[0], tex.res[1], 0, GL_RGBA, GL_FLOAT, tex.texels.data());
      setSampling(gl, GL_TEXTURE_2D, linear);
    } else {
      objects.texture(PC_UNIT_TF3D0 + GLenum(t.slot), GL_TEXTURE_3D);
      gl.TexImage3D(GL_TEXTURE_3D, 0, GL_RGBA32F, tex.res[0], tex.res[1], tex.res[2], 0, GL_RGBA, GL_FLOAT,
                    tex.texels.data());
      setSampling(gl, GL_TEXTURE_3D, linear);
    }
  }
  if (kernel == Mode::kPreclass) {
    objects.texture(PC_UNIT_PRECLASS, GL_TEXTURE_3D);
    gl.TexImage3D(GL_TEXTURE_3D, 0, GL_RGBA32F, vol.dims.x, vol.dims.y, vol.dims.z, 0, GL_RGBA, GL_FLOAT,
                  preclassNodes.data());
    setSampling(gl, GL_TEXTURE_3D, true);
  }
  if (kernel == Mode::kPreint) {
    if (preintW > max2d) return tooBig("the preintegration table", preintW, max2d);
    objects.texture(PC_UNIT_PREINT, GL_TEXTURE_2D);
    // Entry (front i, back j) at texel (x = j, y = i); node-centred lookups (pcTableTexcoord).
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, preintW, preintW, 0, GL_RGBA, GL_FLOAT, preintEntries.data());
    setSampling(gl, GL_TEXTURE_2D, true);
  }
  const int tile = std::max(8, impl.options.tileSize);
  // A probe dispatches its pixel alone: a 1×1 tile at (x, y).
  const int tileW = probe ? 1 : std::min(tile, cam.width), tileH = probe ? 1 : std::min(tile, cam.height);
  P.tileW = tileW;
  P.tileH = tileH;
  P.boxW0 = tables->boxW0;
  P.boxW1 = tables->boxW1;
  const GLuint paramsBuffer = objects.buffer(PC_BINDING_PARAMS, &P, sizeof(P), GL_DYNAMIC_DRAW);
  const GLuint pixelBuffer =
      objects.buffer(PC_BINDING_PIXELS, nullptr, sizeof(PcPixel) * std::size_t(tileW) * tileH, GL_STREAM_READ);
  objects.buffer(PC_BINDING_LOBES, tfProgram->records.data(), sizeof(PcLobe) * tfProgram->records.size(),
                 GL_STATIC_DRAW);
  std::vector<std::int32_t> ints(peakTable.entries.begin(), peakTable.entries.end());
  if (ints.empty()) ints.push_back(-1);
  objects.buffer(PC_BINDING_INTS, ints.data(), sizeof(std::int32_t) * ints.size(), GL_STATIC_DRAW);
  if (boxData.empty()) boxData.push_back(0.0);  // a zero-size SSBO cannot be bound
  objects.buffer(PC_BINDING_DOUBLES, boxData.data(), sizeof(double) * boxData.size(), GL_STATIC_DRAW);
  GLuint probeBuffer = 0;
  std::size_t probeRecords = 0;
  if (probe) {
    // Records for every segment of the ray (the host's own clip and lattice, the shared
    // functions the shader runs), at most the requested capacity.
    glm::dvec3 o, d;
    cam.ray(probe->x, probe->y, o, d);
    double tIn = 0.0, tOut = 0.0, kFirst = 0.0, kLast = -1.0;
    std::size_t n = 1;
    if (pcClipRay(o, d, boxLo, boxHi, tIn, tOut)) {
      pcLatticeRange(tIn, tOut, opt.dt, kFirst, kLast);
      if (kLast >= kFirst) n = std::size_t(kLast - kFirst) + 2;
    }
    probeRecords = std::min<std::size_t>(n, std::size_t(probe->capacity));
    probeBuffer = objects.buffer(PC_BINDING_PROBE, nullptr,
                                 sizeof(PcProbeHeader) + sizeof(PcProbeSegment) * probeRecords, GL_STREAM_READ);
  }
  if (Status s = glStatus(gl, "uploading the volume, TF and tables"); !s) return s;
  const double uploadSeconds = since(tUpload);

  // ---- dispatch, tile by tile, and read back ----------------------------------------------
  const auto tRender = Clock::now();
  Film film;
  film.resize(cam.width, cam.height);
  RenderStats st;
  std::uint64_t firstCapped = ~std::uint64_t(0);
  std::vector<PcPixel> pixels(std::size_t(tileW) * tileH);
  gl.UseProgram(program);
  if (probe) {
    // The probed invocation's records (readGlslProbe); its pixel is all the film it has.
    Status s = readGlslProbe(gl, scene, probe, paramsBuffer, pixelBuffer, probeBuffer, probeRecords);
    if (!s) return s;
    fillGpuInfo(impl, compileSeconds, uploadSeconds, info);
    return Film{};
  }
  for (int y0 = 0; y0 < cam.height; y0 += tileH) {
    for (int x0 = 0; x0 < cam.width; x0 += tileW) {
      const ivec4 image(cam.width, cam.height, x0, y0);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, paramsBuffer);
      gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, offsetof(PcParams, image), sizeof(image), &image);
      gl.DispatchCompute(GLuint((tileW + 7) / 8), GLuint((tileH + 7) / 8), 1);
      gl.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, pixelBuffer);
      gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, GLsizeiptr(sizeof(PcPixel) * pixels.size()), pixels.data());
      if (Status s = glStatus(gl, "running the ray caster"); !s) return s;
      for (int y = y0; y < std::min(y0 + tileH, cam.height); ++y)
        for (int x = x0; x < std::min(x0 + tileW, cam.width); ++x) {
          const PcPixel& px = pixels[std::size_t(y - y0) * tileW + (x - x0)];
          const std::size_t idx = std::size_t(y) * cam.width + x;
          for (int c = 0; c < 4; ++c) film.rgba[4 * idx + c] = double(px.rgba[c]);
          film.depth[idx] = double(px.depth);
          film.samples[idx] = px.samples;
          ++st.rays;
          if (px.flags & PC_PIXEL_HIT) {
            ++st.raysHit;
            st.segments += px.segments;
            st.samples += px.samples;
            st.terminatedEarly += (px.flags & PC_PIXEL_TERMINATED_EARLY) ? 1 : 0;
            st.tfSampleCapHits += px.capHits;
            st.solverIterations += px.solverIterations;
            if (px.capHits) {
              ++st.raysCapped;
              firstCapped = std::min<std::uint64_t>(firstCapped, idx);
            }
          }
        }
    }
  }
  gl.UseProgram(0);
  const double renderSeconds = since(tRender);
  if (st.raysCapped > 0) {
    st.firstCappedX = int(firstCapped % std::uint64_t(cam.width));
    st.firstCappedY = int(firstCapped / std::uint64_t(cam.width));
  }
  st.tableSeconds = tableSeconds;
  st.wallSeconds = renderSeconds;
  st.samplesPerSecond = renderSeconds > 0.0 ? double(st.samples) / renderSeconds : 0.0;
  st.threads = 0;  // not a CPU thread count: the GL implementation schedules the invocations
  if (stats) *stats = st;
  if (info) {
    fillGpuInfo(impl, compileSeconds, uploadSeconds, info);
    info->renderSeconds = renderSeconds;
  }
  return film;
}

}  // namespace

Expected<Film> renderGpu(const Scene& scene, const GpuOptions& options, RenderStats* stats, GpuInfo* info) {
  const auto t0 = Clock::now();
  Expected<std::unique_ptr<GpuRenderer>> r = GpuRenderer::create(options);
  if (!r) return r.status();
  const double contextSeconds = since(t0);
  Expected<Film> film = (*r)->render(scene, stats, info);
  if (film && info) info->contextSeconds = contextSeconds;
  return film;
}

Expected<ProbeResult> probeGpu(const Scene& scene, const GpuOptions& options, int x, int y, GpuInfo* info) {
  const auto t0 = Clock::now();
  Expected<std::unique_ptr<GpuRenderer>> r = GpuRenderer::create(options);
  if (!r) return r.status();
  const double contextSeconds = since(t0);
  Expected<ProbeResult> p = (*r)->probe(scene, x, y, 1 << 16, info);
  if (p && info) info->contextSeconds = contextSeconds;
  return p;
}

}  // namespace peakcast::gpu
