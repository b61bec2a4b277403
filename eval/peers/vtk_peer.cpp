#include "eval/peers/vtk_peer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <variant>

#include <glm/geometric.hpp>

#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFixedPointRayCastImage.h>
#include <vtkFixedPointVolumeRayCastMapper.h>
#include <vtkFloatArray.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

namespace peakcast::peers {

namespace {

/// VTKKW_FP_SCALE of vtkFixedPointVolumeRayCastMapper.h: colours and opacities are 15-bit
/// fixed point, 0x7fff = 1.
constexpr double kFpScale = 32767.0;

/// Near plane of a perspective peer camera, world units. vtkFixedPointVolumeRayCastMapper.cxx
/// ComputeRayInfo() starts every ray on the near plane (view z = 0) and places samples at
/// whole steps from there, so its lattice is anchored at near/cos θ along the ray instead of
/// at the eye (peakcast, docs/algorithms.md §1.4): the nearer the better. But the mapper maps
/// view to voxel coordinates with a float 4×4 matrix, which loses the ray directions when
/// far/near is large (measured here: near = 10⁻³ scrambles the image, RMSE 0.13 on the quick
/// band case; 0.01 still gives max 0.85; 0.1 … 1 are stable). 1 world unit (1 voxel in
/// every peer scene) keeps the off-axis anchor shift near(1/cos θ − 1) below 0.07 voxel at a
/// 30° field of view.
constexpr double kPerspectiveNear = 1.0;

}  // namespace

const char* peerKindName(PeerKind k) { return k == PeerKind::kFixedPoint ? "vtk-fixedpoint" : "vtk-gpu"; }

struct VtkPeer::Impl {
  const Scene* scene = nullptr;
  vtkSmartPointer<vtkImageData> image;
  vtkSmartPointer<vtkPiecewiseFunction> opacity;
  vtkSmartPointer<vtkColorTransferFunction> color;
  vtkSmartPointer<vtkVolumeProperty> property;
  vtkSmartPointer<vtkVolume> volume;
  vtkSmartPointer<vtkFixedPointVolumeRayCastMapper> fixedPoint;
  vtkSmartPointer<vtkGPUVolumeRayCastMapper> gpu;
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderWindow> window;
  int windowThreads = -1;  ///< LP_NUM_THREADS the current window was opened with
  double nearPlane = 0.0, farPlane = 0.0;

  void openWindow(int threads);
  Film readFramebuffer(const Film& alphaFallback, bool& hasAlpha) const;
  Film readFixedPointImage() const;
};

VtkPeer::VtkPeer() : impl_(std::make_unique<Impl>()) {}
VtkPeer::~VtkPeer() = default;

Expected<std::unique_ptr<VtkPeer>> VtkPeer::create(const Scene& scene) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  const RenderOptions& opt = scene.render;
  if (opt.mode != Mode::kPostclass) return Status::badInput(where + ": the VTK peers render postclass scenes only");
  if (opt.shading.enabled)
    return Status::badInput(where + ": render.shading: the peers compare unshaded images (VTK's FixedPoint mapper "
                                    "shades from 8-bit encoded normals, see eval/peers/README.md)");
  if (opt.tagRule != TagRule::kBack)
    return Status::badInput(where + ": render.tag_rule: VTK samples at lattice points, as tag rule 'back' does");
  const auto* tex = std::get_if<TextureTf>(&scene.tf);
  if (tex == nullptr || tex->dims != 1 || scene.tfSpace.dims() != 1)
    return Status::badInput(where + ": transfer_function: the peers take a 1-D texture TF (piecewise-linear or "
                                    "rasterised) over one channel");
  const TfAxis& axis = scene.tfSpace.axes[0];
  if (axis.derived()) return Status::badInput(where + ": tf_space[0]: a derived axis has no VTK scalar equivalent");
  const Volume& vol = *scene.volume;
  const Channel& ch = vol.channels.at(std::size_t(axis.channelIndex));
  if (ch.kind != FieldKind::kGrid)
    return Status::badInput(where + ": volume: channel '" + ch.name +
                            "' is analytic; the peers need node values (give the generator \"sampled\": true)");

  std::unique_ptr<VtkPeer> peer(new VtkPeer());
  Impl& im = *peer->impl_;
  im.scene = &scene;

