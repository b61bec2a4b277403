// peakcast — outputs appear whole or not at all: write to a temporary file in the target's
// directory, then rename over the target. A previous file at the target is untouched until
// the rename, and a failed write leaves nothing behind. Temporaries are registered with the
// signal handler (src/core/interrupt.h), so even a command killed by a second SIGINT/SIGTERM
// leaves none.
#pragma once

#include <string>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::io {

class AtomicOutputs {
 public:
  AtomicOutputs() = default;
  ~AtomicOutputs();  ///< removes every temporary file not committed
  AtomicOutputs(const AtomicOutputs&) = delete;
  AtomicOutputs& operator=(const AtomicOutputs&) = delete;

  /// Registers `target` and returns the temporary path to write it to. The temporary keeps
  /// the target's extension, so format-by-extension writers work on it.
  std::string add(const std::string& target);
  /// Registers `target` and writes `text` to its temporary (a JSON sidecar, a report).
  Status addText(const std::string& target, const std::string& text);
  /// Renames every temporary onto its target (in order of add()).
  Status commit();

 private:
  struct Entry {
    std::string target, temp;
    int slot = -1;  ///< registerTempFile's slot
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

/// Writes `text` to `path` atomically.
Status writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace peakcast::io
