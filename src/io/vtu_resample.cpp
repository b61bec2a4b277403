// VTK XML unstructured grid (.vtu) → peakcast volume (convert.h): read with
// vtkXMLUnstructuredGridReader, resampled onto a regular grid over the mesh's bounds with
// vtkResampleToImage (which probes the cells: trilinear / the cell's own interpolation).
// VTK's bounds are its own (UseInputBounds: the mesh's bounding box shrunk by a relative 1e-6
// so the faces probe inside), and recorded.
//
// Nodes no cell contains (vtkValidPointMask = 0: outside the mesh, or inside a hole such as a
// wall that is not meshed) get NaN in every value channel, and the mask channel "mask" keeps
// the validity (1 inside, 0 outside). The optional "vorticity" channel is |∇ × u| of the
// resampled velocity, by central differences over valid neighbours (one-sided where only one
// neighbour along an axis is valid, that axis' derivative 0 where neither is), in velocity
// units per world unit; NaN where the node itself is invalid.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkResampleToImage.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVersionMacros.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "io/convert.h"
#include "io/vtk_capture.h"

namespace peakcast::io {

namespace {

constexpr int kDefaultLongestSide = 64;  // nodes along the longest side when no dims are given

std::string arrayList(vtkPointData* pd) {
  std::string s;
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
    vtkDataArray* a = pd->GetArray(i);
    if (a == nullptr || a->GetName() == nullptr) continue;
    s += (s.empty() ? "" : ", ") + std::string(a->GetName()) + " (" + std::to_string(a->GetNumberOfComponents()) + ")";
  }
  return s.empty() ? std::string("(none)") : s;
}

/// ∂/∂axis of component `c` of `u` at node (i, j, k) over valid neighbours (header comment).
double derivative(const std::vector<float>& u, const std::vector<unsigned char>& valid, const glm::ivec3& n,
                  const glm::dvec3& h, int i, int j, int k, int axis, int c) {
  const glm::ivec3 p(i, j, k);
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? n.x : std::int64_t(n.x) * n.y;
  const std::int64_t at = i + std::int64_t(n.x) * (j + std::int64_t(n.y) * k);
  const bool lo = p[axis] > 0 && valid[std::size_t(at - stride)];
  const bool hi = p[axis] < n[axis] - 1 && valid[std::size_t(at + stride)];
  auto value = [&](std::int64_t node) { return double(u[std::size_t(3 * node + c)]); };
  if (lo && hi) return (value(at + stride) - value(at - stride)) / (2.0 * h[axis]);
  if (hi) return (value(at + stride) - value(at)) / h[axis];
  if (lo) return (value(at) - value(at - stride)) / h[axis];
  return 0.0;
}

}  // namespace