  // Node-centred grid (docs/algorithms.md §1.2): VTK's vtkImageData points are the same nodes.
  im.image = vtkSmartPointer<vtkImageData>::New();
  im.image->SetDimensions(vol.dims.x, vol.dims.y, vol.dims.z);
  im.image->SetOrigin(vol.origin.x, vol.origin.y, vol.origin.z);
  im.image->SetSpacing(vol.spacing.x, vol.spacing.y, vol.spacing.z);
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName(ch.name.c_str());
  scalars->SetNumberOfComponents(1);
  const std::vector<float> values = linearValues(vol, ch);  // x fastest, as vtkImageData
  scalars->SetNumberOfTuples(vtkIdType(values.size()));
  std::copy(values.begin(), values.end(), scalars->GetPointer(0));
  im.image->GetPointData()->SetScalars(scalars);
  double range[2];
  scalars->GetRange(range);
  peer->setup_.dataLo = range[0];
  peer->setup_.dataHi = range[1];

  // The TF at its texel centres u_i = (i + ½)/W (§1.3), mapped back to channel values. Linear
  // interpolation between these nodes is peakcast's `linear` filter for the opacity, and VTK's
  // clamping beyond the end nodes is peakcast's index clamping. VTK interpolates colour and
  // opacity separately, peakcast the premultiplied texels; a zero-opacity texel takes its
  // nearest non-zero neighbour's colour so that both agree next to it (README.md, "TF").
  im.opacity = vtkSmartPointer<vtkPiecewiseFunction>::New();
  im.color = vtkSmartPointer<vtkColorTransferFunction>::New();
  im.color->SetColorSpaceToRGB();
  const int W = tex->res[0];
  std::vector<double> a(static_cast<std::size_t>(W)), rgb(3 * static_cast<std::size_t>(W));
  std::vector<int> withColor;
  for (int i = 0; i < W; ++i) {
    const float* t = &tex->texels[4 * std::size_t(i)];
    const double x = t[3];
    // Reference opacity a = 1 − e^{−κ} (§1.3): x itself for `opacity`, 1 − e^{−x} for `extinction`.
    a[std::size_t(i)] = tex->alpha == AlphaMeaning::kOpacity ? x : -std::expm1(-x);
    if (x > 0.0) {
      for (int c = 0; c < 3; ++c) rgb[3 * std::size_t(i) + c] = std::clamp(double(t[c]) / x, 0.0, 1.0);
      withColor.push_back(i);
    }
  }
  for (int i = 0; i < W; ++i) {
    if (a[std::size_t(i)] > 0.0 || withColor.empty()) continue;
    const auto it = std::lower_bound(withColor.begin(), withColor.end(), i);
    int j = it == withColor.end() ? withColor.back() : *it;
    if (it != withColor.begin() && (it == withColor.end() || i - *(it - 1) <= *it - i)) j = *(it - 1);
    for (int c = 0; c < 3; ++c) rgb[3 * std::size_t(i) + c] = rgb[3 * std::size_t(j) + c];
  }
  const double lo = axis.lo, hi = axis.hi;
  auto value = [&](double u) { return lo + u * (hi - lo); };
  for (int i = 0; i < W; ++i) {
    const std::size_t k = std::size_t(i);
    if (tex->filter == TfFilter::kLinear || W == 1) {
      const double v = value((i + 0.5) / W);
      im.opacity->AddPoint(v, a[k]);
      im.color->AddRGBPoint(v, rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
      peer->setup_.nodes.push_back({v, a[k], rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]});
    } else {  // nearest: a step per texel, edges i/W and (i+1)/W (the right edge belongs to i+1)
      const double v0 = value(double(i) / W), v1 = value(double(i + 1) / W);
      const double v1m = v1 - (v1 - v0) * 1e-6;
      for (double v : {v0, v1m}) {
        im.opacity->AddPoint(v, a[k]);
        im.color->AddRGBPoint(v, rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
        peer->setup_.nodes.push_back({v, a[k], rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]});
      }
    }
  }
  peer->setup_.tfNodes = im.opacity->GetSize();

  im.property = vtkSmartPointer<vtkVolumeProperty>::New();
  im.property->SetScalarOpacity(im.opacity);
  im.property->SetColor(im.color);
  im.property->SetInterpolationTypeToLinear();
  im.property->ShadeOff();
  im.property->IndependentComponentsOn();
  // The `vtk` law's u (src/core/opacity.h OpacityLaw): both mappers build their opacity table
  // as 1 − (1 − a)^{Δt/u} for a > 10⁻⁴.
  const double unit = opt.opacityLaw == OpacityLawKind::kVtk ? opt.vtkUnitDistance : scene.dtRef();
  im.property->SetScalarOpacityUnitDistance(unit);
  peer->setup_.unitDistance = unit;

  im.volume = vtkSmartPointer<vtkVolume>::New();
  im.volume->SetProperty(im.property);

