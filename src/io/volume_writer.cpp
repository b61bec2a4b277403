#include "io/volume_writer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
#include <vtkXMLImageDataWriter.h>

#include "io/atomic_file.h"
#include "io/volume_io.h"

namespace peakcast::io {

namespace fs = std::filesystem;

const char* storedTypeName(StoredType t) {
  switch (t) {
    case StoredType::kFloat32: return "float32";
    case StoredType::kUint8: return "uint8";
    case StoredType::kUint16: return "uint16";
  }
  return "?";
}

namespace {

double typeMax(StoredType t) { return t == StoredType::kUint8 ? 255.0 : 65535.0; }

Status checkIntegral(const Volume& v, StoredType t, const std::string& path) {
  if (t == StoredType::kFloat32) return Status::ok();
  for (const Channel& c : v.channels)
    for (float x : c.data)
      if (!(x >= 0.0f && double(x) <= typeMax(t) && x == std::floor(x)))
        return Status::badInput(path + ": channel '" + c.name + "' holds " + std::to_string(x) +
                                ", which " + storedTypeName(t) + " cannot store");
  return Status::ok();
}

// Raw + JSON through the project's one raw writer (src/io/raw_reader.cpp).
Status writeRaw(const Volume& volume, const std::string& sidecarPath, StoredType t, const io::Json& provenance) {
  return io::writeRawVolume(volume, sidecarPath, provenance, storedTypeName(t));
}

Status writeVti(const Volume& volume, const std::string& path, StoredType t, const io::Json& provenance) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(volume.dims.x, volume.dims.y, volume.dims.z);
  image->SetSpacing(volume.spacing.x, volume.spacing.y, volume.spacing.z);
  image->SetOrigin(volume.origin.x, volume.origin.y, volume.origin.z);
  const vtkIdType n = vtkIdType(volume.nodeCount());
  for (const Channel& c : volume.channels) {
    vtkSmartPointer<vtkDataArray> array;
    if (t == StoredType::kFloat32) {
      auto a = vtkSmartPointer<vtkFloatArray>::New();
      a->SetNumberOfTuples(n);
      std::copy(c.data.begin(), c.data.end(), a->GetPointer(0));
      array = a;
    } else if (t == StoredType::kUint8) {
      auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
      a->SetNumberOfTuples(n);
      for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, static_cast<unsigned char>(c.data[std::size_t(i)]));
      array = a;
    } else {
      auto a = vtkSmartPointer<vtkUnsignedShortArray>::New();
      a->SetNumberOfTuples(n);
      for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, static_cast<unsigned short>(c.data[std::size_t(i)]));
      array = a;
    }
    array->SetName(c.name.c_str());
    image->GetPointData()->AddArray(array);
  }
  if (!provenance.is_null()) {
    vtkNew<vtkStringArray> p;
    p->SetName("peakcast_provenance");
    p->InsertNextValue(provenance.dump());
    image->GetFieldData()->AddArray(p);
  }
  io::AtomicOutputs outputs;
  const std::string temp = outputs.add(path);
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(temp.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) return Status::failure(path + ": VTK could not write the file");
  return outputs.commit();
}

}  // namespace

Status writeVolumeFile(const Volume& volume, const std::string& path, StoredType type, const io::Json& provenance) {
  if (volume.layout != ChannelLayout::kLinear) {  // files are x fastest
    Volume linear = volume;
    setChannelLayout(linear, ChannelLayout::kLinear);
    return writeVolumeFile(linear, path, type, provenance);
  }
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".json" && ext != ".vti")
    return Status::badInput(path + ": the output must be a .json (raw + sidecar) or .vti path");
  for (const Channel& c : volume.channels)
    if (c.kind != FieldKind::kGrid) return Status::badInput(path + ": channel '" + c.name + "' is not a grid");
  if (Status s = checkIntegral(volume, type, path); !s) return s;
  return ext == ".json" ? writeRaw(volume, path, type, provenance) : writeVti(volume, path, type, provenance);
}

}  // namespace peakcast::io
