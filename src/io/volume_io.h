// peakcast — volume readers: raw + JSON sidecar (here) and VTK-backed formats
// (.vti, .vtk, .nrrd, .mha/.mhd in vtk_reader.cpp).
#pragma once

#include <string>
#include <vector>

#include "core/json_reader.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast::io {

/// Reads a volume file, choosing the reader by extension: `.json` (raw sidecar), `.vti`,
/// `.vtk`, `.nrrd`/`.nhdr`, `.mha`/`.mhd`. Only the channels named in `channels` are loaded
/// (all when empty); a missing channel is kBadInput naming it and listing those present.
/// Every loaded channel is sanitised (§1.2). `where` prefixes messages (scene file + field).
/// With `slab` (a distributed rank, #22): a raw sidecar reads only the slab's bytes (its
/// channel ranges reduced over the ranks before sanitising); other formats are read whole
/// (the scene loader cuts them).
struct SlabRequest;
Expected<Volume> readVolume(const std::string& path, const std::vector<std::string>& channels,
                            const std::string& where, const SlabRequest* slab = nullptr);

/// Raw volume described by a JSON sidecar:
///   {"peakcast_raw": 1, "dims": [X,Y,Z], "dtype": "uint8|uint16|int16|float32|float64",
///    "byte_order": "little|big", "spacing": [..], "origin": [..],
///    "channels": [{"name": "value", "file": "v.raw", "offset": 0}]}
/// Each channel is X·Y·Z values, x fastest, starting `offset` bytes into its file (relative
/// paths are relative to the sidecar). The file must hold exactly offset + X·Y·Z·size bytes
/// unless "allow_trailing": true. An optional "provenance" object (written by `peakcast
/// convert`: source, licence, checksums) is accepted and not used.
Expected<Volume> readRawVolume(const std::string& sidecarPath,
                               const std::vector<std::string>& channels, const std::string& where,
                               const SlabRequest* slab = nullptr);

/// Writes every grid channel of `volume` as raw files beside `sidecarPath` (named
/// <stem>.<channel>.raw, native byte order, recorded) plus the sidecar. Atomic: all files or
/// none. A non-null `provenance` object is stored under the sidecar's "provenance" key.
/// `dtype` "float32" (the data as is) or "uint8" / "uint16": every value must then be an
/// integer in the type's range, else bad input naming the channel and value.
Status writeRawVolume(const Volume& volume, const std::string& sidecarPath, const Json& provenance = Json(),
                      const std::string& dtype = "float32");

/// VTK-backed reader (vtk_reader.cpp): image data from .vti (XML), .vtk (legacy structured
/// points / image data), .nrrd/.nhdr, .mha/.mhd. Point-data arrays become channels (an
/// n-component array "v" becomes "v[0]".."v[n-1]"); values are converted to float32.
Expected<Volume> readVtkVolume(const std::string& path, const std::vector<std::string>& channels,
                               const std::string& where, const SlabRequest* slab = nullptr);

}  // namespace peakcast::io
