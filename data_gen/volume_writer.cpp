#include "data_gen/volume_writer.h"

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

namespace peakcast::datagen {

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

// Little-endian bytes of one channel in the stored type.
std::vector<unsigned char> channelBytes(const Channel& c, StoredType t) {
  static_assert(std::endian::native == std::endian::little, "raw writer assumes a little-endian host");
  std::vector<unsigned char> out;
  if (t == StoredType::kFloat32) {
    out.resize(c.data.size() * 4);
    std::copy_n(reinterpret_cast<const unsigned char*>(c.data.data()), out.size(), out.data());
  } else if (t == StoredType::kUint8) {
    out.resize(c.data.size());
    for (std::size_t i = 0; i < c.data.size(); ++i) out[i] = static_cast<unsigned char>(c.data[i]);
  } else {
    out.resize(c.data.size() * 2);
    for (std::size_t i = 0; i < c.data.size(); ++i) {
      const auto v = static_cast<std::uint16_t>(c.data[i]);
      out[2 * i] = static_cast<unsigned char>(v & 0xff);
      out[2 * i + 1] = static_cast<unsigned char>(v >> 8);
    }
  }
  return out;
}

Status writeRaw(const Volume& volume, const std::string& sidecarPath, StoredType t, const io::Json& provenance) {
  const fs::path side(sidecarPath);
  io::Json doc;
  doc["peakcast_raw"] = 1;
  doc["dims"] = {volume.dims.x, volume.dims.y, volume.dims.z};
  doc["spacing"] = {volume.spacing.x, volume.spacing.y, volume.spacing.z};
  doc["origin"] = {volume.origin.x, volume.origin.y, volume.origin.z};
  doc["dtype"] = storedTypeName(t);
  doc["byte_order"] = "little";
  doc["channels"] = io::Json::array();
  if (!provenance.is_null()) doc["provenance"] = provenance;
  io::AtomicOutputs outputs;
  for (const Channel& c : volume.channels) {
    const std::string file = side.stem().string() + "." + c.name + ".raw";
    const std::string temp = outputs.add((side.parent_path() / file).string());
    const std::vector<unsigned char> bytes = channelBytes(c, t);
    std::ofstream out(temp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.close();
    if (!out) return Status::failure(temp + ": cannot write");
    doc["channels"].push_back({{"name", c.name}, {"file", file}, {"offset", 0}});
  }
  const std::string temp = outputs.add(sidecarPath);
  {
    std::ofstream out(temp, std::ios::binary);
    out << doc.dump(2) << "\n";
    out.close();
    if (!out) return Status::failure(temp + ": cannot write");
  }
  return outputs.commit();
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
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".json" && ext != ".vti")
    return Status::badInput(path + ": the output must be a .json (raw + sidecar) or .vti path");
  for (const Channel& c : volume.channels)
    if (c.kind != FieldKind::kGrid) return Status::badInput(path + ": channel '" + c.name + "' is not a grid");
  if (Status s = checkIntegral(volume, type, path); !s) return s;
  return ext == ".json" ? writeRaw(volume, path, type, provenance) : writeVti(volume, path, type, provenance);
}

}  // namespace peakcast::datagen
