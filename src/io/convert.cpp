// Converter dispatch and the pieces every converter shares (convert.h), and the .vti writer.
#include "io/convert.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkXMLImageDataWriter.h>

#include "io/vtk_capture.h"

namespace peakcast::io {

namespace fs = std::filesystem;

namespace {

std::string lowerName(const std::string& path) {
  std::string s = fs::path(path).filename().string();
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

void setFiniteRange(Channel& channel) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float v : channel.data)
    if (std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  if (lo > hi) lo = hi = 0.0;
  channel.lo = lo;
  channel.hi = hi;
}

std::uint64_t appendMask(Volume& volume, const std::vector<int>& of) {
  Channel mask;
  mask.name = "mask";
  mask.kind = FieldKind::kGrid;
  mask.data.assign(volume.nodeCount(), 1.0f);
  std::uint64_t masked = 0;
  for (std::size_t i = 0; i < mask.data.size(); ++i) {
    bool valid = true;
    for (int c : of) valid = valid && std::isfinite(volume.channels[std::size_t(c)].data[i]);
    if (!valid) {
      mask.data[i] = 0.0f;
      ++masked;
    }
  }
  setFiniteRange(mask);
  volume.channels.push_back(std::move(mask));
  return masked;
}

Status checkExpectedDims(const std::string& path, const glm::ivec3& dims, const ConvertOptions& options) {
  if (!options.expectDims || *options.expectDims == dims) return Status::ok();
  const glm::ivec3 e = *options.expectDims;
  std::ostringstream s;
  s << path << ": dims " << dims.x << "×" << dims.y << "×" << dims.z << " do not match the expected " << e.x << "×"
    << e.y << "×" << e.z << " (--expect-dims)";
  return Status::badInput(s.str());
}

Expected<Converted> convertSource(const std::string& path, const ConvertOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return Status::badInput(path + (fs::exists(path, ec) ? ": not a regular file" : ": no such file"));
  const std::string name = lowerName(path);
  Expected<Converted> c = Status::badInput(path + ": unknown source format (convert reads .nii, .nii.gz, .cdf, .nc and .vtu)");
  if (endsWith(name, ".nii") || endsWith(name, ".nii.gz")) c = convertNifti(path, options);
  else if (endsWith(name, ".cdf") || endsWith(name, ".nc")) c = convertNetcdf(path, options);
  else if (endsWith(name, ".vtu")) c = convertVtu(path, options);
  if (c && options.flipZ) flipZ(c->volume);
  if (c) {
    c->provenance["flip_z"] = options.flipZ;
    Json& axes = c->provenance["axes"];
    if (options.flipZ && axes.is_array() && axes.size() == 3)
      axes[2]["world"] = "z = N_z - 1 - grid index (flip_z), spacing 1, origin 0";
  }
  return c;
}

void flipZ(Volume& volume) {
  const std::size_t slice = std::size_t(volume.dims.x) * std::size_t(volume.dims.y);
  const int nz = volume.dims.z;
  for (Channel& c : volume.channels) {
    if (c.kind != FieldKind::kGrid) continue;
    for (int k = 0; k < nz / 2; ++k)
      std::swap_ranges(c.data.begin() + std::ptrdiff_t(k * slice), c.data.begin() + std::ptrdiff_t((k + 1) * slice),
                       c.data.begin() + std::ptrdiff_t((nz - 1 - k) * slice));
  }
}

Status writeVtiVolume(const Volume& volume, const std::string& path) {
  if (volume.layout != ChannelLayout::kLinear) {  // vtkImageData is x fastest
    Volume linear = volume;
    setChannelLayout(linear, ChannelLayout::kLinear);
    return writeVtiVolume(linear, path);
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(volume.dims.x, volume.dims.y, volume.dims.z);
  image->SetSpacing(volume.spacing.x, volume.spacing.y, volume.spacing.z);
  image->SetOrigin(volume.origin.x, volume.origin.y, volume.origin.z);
  for (const Channel& c : volume.channels) {
    if (c.kind != FieldKind::kGrid) continue;
    vtkNew<vtkFloatArray> a;
    a->SetName(c.name.c_str());
    a->SetNumberOfComponents(1);
    a->SetNumberOfTuples(vtkIdType(c.data.size()));
    std::copy(c.data.begin(), c.data.end(), a->GetPointer(0));
    image->GetPointData()->AddArray(a);
  }
  vtkcapture::ScopedCapture capture;
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw bytes: NaN and every other bit pattern kept
  writer->SetCompressorTypeToNone();
  writer->SetHeaderTypeToUInt64();
  if (writer->Write() != 1 || capture.failed()) {
    const std::string said = capture.said();
    return Status::failure(path + ": cannot write the .vti file" + (said.empty() ? std::string() : ": " + said));
  }
  return Status::ok();
}

}  // namespace peakcast::io
