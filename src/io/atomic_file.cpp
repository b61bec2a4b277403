#include "io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/interrupt.h"

namespace peakcast::io {

namespace fs = std::filesystem;

AtomicOutputs::~AtomicOutputs() {
  for (const Entry& e : entries_) {
    std::error_code ec;
    if (!committed_) fs::remove(e.temp, ec);
    unregisterTempFile(e.slot);
  }
}

Status AtomicOutputs::addText(const std::string& target, const std::string& text) {
  const std::string temp = add(target);
  std::ofstream f(temp, std::ios::binary);
  f << text;
  f.close();
  if (!f) return Status::failure(target + ": cannot write");
  return Status::ok();
}

std::string AtomicOutputs::add(const std::string& target) {
  const fs::path t(target);
  const fs::path temp = t.parent_path() / ("." + t.stem().string() + ".tmp" + std::to_string(::getpid()) +
                                           "_" + std::to_string(entries_.size()) + t.extension().string());
  entries_.push_back({target, temp.string(), registerTempFile(temp.string())});
  return temp.string();
}

Status AtomicOutputs::commit() {
  for (Entry& e : entries_) {
    std::error_code ec;
    fs::rename(e.temp, e.target, ec);
    if (ec) return Status::failure(e.target + ": cannot rename the finished file into place: " + ec.message());
    unregisterTempFile(e.slot);  // after the rename: the handler's unlink of the old name is then a no-op
    e.slot = -1;
  }
  committed_ = true;
  return Status::ok();
}

Status writeFileAtomic(const std::string& path, const std::string& text) {
  AtomicOutputs out;
  const std::string temp = out.add(path);
  {
    std::ofstream f(temp, std::ios::binary);
    f << text;
    f.close();
    if (!f) return Status::failure(path + ": cannot write");
  }
  return out.commit();
}

}  // namespace peakcast::io
