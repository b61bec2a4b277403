#include "tf/preint_table.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <variant>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/interrupt.h"
#include "core/opacity.h"
#include "tf/tf_eval.h"

namespace peakcast {

namespace {

/// A partial over-composite of consecutive sub-samples (§1.5): premultiplied colour, opacity
/// and transmittance, carried separately (C4) so α never comes from 1 − T.
struct Over {
  double c[3];
  double alpha;
  double T;
};

/// (a)∘(b): the front part a over the back part b. T = 0 makes α exactly 1.
inline Over over(const Over& a, const Over& b) {
  Over r;
  for (int k = 0; k < 3; ++k) r.c[k] = a.c[k] + a.T * b.c[k];
  r.alpha = a.alpha + a.T * b.alpha;
  r.T = a.T * b.T;
  if (r.T == 0.0) r.alpha = 1.0;
  return r;
}

inline PreintEntry toEntry(const Over& o) {
  PreintEntry e;
  for (int k = 0; k < 3; ++k) e.color[k] = o.c[k];
  e.alpha = o.alpha;
  return e;
}

TfValue evalAt(const TransferFunction& tf, double u) {
  return std::visit(
      [&](const auto& t) {
        const TfSample<double> s = evalTf<double>(t, &u);
        TfValue v;
        v.kappa = s.kappa;
        v.color = glm::dvec3(s.color.x, s.color.y, s.color.z);
        return v;
      },
      tf);
}

/// One sub-sample as an Over element: α = corr(a(σ), ℓ_sub) via κ (S2), C = α c.
inline Over element(const TfValue& v, double subEll, const PreintTableParams& p) {
  const double a = alphaFromKappa(v.kappa, subEll, p.dtRef, p.correction);
  Over o;
  for (int k = 0; k < 3; ++k) o.c[k] = a * v.color[k];
  o.alpha = a;
  o.T = 1.0 - a;
  return o;
}

/// Windows of length K over seq starting at every multiple of q up to the last full window,
/// aggregated without division (van Herk / Gil–Werman): blocks of K, suffix composites S and
/// prefix composites P inside each block; a window at m0 is S[m0] if m0 is block-aligned, else
/// S[m0] ∘ P[m0 + K − 1]. out(w, value) receives window w (start q·w).
template <class Out>
void slidingWindows(const std::vector<Over>& seq, std::int64_t K, std::int64_t q,
                    std::vector<Over>& S, std::vector<Over>& P, Out&& out) {
  const std::int64_t n = std::int64_t(seq.size());
  S.resize(std::size_t(n));
  P.resize(std::size_t(n));
  for (std::int64_t b0 = 0; b0 < n; b0 += K) {
    const std::int64_t b1 = std::min(n, b0 + K);  // block [b0, b1)
    S[std::size_t(b1 - 1)] = seq[std::size_t(b1 - 1)];
    for (std::int64_t m = b1 - 2; m >= b0; --m) S[std::size_t(m)] = over(seq[std::size_t(m)], S[std::size_t(m + 1)]);
    P[std::size_t(b0)] = seq[std::size_t(b0)];
    for (std::int64_t m = b0 + 1; m < b1; ++m) P[std::size_t(m)] = over(P[std::size_t(m - 1)], seq[std::size_t(m)]);
  }
  for (std::int64_t w = 0, m0 = 0; m0 + K <= n; ++w, m0 += q) {
    if (m0 % K == 0)
      out(w, S[std::size_t(m0)]);
    else
      out(w, over(S[std::size_t(m0)], P[std::size_t(m0 + K - 1)]));
  }
}

}  // namespace

int preintResolution(const Scene& scene) {
  if (scene.render.preint.resolution) return *scene.render.preint.resolution;
  return std::max(2, tfAxisResolution(scene.tf, 0));
}

int preintSubsteps(const Scene& scene) {
  if (scene.render.preint.substeps) return *scene.render.preint.substeps;
  const int Wpi = preintResolution(scene);
  if (Wpi < 2) return 1;
  const double W = tfAxisResolution(scene.tf, 0);
  return int(std::max(1.0, std::ceil(4.0 * W / double(Wpi - 1))));
}

std::uint64_t preintTableBytes(int resolution, int substeps) {
  if (resolution < 2 || substeps < 1) return 0;
  const double W = resolution, L = double(substeps) * (W - 1.0);
  // Entries, plus per-lattice TF samples and the (element, suffix, prefix) scratch of a few
  // concurrent window passes.
  const double bytes = W * W * sizeof(PreintEntry) + L * (sizeof(TfValue) + 12.0 * sizeof(Over));
  return bytes >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : std::uint64_t(bytes);
}

PreintEntry preintQuadrature(const TransferFunction& tf, double sf, double sb, double ell,
                             std::int64_t K, double dtRef, OpacityCorrection correction) {
  PreintTableParams p;
  p.dtRef = dtRef;
  p.correction = correction;
  const double sub = ell / double(K);
  Over acc{{0.0, 0.0, 0.0}, 0.0, 1.0};
  for (std::int64_t j = 0; j < K; ++j) {
    const double s = sf + (double(j) + 0.5) / double(K) * (sb - sf);
    acc = over(acc, element(evalAt(tf, s), sub, p));
    if (acc.T == 0.0) break;
  }
  return toEntry(acc);
}

Expected<PreintTable> buildPreintTable(const TransferFunction& tf, const PreintTableParams& p,
                                       const std::string& where) {
  if (tfDims(tf) != 1)
    return Status::badInput(where + ".mode = preint: needs a 1-D TF (M = 1), this one is " +
                            std::to_string(tfDims(tf)) + "-D");
  if (p.resolution < 2) {
    std::ostringstream s;
    s << where << ".preint.resolution = " << p.resolution
      << ": a preintegration table needs W_pi ≥ 2 nodes (docs/algorithms.md §14.2)";
    return Status::badInput(s.str());
  }
  if (p.substeps < 1) {
    std::ostringstream s;
    s << where << ".preint.substeps = " << p.substeps << ": must be ≥ 1";
    return Status::badInput(s.str());
  }
  const std::uint64_t bytes = preintTableBytes(p.resolution, p.substeps);
  if (bytes > kPreintTableBudget) {
    std::ostringstream s;
    s << where << ".preint.resolution = " << p.resolution << " with substeps = " << p.substeps
      << ": the preintegration table would need " << double(bytes) / double(1 << 20)
      << " MiB, more than the " << (kPreintTableBudget >> 20)
      << " MiB budget; lower render.preint.resolution or use variant \"exact\"";
    return Status::badInput(s.str());
  }
  if (!(std::isfinite(p.dt) && p.dt > 0.0) || !(std::isfinite(p.dtRef) && p.dtRef > 0.0))
    return Status::badInput(where + ".dt: the preintegration table needs finite Δt, dt_ref > 0");

  const int W = p.resolution;
  const std::int64_t q = p.substeps;
  const std::int64_t L = q * (W - 1);
  PreintTable table;
  table.resolution = W;
  table.dt = p.dt;
  table.entries.assign(std::size_t(W) * W, PreintEntry{});

  // The global sub-sample lattice σ_m = (m + ½)/L shared by every entry, and the nodes s_i.
  std::vector<TfValue> lattice(static_cast<std::size_t>(L)), nodes(static_cast<std::size_t>(W));
  for (std::int64_t m = 0; m < L; ++m) lattice[std::size_t(m)] = evalAt(tf, (double(m) + 0.5) / double(L));
  for (int i = 0; i < W; ++i) nodes[std::size_t(i)] = evalAt(tf, double(i) / double(W - 1));

  if (p.color == PreintColor::kFull) {
    // Diagonal: K = 1, one sample at the node with ℓ = Δt.
    for (int i = 0; i < W; ++i) table.entries[std::size_t(i) * W + i] = toEntry(element(nodes[std::size_t(i)], p.dt, p));
    tbb::parallel_for(tbb::blocked_range<int>(1, W), [&](const tbb::blocked_range<int>& r) {
      std::vector<Over> fwd(static_cast<std::size_t>(L)), bwd(static_cast<std::size_t>(L)), S, P;
      for (int k = r.begin(); k != r.end(); ++k) {
        if (interruptRequested()) return;  // polled per diagonal: a large table stops within one
        const std::int64_t K = q * k;
        const double sub = p.dt / double(K);
        for (std::int64_t m = 0; m < L; ++m) {
          fwd[std::size_t(m)] = element(lattice[std::size_t(m)], sub, p);
          bwd[std::size_t(L - 1 - m)] = fwd[std::size_t(m)];
        }
        if (p.builder == PreintBuilder::kBruteForce) {
          for (int i = 0; i + k < W; ++i) {
            Over up{{0.0, 0.0, 0.0}, 0.0, 1.0}, down = up;
            for (std::int64_t t = 0; t < K; ++t) {
              // (i, i+k): σ_{qi}, σ_{qi+1}, … ; (i+k, i): σ_{q(i+k)−1}, σ_{q(i+k)−2}, …
              up = over(up, fwd[std::size_t(q * i + t)]);
              down = over(down, fwd[std::size_t(q * (i + k) - 1 - t)]);
            }
            table.entries[std::size_t(i) * W + (i + k)] = toEntry(up);
            table.entries[std::size_t(i + k) * W + i] = toEntry(down);
          }
        } else {
          slidingWindows(fwd, K, q, S, P, [&](std::int64_t w, const Over& o) {
            table.entries[std::size_t(w) * W + std::size_t(w + k)] = toEntry(o);
          });
          // Reversed sequence: window w starts below node W−1−w and runs down k nodes.
          slidingWindows(bwd, K, q, S, P, [&](std::int64_t w, const Over& o) {
            const std::int64_t front = W - 1 - w;
            table.entries[std::size_t(front) * W + std::size_t(front - k)] = toEntry(o);
          });
        }
      }
    });
    if (interruptRequested()) return interruptedStatus();
    return table;
  }

  // Integral functions (§3.3 item 3) for engel / engel-clamped / normalised:
  // T_κ(s_i) = Σ_{m<qi} κ'_m h, K_κ(s_i) = Σ_{m<qi} κ'_m c_m h with κ' clamped to a ≤ 1 − 10⁻⁶.
  const double kappaMax = -std::log1p(-kPreintMaxApproxOpacity);
  auto clampKappa = [&](double k) { return std::min(k, kappaMax); };
  const double h = 1.0 / double(L);
  std::vector<double> Tk(std::size_t(W), 0.0);
  std::vector<glm::dvec3> Kc(std::size_t(W), glm::dvec3(0.0));
  {
    double t = 0.0;
    glm::dvec3 kc(0.0);
    for (std::int64_t m = 0; m < L; ++m) {
      if (m % q == 0) {
        Tk[std::size_t(m / q)] = t;
        Kc[std::size_t(m / q)] = kc;
      }
      const TfValue& v = lattice[std::size_t(m)];
      const double kap = clampKappa(v.kappa);
      t += kap * h;
      kc += v.color * (kap * h);
    }
    Tk[std::size_t(W - 1)] = t;
    Kc[std::size_t(W - 1)] = kc;
  }
  const double lenRatio = p.dt / p.dtRef;  // ℓ/dt_ref: τ = κ/dt_ref
  for (int i = 0; i < W; ++i) {
    for (int j = 0; j < W; ++j) {
      PreintEntry e;
      glm::dvec3 C;
      if (i == j) {  // diagonal limits of (S5), (S7)
        const TfValue& v = nodes[std::size_t(i)];
        const double kap = clampKappa(v.kappa);
        e.alpha = alphaFromKappa(kap, p.dt, p.dtRef, p.correction);
        C = p.color == PreintColor::kNormalised ? v.color * e.alpha : v.color * (lenRatio * kap);
      } else {
        const double ds = double(j - i) / double(W - 1);
        const double dT = Tk[std::size_t(j)] - Tk[std::size_t(i)];
        const glm::dvec3 dK = Kc[std::size_t(j)] - Kc[std::size_t(i)];
        e.alpha = alphaFromKappa(dT / ds, p.dt, p.dtRef, p.correction);  // (S5)
        if (p.color == PreintColor::kNormalised)
          C = dT != 0.0 ? dK * (e.alpha / dT) : glm::dvec3(0.0);  // (S7) C_N
        else
          C = dK * (lenRatio / ds);  // (S7) C_E
      }
      for (int c = 0; c < 3; ++c) {
        e.color[c] = C[c];
        if (p.color == PreintColor::kEngelClamped) e.color[c] = std::min(e.color[c], e.alpha);
      }
      table.entries[std::size_t(i) * W + j] = e;
    }
  }
  return table;
}

}  // namespace peakcast