  im.fixedPoint = vtkSmartPointer<vtkFixedPointVolumeRayCastMapper>::New();
  im.fixedPoint->SetInputData(im.image);
  im.fixedPoint->SetBlendModeToComposite();
  im.fixedPoint->SetAutoAdjustSampleDistances(0);
  im.fixedPoint->SetLockSampleDistanceToInputSpacing(0);
  im.fixedPoint->SetSampleDistance(float(opt.dt));
  im.fixedPoint->SetInteractiveSampleDistance(float(opt.dt));
  im.fixedPoint->SetImageSampleDistance(1.0f);  // one ray per pixel, through its centre
  im.fixedPoint->SetMinimumImageSampleDistance(1.0f);
  im.fixedPoint->SetMaximumImageSampleDistance(1.0f);
  im.fixedPoint->SetIntermixIntersectingGeometry(0);  // rays end at the far plane, not a z-buffer

  im.gpu = vtkSmartPointer<vtkGPUVolumeRayCastMapper>::New();
  im.gpu->SetInputData(im.image);
  im.gpu->SetBlendModeToComposite();
  im.gpu->SetAutoAdjustSampleDistances(0);
  im.gpu->SetLockSampleDistanceToInputSpacing(0);
  im.gpu->SetSampleDistance(float(opt.dt));
  im.gpu->SetImageSampleDistance(1.0f);
  im.gpu->SetUseJittering(0);

  // Clipping range: the far plane behind the whole box; the near plane as close to peakcast's
  // lattice anchor as the projection allows (kPerspectiveNear; orthographic: a whole number of
  // steps in front of the box, so that near + kΔt is peakcast's lattice exactly).
  const Camera& cam = scene.camera;
  const glm::dvec3 fwd = cam.basis().forward;
  double dMin = std::numeric_limits<double>::infinity(), dMax = -dMin;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? vol.boxHi().x : vol.boxLo().x, (c & 2) ? vol.boxHi().y : vol.boxLo().y,
                       (c & 4) ? vol.boxHi().z : vol.boxLo().z);
    const double d = glm::dot(p - cam.eye, fwd);
    dMin = std::min(dMin, d);
    dMax = std::max(dMax, d);
  }
  im.farPlane = dMax + 1.0 + 0.01 * std::abs(dMax);
  if (cam.projection == Projection::kPerspective) {
    im.nearPlane = kPerspectiveNear;
  } else {
    const double k = std::floor((dMin - 1.0) / opt.dt);
    im.nearPlane = k >= 1.0 ? k * opt.dt : opt.dt;
  }
  peer->setup_.nearPlane = im.nearPlane;
  peer->setup_.farPlane = im.farPlane;
  return peer;
}

void VtkPeer::Impl::openWindow(int threads) {
  if (window && windowThreads == threads) return;
  if (window) {  // the mappers' GL objects belong to the old context
    fixedPoint->ReleaseGraphicsResources(window);
    gpu->ReleaseGraphicsResources(window);
    window->Finalize();
  }
  // llvmpipe reads LP_NUM_THREADS when its screen is created, i.e. when a window opens.
  const std::string n = std::to_string(std::max(1, threads));
  setenv("LP_NUM_THREADS", n.c_str(), 1);
  const Camera& cam = scene->camera;
  renderer = vtkSmartPointer<vtkRenderer>::New();
  const glm::dvec3 bg = scene->render.background;
  renderer->SetBackground(bg.x, bg.y, bg.z);
  renderer->SetBackgroundAlpha(0.0);  // so the framebuffer's alpha is the volume's 1 − T
  renderer->AddVolume(volume);
  vtkCamera* vc = renderer->GetActiveCamera();
  vc->SetPosition(cam.eye.x, cam.eye.y, cam.eye.z);
  if (cam.givenBasis) {  // camera.basis: VTK takes a focal point along forward and a view up
    const glm::dvec3 f = cam.eye + cam.givenBasis->forward;
    vc->SetFocalPoint(f.x, f.y, f.z);
    vc->SetViewUp(cam.givenBasis->up.x, cam.givenBasis->up.y, cam.givenBasis->up.z);
  } else {
    vc->SetFocalPoint(cam.target.x, cam.target.y, cam.target.z);
    vc->SetViewUp(cam.up.x, cam.up.y, cam.up.z);
  }
  if (cam.projection == Projection::kOrthographic) {
    vc->ParallelProjectionOn();
    vc->SetParallelScale(cam.orthoHalfHeight);  // half the viewport height, world units
  } else {
    vc->ParallelProjectionOff();
    vc->SetViewAngle(cam.fovDeg);  // vertical (UseHorizontalViewAngle off)
  }
  vc->SetClippingRange(nearPlane, farPlane);
  window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetAlphaBitPlanes(1);
  window->SetSize(cam.width, cam.height);
  window->AddRenderer(renderer);
  windowThreads = threads;
}

