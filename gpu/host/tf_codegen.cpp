#include "gpu/host/tf_codegen.h"

#include <sstream>
#include <variant>

namespace peakcast::gpu {

namespace {

struct Generator {
  TfProgram out;
  int textureCount[4] = {0, 0, 0, 0};
  std::string where;

  static std::string flt(double v) {
    std::ostringstream s;
    s.precision(9);
    s << std::showpoint << float(v) << "f";
    return s.str();
  }
  static vec4 v4(const std::vector<double>& v) {
    vec4 r(0.0f);
    for (std::size_t m = 0; m < v.size() && m < 4; ++m) r[int(m)] = float(v[m]);
    return r;
  }

  /// A GLSL expression of type TfSample evaluating `tf` at the vec4 expression `u`.
  Expected<std::string> expr(const TextureTf& tf, const std::string& u) {
    const int d = tf.dims;
    if (d < 1 || d > 3) return Status::badInput(where + ": a texture TF of " + std::to_string(d) + " dimensions");
    if (textureCount[d] >= PC_MAX_TF_TEXTURES)
      return Status::badInput(where + ": more than " + std::to_string(PC_MAX_TF_TEXTURES) + " " + std::to_string(d) +
                              "-D TF textures (the GLSL path binds at most that many)");
    const int slot = textureCount[d]++;
    out.textures.push_back({d, slot, &tf});
    const char* swz = d == 1 ? ".x" : d == 2 ? ".xy" : ".xyz";
    std::ostringstream s;
    s << "pcTfFromPremultiplied(texture(uTf" << d << "[" << slot << "], (" << u << ")" << swz << "), "
      << (tf.alpha == AlphaMeaning::kExtinction ? 1 : 0) << ")";
    return s.str();
  }
  Expected<std::string> expr(const LobesTf& tf, const std::string& u) {
    const int first = int(out.records.size());
    for (const GaussianLobe& l : tf.lobes) {
      PcLobe r;
      r.mean = v4(l.mean);
      r.sigma = v4(l.sigma);
      r.colorHeight = vec4(float(l.color.x), float(l.color.y), float(l.color.z), float(l.height));
      out.records.push_back(r);
    }
    std::ostringstream s;
    s << "pcTfLobes(" << first << ", " << tf.lobes.size() << ", " << tf.dims << ", " << u << ", "
      << (tf.combine == LobeCombine::kSum ? 1 : 0) << ", " << (tf.alpha == AlphaMeaning::kExtinction ? 1 : 0) << ")";
    return s.str();
  }
  Expected<std::string> expr(const SupGaussianTf& tf, const std::string& u) {
    const int first = int(out.records.size());
    PcLobe head;
    head.mean = v4(tf.centres);
    head.sigma = vec4(float(tf.k), float(tf.height), 0.0f, 0.0f);
    head.colorHeight = vec4(0.0f);
    out.records.push_back(head);
    for (int m = 0; m < tf.dims; ++m) {
      PcLobe c;
      c.mean = vec4(0.0f);
      c.sigma = vec4(0.0f);
      const glm::dvec3 col = tf.colors[std::size_t(m)];
      c.colorHeight = vec4(float(col.x), float(col.y), float(col.z), 0.0f);
      out.records.push_back(c);
    }
    std::ostringstream s;
    s << "pcTfSupGaussian(" << first << ", " << tf.dims << ", " << u << ", "
      << (tf.alpha == AlphaMeaning::kExtinction ? 1 : 0) << ")";
    return s.str();
  }
  Expected<std::string> expr(const BoxTf& tf, const std::string& u) {
    const int first = int(out.records.size());
    for (const TfBox& b : tf.boxes) {
      PcLobe r;
      r.mean = v4(b.lo);
      r.sigma = v4(b.hi);
      r.colorHeight = vec4(float(b.color.x), float(b.color.y), float(b.color.z), float(b.height));
      out.records.push_back(r);
    }
    std::ostringstream s;
    s << "pcTfBoxes(" << first << ", " << tf.boxes.size() << ", " << tf.dims << ", " << u << ", "
      << (tf.alpha == AlphaMeaning::kExtinction ? 1 : 0) << ")";
    return s.str();
  }
};

}  // namespace

Expected<TfProgram> generateTf(const TransferFunction& tf, const std::string& where) {
  Generator g;
  g.where = where;
  std::ostringstream code;
  code << "// Generated for this scene's transfer function (gpu/host/tf_codegen.cpp).\n";
  code << "TfSample pcEvalTf(vec4 u) {\n";
  Status status;
  if (const ProductTf* p = std::get_if<ProductTf>(&tf)) {
    // §12.2: a = Π a_f, c = Σ a_f c_f / Σ a_f, each factor at its own axes.
    code << "  float a = 1.0f, wsum = 0.0f;\n  vec3 csum = vec3(0.0f);\n";
    for (const ProductFactor& f : p->factors) {
      std::ostringstream sub;
      sub << "vec4(";
      for (int k = 0; k < 4; ++k) {
        if (k) sub << ", ";
        if (k < int(f.axes.size())) sub << "u[" << f.axes[std::size_t(k)] << "]";
        else sub << "0.0f";
      }
      sub << ")";
      Expected<std::string> e = std::visit([&](const auto& t) { return g.expr(t, sub.str()); }, f.tf);
      if (!e) return e.status();
      code << "  pcProductAccumulate(" << *e << ", a, wsum, csum);\n";
    }
    code << "  return pcProductResult(a, wsum, csum);\n";
  } else {
    Expected<std::string> e = std::visit(
        [&](const auto& t) -> Expected<std::string> {
          if constexpr (std::is_same_v<std::decay_t<decltype(t)>, ProductTf>) return std::string();
          else return g.expr(t, "u");
        },
        tf);
    if (!e) return e.status();
    code << "  return " << *e << ";\n";
  }
  code << "}\n";
  g.out.glsl = code.str();
  if (g.out.records.empty()) {
    PcLobe dummy;
    dummy.mean = dummy.sigma = dummy.colorHeight = vec4(0.0f);
    g.out.records.push_back(dummy);
  }
  return std::move(g.out);
}

}  // namespace peakcast::gpu