Expected<Converted> convertVtu(const std::string& path, const ConvertOptions& options) {
  vtkcapture::ScopedCapture capture;
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  if (!reader->CanReadFile(path.c_str()))
    return Status::badInput(path + ": not a VTK XML unstructured grid (.vtu) file");
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (capture.failed() || grid == nullptr) {
    const std::string said = capture.said();
    return Status::badInput(path + ": cannot read the unstructured grid" + (said.empty() ? std::string() : ": " + said));
  }
  if (grid->GetNumberOfPoints() == 0 || grid->GetNumberOfCells() == 0)
    return Status::badInput(path + ": the grid has " + std::to_string(grid->GetNumberOfPoints()) + " points and " +
                            std::to_string(grid->GetNumberOfCells()) + " cells; nothing to resample");
  vtkPointData* pd = grid->GetPointData();

  std::vector<std::string> fields = options.fields;
  if (fields.empty())
    for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
      if (vtkDataArray* a = pd->GetArray(i); a && a->GetName() && a->GetNumberOfComponents() == 1) fields.push_back(a->GetName());
  if (fields.empty() && options.vorticityOf.empty())
    return Status::badInput(path + ": no scalar point array to convert; point arrays: " + arrayList(pd));
  for (const std::string& f : fields) {
    vtkDataArray* a = pd->GetArray(f.c_str());
    if (a == nullptr)
      return Status::badInput(path + ": point array '" + f + "' not found; point arrays: " + arrayList(pd));
    if (a->GetNumberOfComponents() != 1)
      return Status::badInput(path + ": point array '" + f + "' has " + std::to_string(a->GetNumberOfComponents()) +
                              " components; a channel is one (use a scalar array, or --vorticity-of for a velocity)");
    if (f == "mask" || f == "vorticity")
      return Status::badInput(path + ": point array '" + f + "': the name is taken by a derived channel");
  }
  if (!options.vorticityOf.empty()) {
    vtkDataArray* a = pd->GetArray(options.vorticityOf.c_str());
    if (a == nullptr)
      return Status::badInput(path + ": point array '" + options.vorticityOf + "' (--vorticity-of) not found; point arrays: " +
                              arrayList(pd));
    if (a->GetNumberOfComponents() != 3)
      return Status::badInput(path + ": point array '" + options.vorticityOf + "' (--vorticity-of) has " +
                              std::to_string(a->GetNumberOfComponents()) + " components, a velocity needs 3");
  }

  double b[6];
  grid->GetBounds(b);
  glm::ivec3 dims;
  if (options.resampleDims) {
    dims = *options.resampleDims;
  } else {
    const double longest = std::max({b[1] - b[0], b[3] - b[2], b[5] - b[4]});
    const double h = longest / (kDefaultLongestSide - 1);
    for (int m = 0; m < 3; ++m) dims[m] = h > 0 ? std::max(2, int(std::lround((b[2 * m + 1] - b[2 * m]) / h)) + 1) : 2;
  }
  for (int m = 0; m < 3; ++m) {
    if (dims[m] < 2 || dims[m] > 4096)
      return Status::badInput(path + ": resample dims[" + std::to_string(m) + "] = " + std::to_string(dims[m]) +
                              ": must lie in [2, 4096]");
    if (!(b[2 * m + 1] > b[2 * m]))
      return Status::badInput(path + ": the mesh is flat along axis " + std::to_string(m) + "; a volume needs three extents");
  }
  if (Status s = checkExpectedDims(path, dims, options); !s) return s;

  vtkNew<vtkResampleToImage> resample;
  resample->SetInputDataObject(grid);
  resample->SetUseInputBounds(true);
  resample->SetSamplingDimensions(dims.x, dims.y, dims.z);
  resample->Update();
  vtkImageData* image = resample->GetOutput();
  if (capture.failed() || image == nullptr) {
    const std::string said = capture.said();
    return Status::badInput(path + ": resampling failed" + (said.empty() ? std::string() : ": " + said));
  }
  vtkPointData* ipd = image->GetPointData();
  vtkDataArray* validArray = ipd->GetArray(resample->GetMaskArrayName());
  Converted out;
  Volume& vol = out.volume;
  vol.dims = dims;
  double sp[3], o[3];
  image->GetSpacing(sp);
  image->GetOrigin(o);
  vol.spacing = {sp[0], sp[1], sp[2]};
  vol.origin = {o[0], o[1], o[2]};
  if (Status s = validateGeometry(vol.dims, vol.spacing, vol.origin, path + ": resampled grid"); !s) return s;
  const std::size_t n = std::size_t(vol.nodeCount());
  if (validArray == nullptr || std::size_t(validArray->GetNumberOfTuples()) != n)
    return Status::failure(path + ": vtkResampleToImage returned no valid-point mask");
  std::vector<unsigned char> valid(n);
  std::uint64_t validCount = 0;
  for (std::size_t i = 0; i < n; ++i) {
    valid[i] = validArray->GetComponent(vtkIdType(i), 0) != 0.0;
    validCount += valid[i];
  }

  Json fieldInfo = Json::array();
  for (const std::string& f : fields) {
    vtkDataArray* src = pd->GetArray(f.c_str());
    vtkDataArray* a = ipd->GetArray(f.c_str());
    if (a == nullptr || std::size_t(a->GetNumberOfTuples()) != n)
      return Status::failure(path + ": point array '" + f + "' is missing from the resampled image");
    Channel c;
    c.name = f;
    c.kind = FieldKind::kGrid;
    c.data.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      c.data[i] = valid[i] ? float(a->GetComponent(vtkIdType(i), 0)) : std::numeric_limits<float>::quiet_NaN();
    setFiniteRange(c);
    double r[2];
    src->GetRange(r, 0);
    fieldInfo.push_back({{"name", f}, {"source_array", f}, {"source_type", src->GetDataTypeAsString()},
                         {"source_range", {r[0], r[1]}}, {"finite_range", {c.lo, c.hi}}});
    vol.channels.push_back(std::move(c));
  }
  if (!options.vorticityOf.empty()) {
    vtkDataArray* a = ipd->GetArray(options.vorticityOf.c_str());
    if (a == nullptr || std::size_t(a->GetNumberOfTuples()) != n || a->GetNumberOfComponents() != 3)
      return Status::failure(path + ": point array '" + options.vorticityOf + "' is missing from the resampled image");
    std::vector<float> u(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) u[3 * i + c] = float(a->GetComponent(vtkIdType(i), c));
    Channel w;
    w.name = "vorticity";
    w.kind = FieldKind::kGrid;
    w.data.resize(n);
    for (int k = 0; k < dims.z; ++k)
      for (int j = 0; j < dims.y; ++j)
        for (int i = 0; i < dims.x; ++i) {
          const std::size_t at = std::size_t(i) + std::size_t(dims.x) * (std::size_t(j) + std::size_t(dims.y) * std::size_t(k));
          if (!valid[at]) {
            w.data[at] = std::numeric_limits<float>::quiet_NaN();
            continue;
          }
          auto d = [&](int axis, int comp) { return derivative(u, valid, dims, vol.spacing, i, j, k, axis, comp); };
          const double wx = d(1, 2) - d(2, 1), wy = d(2, 0) - d(0, 2), wz = d(0, 1) - d(1, 0);
          w.data[at] = float(std::sqrt(wx * wx + wy * wy + wz * wz));
        }
    setFiniteRange(w);
    fieldInfo.push_back({{"name", "vorticity"}, {"derived_from", options.vorticityOf},
                         {"definition", "|curl u| of the resampled velocity; central differences over valid neighbours, "
                                        "one-sided where one is valid, 0 along an axis where none is; per world unit"},
                         {"finite_range", {w.lo, w.hi}}});
    vol.channels.push_back(std::move(w));
  }
  Channel mask;
  mask.name = "mask";
  mask.kind = FieldKind::kGrid;
  mask.data.resize(n);
  for (std::size_t i = 0; i < n; ++i) mask.data[i] = valid[i] ? 1.0f : 0.0f;
  setFiniteRange(mask);
  vol.channels.push_back(std::move(mask));
  vol.source = path;

  Json& p = out.provenance;
  p["reader"] = "VTK vtkXMLUnstructuredGridReader + vtkResampleToImage (VTK " + std::string(VTK_VERSION) + ")";
  p["source_format"] = "VTK XML UnstructuredGrid";
  p["source_points"] = grid->GetNumberOfPoints();
  p["source_cells"] = grid->GetNumberOfCells();
  p["source_bounds"] = {b[0], b[1], b[2], b[3], b[4], b[5]};
  p["fields"] = fieldInfo;
  p["resampling"] = {{"filter", "vtkResampleToImage, UseInputBounds on"},
                     {"dims", {dims.x, dims.y, dims.z}},
                     {"origin", {o[0], o[1], o[2]}},
                     {"spacing", {sp[0], sp[1], sp[2]}}};
  p["axes"] = "x, y, z = the mesh's own coordinates (world units)";
  p["mask"] = {{"channel", "mask"}, {"meaning", "vtkValidPointMask: 1 where a cell contains the node, 0 outside the mesh (or in an unmeshed hole)"},
               {"valid_nodes", validCount}, {"masked_nodes", std::uint64_t(n) - validCount},
               {"value_channels_there", "NaN (peakcast replaces NaN by the channel's lo at load, docs/algorithms.md §1.2)"}};
  return out;
}

}  // namespace peakcast::io