Film VtkPeer::Impl::readFramebuffer(const Film& alphaFallback, bool& hasAlpha) const {
  const int w = scene->camera.width, h = scene->camera.height;
  vtkNew<vtkUnsignedCharArray> px;
  window->GetRGBACharPixelData(0, 0, w - 1, h - 1, 1, px);
  Film f;
  f.resize(w, h);
  const unsigned char* p = px->GetPointer(0);
  bool anyAlpha = false;
  for (int y = 0; y < h; ++y) {
    const int q = h - 1 - y;  // VTK rows go bottom-up, peakcast's top-down
    for (int x = 0; x < w; ++x) {
      const unsigned char* s = p + 4 * (std::size_t(y) * w + x);
      double* d = &f.rgba[4 * (std::size_t(q) * w + x)];
      for (int c = 0; c < 4; ++c) d[c] = s[c] / 255.0;
      anyAlpha |= s[3] != 255;
    }
  }
  hasAlpha = anyAlpha;
  if (!anyAlpha && alphaFallback.width == w && alphaFallback.height == h)
    for (std::size_t i = 0; i < f.pixelCount(); ++i) f.rgba[4 * i + 3] = alphaFallback.rgba[4 * i + 3];
  return f;
}

// vtkFixedPointVolumeRayCastCompositeHelper.cxx stores, per ray-cast pixel, the premultiplied
// colour sum C and 1 − T as unsigned short in 15-bit fixed point (VTKKWRCHelper_SetPixelColor);
// vtkRayCastImageDisplayHelper then draws that image over the background as an 8-bit texture.
// Reading the image itself keeps the mapper's own precision: RGB = C + (1 − A)·B.
Film VtkPeer::Impl::readFixedPointImage() const {
  const int w = scene->camera.width, h = scene->camera.height;
  vtkFixedPointRayCastImage* rc = fixedPoint->GetRayCastImage();
  int origin[2], inUse[2], memory[2];
  rc->GetImageOrigin(origin);
  rc->GetImageInUseSize(inUse);
  rc->GetImageMemorySize(memory);
  const unsigned short* img = rc->GetImage();
  const glm::dvec3 bg = scene->render.background;
  Film f;
  f.resize(w, h);
  for (int y = 0; y < h; ++y) {
    const int q = h - 1 - y;
    for (int x = 0; x < w; ++x) {
      double c[4] = {0.0, 0.0, 0.0, 0.0};
      const int ix = x - origin[0], iy = y - origin[1];
      if (img != nullptr && ix >= 0 && iy >= 0 && ix < inUse[0] && iy < inUse[1]) {
        const unsigned short* s = img + 4 * (std::size_t(iy) * memory[0] + ix);
        for (int k = 0; k < 4; ++k) c[k] = s[k] / kFpScale;
      }
      double* d = &f.rgba[4 * (std::size_t(q) * w + x)];
      for (int k = 0; k < 3; ++k) d[k] = c[k] + (1.0 - c[3]) * bg[k];
      d[3] = c[3];
    }
  }
  return f;
}

Expected<PeerImage> VtkPeer::render(PeerKind kind, int threads, int repeats, const Film& alphaFallback) {
  Impl& im = *impl_;
  im.openWindow(threads);
  if (kind == PeerKind::kFixedPoint) {
    im.fixedPoint->SetNumberOfThreads(std::max(1, threads));
    im.volume->SetMapper(im.fixedPoint);
  } else {
    im.volume->SetMapper(im.gpu);
  }
  auto* gl = vtkOpenGLRenderWindow::SafeDownCast(im.window);
  auto renderOnce = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    im.window->Render();
    if (gl) gl->WaitForCompletion();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  PeerImage out;
  out.threads = threads;
  renderOnce();  // warm-up: tables, min-max volume, textures, shaders
  for (int r = 0; r < std::max(1, repeats); ++r) out.seconds.push_back(renderOnce());
  if (kind == PeerKind::kFixedPoint) {
    out.mapperSeconds = im.fixedPoint->GetTimeToDraw();
    out.film = im.readFixedPointImage();
    out.framebuffer = im.readFramebuffer(alphaFallback, out.alphaFromFramebuffer);
  } else {
    out.film = im.readFramebuffer(alphaFallback, out.alphaFromFramebuffer);
  }
  return out;
}

}  // namespace peakcast::peers
