// peakcast data_gen — `marschner-lobb`: the standard test signal of docs/algorithms.md §12.4 (and
// C6), sampled on a grid. Channels "value" = ρ_ML(x, y, z) and "value_yzx" = ρ_ML(y, z, x),
// with the box mapped linearly onto [−1, 1]^3; both lie in [0, 1].
#pragma once

#include "data_gen/generator.h"

namespace peakcast::datagen {

const Generator& marschnerLobbGenerator();

}  // namespace peakcast::datagen
