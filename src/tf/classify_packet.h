// peakcast — the packet lane's SIMD classification (`render.packet_math: "simd"`; docs/algorithms.md
// §1.3, §1.5, S2, S4; DESIGN.md "Lanes").
//
// With packet_math `simd`, postclass (tag rule `back`) classifies the breakpoints of one
// packet together: the texture lookup of evalTf<float>(TextureTf) and the segment opacity of
// OpacityLaw::alpha<float>, one SIMD lane per breakpoint. The lookup does the scalar lane's
// operations in its order, so it is bit-identical to it; the transcendental functions
// (log1p, expm1, exp, log) are Highway's vector versions (hwy/contrib/math, ≤ 4 ulp each),
// not libm's, so a pixel differs from the `float` lane's by a few float ulps of each segment's
// opacity. Tests hold it to the float lane by a stated tolerance (tests/render/packet_test.cpp);
// `packet_math: "libm"` keeps the packet lane bit-identical to `float`.
//
// Each lane's result depends on its own inputs only, so a pixel never depends on the packet
// width, skipping, thread count or tile; it may depend on the ISA (Highway's MulAdd is a fused
// multiply-add on AVX2, a multiply and an add on SSE4), which the render records
// (stats.simd_target).
#pragma once

#include "core/opacity.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

/// Whether classifyTexturePacket() can read this texture: every texel index (4 floats each)
/// fits the kernel's 32-bit gather offsets.
bool packetClassifiable(const TextureTf& tf);

/// For j < n: the texture sample at u[j·kMaxTfDims …] (evalTf<float>'s lookup) and the opacity
/// of a segment of length ell[j] under `law` (OpacityLaw::alpha<float>, ray's ℓ_tex/ℓ =
/// texScale): alpha[j], and the non-premultiplied colour rgb[3j … 3j+2].
void classifyTexturePacket(const TextureTf& tf, const OpacityLaw& law, float texScale, const float* u,
                           const float* ell, int n, float* alpha, float* rgb);

/// The lookup alone, bit-identical to evalTf<float>(TextureTf)'s (the peak search of the
/// packet lane batches its chord samples with it): for j < n, the stored alpha x[j] and the
/// non-premultiplied colour rgb[3j … 3j+2] (0 where x = 0) at u[j·kMaxTfDims …].
void lookupTexturePacket(const TextureTf& tf, const float* u, int n, float* x, float* rgb);

/// Gaussian lobes (C8) for j < n at u[j·kMaxTfDims …]: κ[j] and the colour rgb[3j … 3j+2], as
/// evalTf<float>(LobesTf) computes them but with Highway's Exp (and Log1p for `opacity`), so
/// within a few float ulps of it, not bit-identical: the packet lane uses it under
/// packet_math `simd` only (its peak search, integrators/peak_chord.h).
void lobesKappaPacket(const LobesTf& tf, const float* u, int n, float* kappa, float* rgb);
/// The same for a sup of Gaussians (§12.1, S13).
void supGaussianKappaPacket(const SupGaussianTf& tf, const float* u, int n, float* kappa, float* rgb);

}  // namespace peakcast
