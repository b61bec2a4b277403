// peakcast — src/glsl_shared/pc_shared.h's structs as C++, with every std430 size and offset
// checked at compile time: a member added on one side only, or a reordering that changes
// std430 padding, stops the build instead of shifting every field the shader reads.
#pragma once

#include <cstddef>

#include "glsl_shared/pc_shared.h"

namespace peakcast::gpu {

// std430: scalars 4 (double 8), vec4/ivec4 16, dvec4 32; a struct aligns to its largest
// member; arrays of structs have the struct's size as stride. GLM's sizes are GLSL's.
static_assert(sizeof(vec4) == 16 && sizeof(ivec4) == 16 && sizeof(dvec4) == 32 && sizeof(uint) == 4);

static_assert(offsetof(PcCamera, eye) == 0);
static_assert(offsetof(PcCamera, right) == 32);
static_assert(offsetof(PcCamera, up) == 64);
static_assert(offsetof(PcCamera, forward) == 96);
static_assert(offsetof(PcCamera, frame) == 128);
static_assert(offsetof(PcCamera, size) == 160);
static_assert(offsetof(PcCamera, pad0) == 176);
static_assert(sizeof(PcCamera) == 192);  // a multiple of 32, its std430 alignment

static_assert(offsetof(PcChannel, lo) == 0);
static_assert(offsetof(PcChannel, extent) == 16);
static_assert(offsetof(PcChannel, ramp) == 32);
static_assert(offsetof(PcChannel, sphere) == 48);
static_assert(offsetof(PcChannel, ml) == 64);
static_assert(offsetof(PcChannel, misc) == 80);
static_assert(offsetof(PcChannel, info) == 96);
static_assert(sizeof(PcChannel) == 112);

static_assert(offsetof(PcAxis, info) == 0);
static_assert(offsetof(PcAxis, norm) == 16);
static_assert(sizeof(PcAxis) == 32);
static_assert(offsetof(PcShadeChannel, info) == 0);
static_assert(offsetof(PcShadeChannel, norm) == 16);
static_assert(sizeof(PcShadeChannel) == 32);

static_assert(offsetof(PcParams, camera) == 0);
static_assert(offsetof(PcParams, boxLo) == 192);
static_assert(offsetof(PcParams, boxHi) == 224);
static_assert(offsetof(PcParams, march) == 256);
static_assert(offsetof(PcParams, texExtent) == 288);
static_assert(offsetof(PcParams, gridOrigin) == 320);
static_assert(offsetof(PcParams, gridInvSpacing) == 336);
static_assert(offsetof(PcParams, gridSpacing) == 352);
static_assert(offsetof(PcParams, gridBoxLo) == 368);
static_assert(offsetof(PcParams, gridBoxHi) == 384);
static_assert(offsetof(PcParams, gridDims) == 400);
static_assert(offsetof(PcParams, tfRes) == 416);
static_assert(offsetof(PcParams, background) == 432);
static_assert(offsetof(PcParams, dtRef) == 448);
static_assert(offsetof(PcParams, vtkUnitDistance) == 452);
static_assert(offsetof(PcParams, osprayDensityScale) == 456);
static_assert(offsetof(PcParams, ds) == 460);
static_assert(offsetof(PcParams, shading) == 464);
static_assert(offsetof(PcParams, preintRes) == 480);
static_assert(offsetof(PcParams, preintDt) == 484);
static_assert(offsetof(PcParams, ert) == 496);
static_assert(offsetof(PcParams, image) == 512);
static_assert(offsetof(PcParams, opacityLaw) == 528);
static_assert(offsetof(PcParams, correction) == 532);
static_assert(offsetof(PcParams, tagMid) == 536);
static_assert(offsetof(PcParams, peakCorrected) == 540);
static_assert(offsetof(PcParams, chordLiteral) == 544);
static_assert(offsetof(PcParams, splinePaperTangents) == 548);
static_assert(offsetof(PcParams, splinePolygonLength) == 552);
static_assert(offsetof(PcParams, maxTfSamples) == 556);
static_assert(offsetof(PcParams, shadingOn) == 560);
static_assert(offsetof(PcParams, normalRule) == 564);
static_assert(offsetof(PcParams, shadeChannelCount) == 568);
static_assert(offsetof(PcParams, preintNearest) == 572);
static_assert(offsetof(PcParams, dims) == 576);
static_assert(offsetof(PcParams, axes) == 592);
static_assert(offsetof(PcParams, shadeChannels) == 592 + 32 * PC_MAX_DIMS);
static_assert(offsetof(PcParams, channels) == 592 + 64 * PC_MAX_DIMS);
static_assert(offsetof(PcParams, tileW) == 592 + 64 * PC_MAX_DIMS + 112 * PC_MAX_CHANNELS);
static_assert(offsetof(PcParams, tileH) == offsetof(PcParams, tileW) + 4);
static_assert(offsetof(PcParams, boxW0) == offsetof(PcParams, tileW) + 8);
static_assert(offsetof(PcParams, boxW1) == offsetof(PcParams, tileW) + 12);
static_assert(offsetof(PcParams, nodeLo) == 1536);
static_assert(offsetof(PcParams, nodeHi) == 1552);
// std430 rounds the block up to its 32-byte alignment; the C++ struct ends exactly there.
static_assert(sizeof(PcParams) == 1568 && sizeof(PcParams) % 32 == 0);

// The probe buffer: the header (64 bytes in std430), then the records (stride 144).
static_assert(offsetof(PcProbeHeader, ray) == 0);
static_assert(offsetof(PcProbeHeader, info) == 32);
static_assert(sizeof(PcProbeHeader) == 64);
static_assert(offsetof(PcProbeSegment, t) == 0);
static_assert(offsetof(PcProbeSegment, color) == 96);
static_assert(offsetof(PcProbeSegment, acc) == 112);
static_assert(offsetof(PcProbeSegment, counts) == 128);
static_assert(sizeof(PcProbeSegment) == 144);

static_assert(offsetof(PcPixel, rgba) == 0);
static_assert(offsetof(PcPixel, depth) == 16);
static_assert(offsetof(PcPixel, samples) == 20);
static_assert(offsetof(PcPixel, segments) == 24);
static_assert(offsetof(PcPixel, capHits) == 28);
static_assert(offsetof(PcPixel, flags) == 32);
static_assert(offsetof(PcPixel, solverIterations) == 36);
static_assert(sizeof(PcPixel) == 48);  // the array stride of pixels[]

static_assert(offsetof(PcLobe, mean) == 0);
static_assert(offsetof(PcLobe, sigma) == 16);
static_assert(offsetof(PcLobe, colorHeight) == 32);
static_assert(sizeof(PcLobe) == 48);

}  // namespace peakcast::gpu
