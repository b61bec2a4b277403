// peakcast — the scene parser, its transfer_function section (scene_parser.h).
#include "io/scene_parser.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/format.h"
#include "io/image_io.h"
#include "io/paraview_preset.h"

namespace peakcast::io::detail {

namespace {

/// `height` (a stored alpha x, by the TF's meaning: [0, 1] for opacity, ≥ 0 for extinction).
double heightOf(JsonObject& o, AlphaMeaning meaning) {
  const double h = o.number("height", 1.0);
  if (h < 0.0 || (meaning == AlphaMeaning::kOpacity && h > 1.0))
    o.fail("height", "must lie in [0, 1] for opacity, ≥ 0 for extinction");
  return h;
}

/// `color` of a lobe or box: [r, g, b] in [0, 1], default white.
glm::dvec3 colorOf(JsonObject& o) {
  const glm::dvec3 c = o.vec3("color", glm::dvec3(1.0));
  for (int k = 0; k < 3; ++k)
    if (!(c[k] >= 0.0 && c[k] <= 1.0)) o.fail("color", "components must lie in [0, 1]");
  return c;
}

}  // namespace

TfFilter SceneParser::filter(JsonObject& o) {
  return o.enumChoice("filter", TfFilter::kLinear);
}

AlphaMeaning SceneParser::alpha(JsonObject& o, AlphaMeaning fallback) {
  return o.enumChoice("alpha", fallback);
}

glm::dvec3 SceneParser::color(JsonObject& o, const Json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 3) o.fail(key, "a colour is [r, g, b]");
  glm::dvec3 c;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) o.fail(key, "a colour is [r, g, b] of numbers");
    c[i] = j[i].get<double>();
    if (!(c[i] >= 0.0 && c[i] <= 1.0)) o.fail(key, "colour components must lie in [0, 1]");
  }
  return c;
}

int SceneParser::effectiveResolution(JsonObject& o, const std::optional<int>& tfRes) {
  int w = int(o.integer("effective_resolution", 1024, 1, 1 << 26));
  if (tfRes) {
    w = *tfRes;
    o.resolve("effective_resolution", *tfRes);
  }
  return w;
}

// §12.1 (S13) over M axes.
SupGaussianTf SceneParser::supGaussianTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
  SupGaussianTf g;
  g.dims = M;
  g.alpha = alpha(o, AlphaMeaning::kExtinction);
  g.k = o.number("k", 16384.0);
  if (!(g.k > 0.0)) o.fail("k", "must be > 0");
  g.centres = o.numbers("centres", std::size_t(M), std::size_t(M), std::vector<double>(std::size_t(M), 0.5));
  g.height = heightOf(o, g.alpha);
  Json defaults = Json::array();
  for (int m = 0; m < M; ++m) {
    const glm::dvec3 c = supGaussianDefaultColor(m);
    defaults.push_back({c.x, c.y, c.z});
  }
  const Json& colors = o.has("colors") ? o.raw("colors") : defaults;
  if (!colors.is_array() || colors.size() != std::size_t(M))
    o.fail("colors", "must be " + std::to_string(M) + " colours [r, g, b], one per tf_space axis");
  for (int m = 0; m < M; ++m) g.colors.push_back(color(o, colors[m], "colors[" + std::to_string(m) + "]"));
  o.resolve("colors", colors);
  g.effectiveRes = effectiveResolution(o, tfRes);
  o.finish();
  return g;
}

BoxTf SceneParser::boxTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
  BoxTf b;
  b.dims = M;
  b.alpha = alpha(o, AlphaMeaning::kExtinction);
  b.effectiveRes = effectiveResolution(o, tfRes);
  const Json& boxes = o.raw("boxes");
  if (!boxes.is_array() || boxes.empty()) o.fail("boxes", "must be a non-empty array of boxes {\"lo\", \"hi\"}");
  Json resolvedBoxes = Json::array();
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    Json r;
    JsonObject bo(boxes[i], file, subPath(o, "boxes") + "[" + std::to_string(i) + "]", &r);
    TfBox box;
    box.lo = bo.numbers("lo", std::size_t(M), std::size_t(M));
    box.hi = bo.numbers("hi", std::size_t(M), std::size_t(M));
    for (int m = 0; m < M; ++m) {
      if (!(box.lo[m] >= 0.0 && box.lo[m] <= 1.0)) bo.fail("lo", "entries must lie in [0, 1]");
      if (!(box.hi[m] >= 0.0 && box.hi[m] <= 1.0)) bo.fail("hi", "entries must lie in [0, 1]");
      if (box.lo[m] > box.hi[m]) bo.fail("hi", "must be ≥ lo on every axis (axis " + std::to_string(m) + ")");
    }
    box.height = heightOf(bo, b.alpha);
    box.color = colorOf(bo);
    bo.finish();
    b.boxes.push_back(box);
    resolvedBoxes.push_back(r);
  }
  o.resolve("boxes", resolvedBoxes);
  o.finish();
  return b;
}

