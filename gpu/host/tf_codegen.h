// peakcast — turns a scene's transfer function into GLSL: `TfSample pcEvalTf(vec4 u)` built
// from gpu/shaders/tf.glsl's blocks, the analytic parameters as PcLobe records, and the
// textures to bind (premultiplied RGBA32F, as TextureTf stores them).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "glsl_shared/pc_shared.h"
#include "peakcast/status.h"
#include "peakcast/transfer_function.h"

namespace peakcast::gpu {

struct TfTextureUpload {
  int dims = 1;                 ///< 1, 2 or 3: sampler1D/2D/3D
  int slot = 0;                 ///< index in uTf1/uTf2/uTf3
  const TextureTf* texture = nullptr;
};

struct TfProgram {
  std::string glsl;              ///< the text of "generated_tf.glsl"
  std::vector<PcLobe> records;   ///< the lobe SSBO (never empty: a zero-size SSBO cannot be bound)
  std::vector<TfTextureUpload> textures;
};

/// Generates the TF code for every TF kind the CPU accepts (textures of 1–3 dims, Gaussian
/// lobes, sup-of-Gaussians, boxes, products of those). Bad input naming `where` if a product
/// has more than PC_MAX_TF_TEXTURES textures of one dimension.
Expected<TfProgram> generateTf(const TransferFunction& tf, const std::string& where);

}  // namespace peakcast::gpu
