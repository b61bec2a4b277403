// peakcast — the C++ side of src/glsl_shared/: what pc_shared.h needs to compile as C++ against
// GLM, whose names mirror GLSL (STYLE.md "Scalar-exact and SIMD share one definition"). The
// GLSL side defines the same macros at the top of pc_shared.h.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace peakcast::gpu {

// GLM spells GLSL's types and functions; the shared header calls them unqualified.
using namespace glm;
using uint = std::uint32_t;

}  // namespace peakcast::gpu

/// A function both sides compile: `inline` in C++, nothing in GLSL.
#define PC_FN inline
/// Output parameters: a reference in C++, `out`/`inout` in GLSL.
#define PC_OUT(T) T&
#define PC_INOUT(T) T&
/// The shared code lives in peakcast::gpu on the C++ side (GLSL has no namespaces).
#define PC_NAMESPACE_BEGIN namespace peakcast::gpu {
#define PC_NAMESPACE_END }