// §12.2: every factor is a TF object plus "axes"; the axes partition tf_space.
ProductTf SceneParser::productTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
  const Json& factors = o.raw("factors");
  if (!factors.is_array() || factors.empty())
    o.fail("factors", "must be a non-empty array of TFs, each with \"axes\": [tf_space axis, ...]");
  o.finish();
  std::vector<ProductFactor> out;
  Json resolvedFactors = Json::array();
  for (std::size_t i = 0; i < factors.size(); ++i) {
    Json r;
    JsonObject fo(factors[i], file, subPath(o, "factors") + "[" + std::to_string(i) + "]", &r);
    ProductFactor f;
    const Json& axes = fo.raw("axes");
    if (!axes.is_array() || axes.empty() || axes.size() > std::size_t(kMaxTfDims))
      fo.fail("axes", "must be an array of 1 to " + std::to_string(kMaxTfDims) + " tf_space axis indices");
    for (std::size_t k = 0; k < axes.size(); ++k) {
      if (!axes[k].is_number_integer() || axes[k].get<long long>() < 0 || axes[k].get<long long>() >= M)
        fo.fail("axes", "entry " + axes[k].dump() + " is not a tf_space axis index (0 to " + std::to_string(M - 1) + ")");
      const int m = int(axes[k].get<long long>());
      for (std::size_t j = 0; j < out.size(); ++j)
        for (int a : out[j].axes)
          if (a == m)
            fo.fail("axes", "axis " + std::to_string(m) + " already belongs to factors[" + std::to_string(j) +
                                "] (every tf_space axis belongs to exactly one factor)");
      if (std::find(f.axes.begin(), f.axes.end(), m) != f.axes.end())
        fo.fail("axes", "lists axis " + std::to_string(m) + " twice");
      f.axes.push_back(m);
    }
    fo.resolve("axes", axes);
    if (fo.has("type") && fo.raw("type") == Json("product")) fo.fail("type", "a product factor cannot itself be a product");
    TransferFunction t = transferFunction(fo, int(f.axes.size()), tfRes);
    f.tf = std::visit(
        [](auto&& x) -> FactorTf {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, ProductTf>) throwInput("nested product TF");  // refused above
          else return FactorTf(std::move(x));
        },
        std::move(t));
    out.push_back(std::move(f));
    resolvedFactors.push_back(r);
  }
  o.resolve("factors", resolvedFactors);
  Expected<ProductTf> p = makeProductTf(M, std::move(out), o.where());
  if (!p) throwInput(p.status().message());
  return std::move(p.value());
}

