// peakcast — converters from data sets as Debian packages ship them to peakcast volumes
// (`peakcast convert`, data_gen/real/):
//
//   .nii / .nii.gz   NIfTI-1 through VTK (vtkNIFTIImageReader)        nifti_convert.cpp
//   .cdf / .nc       classic NetCDF through io/netcdf_reader.h        netcdf_convert.cpp
//   .vtu             VTK XML unstructured grid, resampled onto a      vtu_resample.cpp
//                    regular grid with vtkResampleToImage
//
// A converted volume keeps "no value" as NaN in its channels (it is written so, and the §1.2
// sanitiser replaces it at load); wherever a value is missing, a "mask" channel (1 valid,
// 0 missing, no NaN) says so, for TFs that must never classify a missing node. The Json
// `provenance` block records what was read and how: it goes into the output's sidecar.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/json_reader.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast::io {

struct ConvertOptions {
  /// NetCDF variables / VTU point arrays to convert, in this order (empty: every 3-D
  /// variable of the NetCDF file; the VTU default is given in convertVtu).
  std::vector<std::string> fields;
  /// When set, the converted grid must have exactly these dims (kBadInput otherwise).
  std::optional<glm::ivec3> expectDims;
  /// VTU only: the regular grid's node counts (default: isotropic, about 64 nodes along the
  /// longest side).
  std::optional<glm::ivec3> resampleDims;
  /// VTU only: a 3-component point array; its resampled curl's magnitude becomes channel
  /// "vorticity" (empty: none).
  std::string vorticityOf;
  /// Reverse the order of the z slices (node k becomes node N_z − 1 − k), e.g. for a NetCDF
  /// depth axis with positive = down, so that x east, y north, z up is right-handed and
  /// images are not mirrored. Applied last, recorded in the provenance ("flip_z").
  bool flipZ = false;
};

/// A converted volume: grid channels of float32 (NaN where the source has no value, never
/// sanitised; lo/hi are over the finite values), and what was done, for the sidecar.
struct Converted {
  Volume volume;
  Json provenance;  ///< "reader", "source_format", per-field facts, axes, resampling
};

/// Converts by extension (.nii, .nii.gz, .cdf, .nc, .vtu). Messages name the file and, where
/// one is at fault, the field; every failure of the input is kBadInput.
Expected<Converted> convertSource(const std::string& path, const ConvertOptions& options);

Expected<Converted> convertNifti(const std::string& path, const ConvertOptions& options);
Expected<Converted> convertNetcdf(const std::string& path, const ConvertOptions& options);
Expected<Converted> convertVtu(const std::string& path, const ConvertOptions& options);

/// Reverses the z order of every grid channel of `volume` in place.
void flipZ(Volume& volume);

/// Fills lo/hi of a grid channel from its finite values (0, 0 if none), leaving NaN in place.
void setFiniteRange(Channel& channel);

/// Appends channel "mask": 1 where every channel in `of` is finite, else 0. Returns the
/// number of masked (0) nodes.
std::uint64_t appendMask(Volume& volume, const std::vector<int>& of);

/// Checks options.expectDims against the converted dims ("<path>: dims ...").
Status checkExpectedDims(const std::string& path, const glm::ivec3& dims, const ConvertOptions& options);

/// Writes `volume` as .vti (VTK XML image data, raw appended float32 point arrays, NaN kept),
/// atomically.
Status writeVtiVolume(const Volume& volume, const std::string& path);

}  // namespace peakcast::io
