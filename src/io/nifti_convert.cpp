// NIfTI-1 (.nii, .nii.gz) → peakcast volume (convert.h), read through VTK's
// vtkNIFTIImageReader (gzip included). One scalar channel "value" in the file's voxel order
// (VTK's, which reverses the slice order only when the header's qfac is −1; recorded, and the
// provenance's `axes` says which order the nodes hold), spacing
// |pixdim|; the sform (else the qform) places the grid in scanner mm, its axis flips and
// permutations applied and an oblique matrix refused (io/axis_alignment.h). scl_slope / scl_inter are applied when they are not the
// identity (slope 0 means "unscaled", as NIfTI says). A truncated file, a bad header, a 4-D
// series or a multi-component image is kBadInput quoting VTK.
#include <cmath>
#include <limits>
#include <sstream>

#include <vtkDataArray.h>
#include <vtkInformation.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNIFTIImageHeader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkType.h>
#include <vtkVersionMacros.h>

#include "core/memory_budget.h"
#include "io/axis_alignment.h"
#include "io/convert.h"
#include "io/vtk_capture.h"

namespace peakcast::io {

namespace {

template <class T>
void copyValues(const T* src, std::size_t n, float* dst) {
  for (std::size_t i = 0; i < n; ++i) dst[i] = static_cast<float>(src[i]);
}

const char* niftiTypeName(int code) {
  switch (code) {
    case 2: return "uint8";
    case 4: return "int16";
    case 8: return "int32";
    case 16: return "float32";
    case 64: return "float64";
    case 256: return "int8";
    case 512: return "uint16";
    case 768: return "uint32";
    case 1024: return "int64";
    case 1280: return "uint64";
    default: return "other";
  }
}

Json matrixJson(vtkMatrix4x4* m) {
  if (m == nullptr) return Json();
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m->GetElement(r, 0), m->GetElement(r, 1), m->GetElement(r, 2), m->GetElement(r, 3)});
  return rows;
}

}  // namespace