// A ParaView colour-map preset as a 1-D opacity texture (vtkPiecewiseFunction /
// vtkColorTransferFunction interpolation, src/tf/vtk_colormap.h).
TextureTf SceneParser::paraviewTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
  const std::string path = resolvePath(baseDir, o.string("file"));
  std::optional<std::string> name;
  if (o.has("name")) name = o.string("name");
  const int W = int(o.integer("resolution", 1024, 1, 1 << 26));
  const int res = tfRes ? *tfRes : W;
  o.resolve("resolution", res);
  const TfFilter f = filter(o);
  std::optional<PwlEvaluation> evaluation;
  if (o.has("evaluation")) evaluation = o.enumChoice("evaluation", PwlEvaluation::kExact);
  const bool rescale = o.boolean("rescale", true);
  std::vector<PiecewiseNode> sceneOpacity;
  if (o.has("opacity")) {
    const Json& pts = o.raw("opacity");
    o.resolve("opacity", pts);
    if (!pts.is_array() || pts.empty()) o.fail("opacity", "must be a non-empty array of [u, x]");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string key = "opacity[" + std::to_string(i) + "]";
      const Json& p = pts[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        o.fail(key, "an opacity control point is [u, x] (numbers)");
      const double u = p[0].get<double>(), x = p[1].get<double>();
      if (!std::isfinite(u) || !std::isfinite(x)) o.fail(key, "values must be finite");
      if (u < 0.0 || u > 1.0) o.fail(key, "u must lie in [0, 1]");
      sceneOpacity.push_back({u, x, 0.5, 0.0});
    }
  }
  o.finish();
  if (M != 1) o.fail("type", "a ParaView colour map is 1-D, but tf_space has " + std::to_string(M) + " axes");
  io::ParaViewPreset preset = readParaViewPreset(path, name, o.where("file"));
  if (!preset.name.empty()) o.resolve("name", preset.name);
  const std::string presetWhere = o.where("file") + ": " + path + ": preset" +
                                  (preset.name.empty() ? std::string() : " '" + preset.name + "'");
  if (preset.opacity.empty() && sceneOpacity.empty())
    throwInput(presetWhere + ".Points: missing (the preset has no opacity); give transfer_function.opacity: [[u, x], ...]");
  if (rescale) {  // the RGBPoints x range maps onto u ∈ [0, 1], opacity points alike
    double x0 = preset.color.front().x, x1 = x0;
    for (const ColorNode& n : preset.color) x0 = std::min(x0, n.x), x1 = std::max(x1, n.x);
    if (!(x1 > x0)) throwInput(presetWhere + ".RGBPoints: spans no x range, so it cannot be rescaled; set \"rescale\": false");
    for (ColorNode& n : preset.color) n.x = (n.x - x0) / (x1 - x0);
    for (PiecewiseNode& n : preset.opacity) n.x = (n.x - x0) / (x1 - x0);
  }
  const bool fromScene = !sceneOpacity.empty();
  Expected<TextureTf> t =
      makeVtkColormapTexture(preset.color, fromScene ? sceneOpacity : preset.opacity, res, f,
                             presetWhere + ".RGBPoints", fromScene ? o.where("opacity") : presetWhere + ".Points",
                             o.where(), evaluation);
  if (!t) throwInput(t.status().message());
  // Recorded: how the double lane evaluates it (exact only where the nodes are linear).
  o.resolve("evaluation", std::string(t->controlPoints.empty() ? "texture" : pwlEvaluationName(t->evaluation)));
  return std::move(t.value());
}

