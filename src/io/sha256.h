// peakcast — SHA-256 (FIPS 180-4) of bytes and of files, for the checksums that
// `peakcast convert` records (source file, written files).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "peakcast/status.h"

namespace peakcast::io {

/// Incremental SHA-256.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  /// The digest as 64 lower-case hex digits; the object must not be updated afterwards.
  std::string hexDigest();

 private:
  void block(const unsigned char* p);
  std::uint32_t h_[8];
  unsigned char buffer_[64];
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;  ///< bytes so far
};

std::string sha256Hex(const void* data, std::size_t size);
/// SHA-256 of a file's bytes; kBadInput if it cannot be read.
Expected<std::string> sha256File(const std::string& path);

}  // namespace peakcast::io
