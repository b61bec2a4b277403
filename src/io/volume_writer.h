// peakcast — writing volumes (peakcast gen's output): raw + JSON sidecar (the format
// io::readRawVolume reads, one raw file per channel, with a "provenance" block) or VTK XML
// image data (.vti, provenance as the field-data string "peakcast_provenance"). Both appear
// whole or not at all (io::AtomicOutputs).
#pragma once

#include <string>

#include "core/json_reader.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast::io {

/// Storage type of every channel in the file.
enum class StoredType { kFloat32, kUint8, kUint16 };
const char* storedTypeName(StoredType t);  ///< "float32", "uint8", "uint16"

/// Writes every grid channel of `volume` to `path`: ".json" → sidecar plus
/// <stem>.<channel>.raw beside it; ".vti" → one VTK XML image file (same origin and spacing).
/// Integer types need integral values in range (kBadInput otherwise, nothing written). Another
/// extension is kBadInput. `provenance` (an object, may be null) is stored with the data.
Status writeVolumeFile(const Volume& volume, const std::string& path, StoredType type, const io::Json& provenance);

}  // namespace peakcast::io