Expected<Converted> convertNifti(const std::string& path, const ConvertOptions& options) {
  if (!options.fields.empty() && !(options.fields.size() == 1 && options.fields[0] == "value"))
    return Status::badInput(path + ": --fields: a NIfTI file has one field, 'value'");
  vtkcapture::ScopedCapture capture;
  vtkNew<vtkNIFTIImageReader> reader;
  if (!reader->CanReadFile(path.c_str())) {
    const std::string said = capture.said();
    return Status::badInput(path + ": not a NIfTI-1 file (bad header or unreadable gzip stream)" +
                            (said.empty() ? std::string() : ": " + said));
  }
  reader->SetFileName(path.c_str());
  // dim[1..3] of the header against the memory budget, before VTK allocates the voxels.
  reader->UpdateInformation();
  if (vtkInformation* info = reader->GetOutputInformation(0);
      info != nullptr && info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT())) {
    int e[6];
    info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), e);
    if (e[1] >= e[0] && e[3] >= e[2] && e[5] >= e[4])
      if (Status s = memory::check(memory::checkedProduct({std::uint64_t(std::int64_t(e[1]) - e[0] + 1),
                                                           std::uint64_t(std::int64_t(e[3]) - e[2] + 1),
                                                           std::uint64_t(std::int64_t(e[5]) - e[4] + 1), sizeof(float)}),
                                   path + ": dim[1..3] = " + std::to_string(e[1] - e[0] + 1) + "×" +
                                       std::to_string(e[3] - e[2] + 1) + "×" + std::to_string(e[5] - e[4] + 1));
          !s)
        return s;
  }
  reader->Update();
  if (capture.failed() || reader->GetErrorCode() != 0) {
    const std::string said = capture.said();
    return Status::badInput(path + ": cannot read the NIfTI file" + (said.empty() ? std::string() : ": " + said));
  }
  vtkNIFTIImageHeader* header = reader->GetNIFTIHeader();
  vtkImageData* image = reader->GetOutput();
  vtkDataArray* scalars = image != nullptr ? image->GetPointData()->GetScalars() : nullptr;
  if (header == nullptr || scalars == nullptr) return Status::badInput(path + ": the NIfTI reader returned no image");
  const int rank = int(header->GetDim(0));
  for (int d = 4; d <= rank && d <= 7; ++d)
    if (header->GetDim(d) > 1)
      return Status::badInput(path + ": dim[" + std::to_string(d) + "] = " + std::to_string(header->GetDim(d)) +
                              ": a series of volumes; only a single 3-D volume is converted");
  if (scalars->GetNumberOfComponents() != 1)
    return Status::badInput(path + ": " + std::to_string(scalars->GetNumberOfComponents()) +
                            "-component voxels (RGB?); only scalar volumes are converted");

  Converted out;
  Volume& vol = out.volume;
  int d[3];
  double sp[3];
  image->GetDimensions(d);
  image->GetSpacing(sp);
  vol.dims = {d[0], d[1], d[2]};
  vol.spacing = {std::abs(sp[0]), std::abs(sp[1]), std::abs(sp[2])};
  if (Status s = validateGeometry(vol.dims, vol.spacing, vol.origin, path + ": dim/pixdim"); !s) return s;
  if (Status s = checkExpectedDims(path, vol.dims, options); !s) return s;
  const std::size_t n = std::size_t(vol.nodeCount());
  if (std::size_t(scalars->GetNumberOfTuples()) != n)
    return Status::badInput(path + ": the image holds " + std::to_string(scalars->GetNumberOfTuples()) +
                            " voxels, its dims " + std::to_string(n));

  Channel c;
  c.name = "value";
  c.kind = FieldKind::kGrid;
  c.data.resize(n);
  switch (scalars->GetDataType()) {
    vtkTemplateMacro(copyValues(static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)), n, c.data.data()));
    default:
      return Status::badInput(path + ": unsupported voxel type " + std::string(scalars->GetDataTypeAsString()));
  }
  const double slope = header->GetSclSlope(), inter = header->GetSclInter();
  const bool scaled = slope != 0.0 && std::isfinite(slope) && std::isfinite(inter) && !(slope == 1.0 && inter == 0.0);
  if (scaled)
    for (float& v : c.data) v = float(double(v) * slope + inter);
  std::uint64_t nonFinite = 0;
  for (float& v : c.data)
    if (!std::isfinite(v)) {
      v = std::numeric_limits<float>::quiet_NaN();
      ++nonFinite;
    }
  // The scanner's placement (#20 item 6): the sform when its code is set, else the qform
  // (NIfTI's order of preference, as nibabel's affine), mapping VTK data coordinates
  // (origin + index·spacing, after VTK's own slice reversal for qfac −1) to world mm. A
  // signed-permutation matrix is applied (axes reordered and flipped so the box is the
  // scanner's); an oblique one is refused; without either form the grid keeps origin 0.
  std::string form;
  vtkMatrix4x4* m = nullptr;
  if (header->GetSFormCode() > 0 && reader->GetSFormMatrix() != nullptr) {
    form = "sform";
    m = reader->GetSFormMatrix();
  } else if (header->GetQFormCode() > 0 && reader->GetQFormMatrix() != nullptr) {
    form = "qform";
    m = reader->GetQFormMatrix();
  }
  std::string orientation = "no qform or sform (both codes 0): origin 0, the file's axes as x, y, z";
  if (m != nullptr) {
    double org[3];
    image->GetOrigin(org);
    AxisFrame f;
    for (int a = 0; a < 3; ++a) {
      f.step[a] = glm::dvec3(m->GetElement(0, a), m->GetElement(1, a), m->GetElement(2, a)) * sp[a];
      f.origin[a] = m->GetElement(a, 3);
    }
    for (int a = 0; a < 3; ++a) f.origin += org[a] / (sp[a] != 0.0 ? sp[a] : 1.0) * f.step[a];
    Expected<AxisAlignment> al = alignAxes(f, vol.dims, path + ": " + form + " (" + form + "_code " +
                                                            std::to_string(form == "sform" ? header->GetSFormCode()
                                                                                           : header->GetQFormCode()) + ")");
    if (!al) return al.status();
    c.data = applyAlignment(c.data, vol.dims, *al);
    vol.dims = al->dims;
    vol.spacing = al->spacing;
    vol.origin = al->origin;
    orientation = al->describe(form) + " (world = the " + form + "'s scanner mm)";
  }
  vol.orientation = orientation;
  setFiniteRange(c);
  vol.channels.push_back(std::move(c));
  std::uint64_t masked = 0;
  if (nonFinite > 0) masked = appendMask(vol, {0});
  vol.source = path;

  Json& p = out.provenance;
  p["reader"] = "VTK vtkNIFTIImageReader (VTK " + std::string(VTK_VERSION) + ")";
  p["source_format"] = "NIfTI-1";
  const Channel& value = vol.channels[0];
  p["fields"] = Json::array({Json{{"name", "value"}, {"nifti_datatype", niftiTypeName(header->GetDataType())},
                                  {"bitpix", header->GetBitPix()}, {"missing", nonFinite},
                                  {"finite_range", {value.lo, value.hi}},
                                  {"scl_slope", slope}, {"scl_inter", inter}, {"scaling_applied", scaled}}});
  // vtkNIFTIImageReader reverses the slice order when qfac is −1: say what the nodes hold.
  const std::string order = reader->GetQFac() < 0.0 ? "NIfTI i, j, N_k − 1 − k (qfac −1: VTK reverses the slice order)"
                                                    : "NIfTI i, j, k (the file's voxel order)";
  p["axes"] = form.empty() ? "x, y, z = " + order + "; spacing |pixdim[1..3]|, origin 0"
                           : "world x, y, z of the " + form + " (scanner mm); VTK's index order " + order +
                                 ", then " + orientation;
  p["orientation"] = orientation;
  p["orientation_applied"] = form.empty() ? Json("none") : Json(form);
  p["pixdim"] = {header->GetPixDim(1), header->GetPixDim(2), header->GetPixDim(3)};
  p["xyzt_units"] = header->GetXYZTUnits();
  p["qform_code"] = header->GetQFormCode();
  p["sform_code"] = header->GetSFormCode();
  p["qfac"] = reader->GetQFac();
  p["qform_matrix_vtk"] = matrixJson(reader->GetQFormMatrix());
  p["sform_matrix_vtk"] = matrixJson(reader->GetSFormMatrix());
  p["descrip"] = std::string(header->GetDescrip() ? header->GetDescrip() : "");
  if (nonFinite > 0) p["mask"] = {{"channel", "mask"}, {"masked_nodes", masked}};
  return out;
}

}  // namespace peakcast::io