TransferFunction SceneParser::transferFunction(JsonObject o, int M, const std::optional<int>& tfRes) {
  const std::string type = o.choice("type", {"piecewise-linear", "gaussian", "image", "texture", "sup-gaussian",
                                             "box", "product", "paraview"});
  auto check = [&](Expected<TextureTf> r) {
    if (!r) throwInput(r.status().message());
    return TransferFunction(std::move(r.value()));
  };
  if (type == "sup-gaussian") return supGaussianTf(o, M, tfRes);
  if (type == "box") return boxTf(o, M, tfRes);
  if (type == "product") return productTf(o, M, tfRes);
  if (type == "paraview") return paraviewTf(o, M, tfRes);
  if (type == "piecewise-linear") {
    const int W = int(o.integer("resolution", 1024, 1, 1 << 26));
    const int res = tfRes ? *tfRes : W;
    o.resolve("resolution", res);
    const TfFilter f = filter(o);
    const AlphaMeaning a = alpha(o, AlphaMeaning::kOpacity);
    // How the double lane evaluates it (§1.3, C7): exact by default, the raster for `nearest`
    // (which asks for the piecewise-constant texture itself).
    const PwlEvaluation e =
        o.enumChoice("evaluation", f == TfFilter::kNearest ? PwlEvaluation::kTexture : PwlEvaluation::kExact);
    const Json& pts = o.raw("points");
    o.resolve("points", pts);
    if (!pts.is_array() || pts.empty()) o.fail("points", "must be a non-empty array of [u, x, [r, g, b]]");
    std::vector<ControlPoint> points;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string key = "points[" + std::to_string(i) + "]";
      const Json& p = pts[i];
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number())
        o.fail(key, "a control point is [u, x, [r, g, b]]");
      points.push_back({p[0].get<double>(), p[1].get<double>(), color(o, p[2], key)});
    }
    o.finish();
    if (M != 1) o.fail("type", "a piecewise-linear TF is 1-D, but tf_space has " + std::to_string(M) + " axes");
    // Points out of order are taken in order of u (C7); said once, naming the first pair (#24).
    for (std::size_t i = 1; i < points.size(); ++i)
      if (points[i].u < points[i - 1].u) {
        warnings.push_back(o.where("points") + ": points[" + std::to_string(i) + "] (u = " + shortestNumber(points[i].u) +
                           ") comes after points[" + std::to_string(i - 1) + "] (u = " + shortestNumber(points[i - 1].u) +
                           "); the points are taken in order of u (C7, a stable sort: at equal u the later wins). "
                           "List them by u to silence this");
        break;
      }
    return check(makePiecewiseLinearTexture(points, res, f, a, o.where(), e));
  }
  if (type == "gaussian") {
    LobesTf l;
    l.dims = M;
    l.alpha = alpha(o, AlphaMeaning::kExtinction);
    l.combine = o.enumChoice("combine", LobeCombine::kMax);
    l.effectiveRes = int(o.integer("effective_resolution", 1024, 1, 1 << 26));
    if (tfRes) {
      l.effectiveRes = *tfRes;
      o.resolve("effective_resolution", *tfRes);
    }
    const Json& lobes = o.raw("lobes");
    if (!lobes.is_array() || lobes.empty()) o.fail("lobes", "must be a non-empty array of lobes");
    Json resolvedLobes = Json::array();
    for (std::size_t i = 0; i < lobes.size(); ++i) {
      Json r;
      JsonObject lo(lobes[i], file, subPath(o, "lobes") + "[" + std::to_string(i) + "]", &r);
      GaussianLobe g;
      g.mean = lo.numbers("mean", M, M);
      g.sigma = lo.numbers("sigma", M, M);
      for (double s : g.sigma)
        if (!(s > 0.0)) lo.fail("sigma", "every σ must be > 0");
      g.height = heightOf(lo, l.alpha);
      g.color = colorOf(lo);
      lo.finish();
      l.lobes.push_back(g);
      resolvedLobes.push_back(r);
    }
    o.resolve("lobes", resolvedLobes);
    std::optional<long long> raster = o.optionalInteger("rasterize", 1, 1 << 26);
    if (raster) {
      if (tfRes) {  // render.tf_res (--tf-res) is the texture's resolution: it rasterises at W
        raster = *tfRes;
        o.resolve("rasterize", *tfRes);
      }
      const TfFilter f = filter(o);
      o.finish();
      return check(rasterizeLobes(l, int(*raster), f, kDefaultTfMemoryBudget, o.where("rasterize")));
    }
    o.finish();
    return l;
  }
  if (type == "image") {
    const std::string path = resolvePath(baseDir, o.string("file"));
    const TfFilter f = filter(o);
    const AlphaMeaning a = alpha(o, AlphaMeaning::kOpacity);
    o.finish();
    Expected<TfImage> img = readTfImage(path, o.where("file"));
    if (!img) throwInput(img.status().message());
    if (img->dims != M)
      o.fail("file", path + " is a " + std::to_string(img->dims) + "-D TF image, but tf_space has " +
                         std::to_string(M) + " axes");
    if (tfRes && (img->res[0] != *tfRes || (M > 1 && img->res[1] != *tfRes)))
      o.fail("file", "tf_res cannot resample an image TF (the image is " + std::to_string(img->res[0]) + " wide)");
    return check(makeTextureFromRgba(img->dims, img->res, img->rgba, f, a, kDefaultTfMemoryBudget, o.where("file")));
  }
  // "texture": explicit texels.
  const auto res = o.numbers("resolution", 1, 3);
  const TfFilter f = filter(o);
  const AlphaMeaning a = alpha(o, AlphaMeaning::kOpacity);
  const auto rgba = o.numbers("rgba", 4, std::size_t(1) << 28);
  o.finish();
  if (int(res.size()) != M) o.fail("resolution", "has " + std::to_string(res.size()) + " entries, tf_space has " + std::to_string(M) + " axes");
  std::array<int, 3> r{1, 1, 1};
  for (std::size_t m = 0; m < res.size(); ++m) {
    if (res[m] != std::floor(res[m]) || res[m] < 1 || res[m] > (1 << 26)) o.fail("resolution", "entries must be integers ≥ 1");
    r[m] = int(res[m]);
  }
  return check(makeTextureFromRgba(M, r, rgba, f, a, kDefaultTfMemoryBudget, o.where("rgba")));
}

}  // namespace peakcast::io::detail
