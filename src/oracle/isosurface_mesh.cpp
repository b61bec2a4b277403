#include "oracle/isosurface_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <glm/geometric.hpp>
#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkDataArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMarchingCubes.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

namespace peakcast::oracle {

std::vector<float> nodeValues(const Volume& volume, const Channel& channel) {
  if (channel.kind == FieldKind::kGrid) return linearValues(volume, channel);
  return sampleToGrid(volume, channel).data;  // linear order
}

namespace {

// Runs one VTK contour filter (both share this interface) and returns its output.
template <class Filter>
vtkSmartPointer<vtkPolyData> contour(vtkImageData* image, double value, bool withNormals) {
  vtkNew<Filter> filter;
  filter->SetInputData(image);
  filter->SetNumberOfContours(1);
  filter->SetValue(0, value);
  filter->SetComputeNormals(withNormals);
  filter->SetComputeGradients(false);
  filter->SetComputeScalars(false);
  filter->Update();
  vtkSmartPointer<vtkPolyData> out = filter->GetOutput();
  return out;
}

}  // namespace

Expected<IsoMesh> extractIsosurface(const Volume& volume, int channelIndex, double value, IsoExtractor extractor,
                                    bool withNormals, const std::string& where) {
  if (channelIndex < 0 || channelIndex >= int(volume.channels.size()))
    return Status::badInput(where + ": no such channel (index " + std::to_string(channelIndex) + ")");
  const Channel& ch = volume.channels[std::size_t(channelIndex)];
  std::vector<float> values = nodeValues(volume, ch);
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  const double lo = values.empty() ? 0.0 : double(*mn), hi = values.empty() ? 0.0 : double(*mx);
  auto emptyMessage = [&] {
    std::ostringstream s;
    s.precision(9);
    s << where << ": the isosurface of channel '" << ch.name << "' at " << value << " is empty (its node values"
      << (ch.kind == FieldKind::kGrid ? "" : ", sampled from the analytic field,") << " span [" << lo << ", " << hi
      << "])";
    return s.str();
  };
  // A surface needs nodes on both sides (or on it, with one on a side); outside the node range
  // there is nothing to extract.
  if (!(value >= lo && value <= hi) || lo == hi) return Status::badInput(emptyMessage());

  vtkNew<vtkImageData> image;
  image->SetDimensions(volume.dims.x, volume.dims.y, volume.dims.z);
  image->SetOrigin(volume.origin.x, volume.origin.y, volume.origin.z);
  image->SetSpacing(volume.spacing.x, volume.spacing.y, volume.spacing.z);
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName(ch.name.c_str());
  scalars->SetNumberOfComponents(1);
  scalars->SetArray(values.data(), vtkIdType(values.size()), 1);  // 1: VTK does not own the memory
  image->GetPointData()->SetScalars(scalars);

  vtkSmartPointer<vtkPolyData> poly = extractor == IsoExtractor::kFlyingEdges
                                          ? contour<vtkFlyingEdges3D>(image, value, withNormals)
                                          : contour<vtkMarchingCubes>(image, value, withNormals);
  IsoMesh mesh;
  vtkPoints* pts = poly ? poly->GetPoints() : nullptr;
  vtkCellArray* polys = poly ? poly->GetPolys() : nullptr;
  if (!pts || !polys || polys->GetNumberOfCells() == 0) {
    if (value > lo && value < hi)
      return Status::failure(where + ": VTK returned no triangles for a value strictly inside the node range");
    return Status::badInput(emptyMessage());
  }
  const vtkIdType np = pts->GetNumberOfPoints();
  if (np > vtkIdType(std::numeric_limits<std::uint32_t>::max()))
    return Status::failure(where + ": the mesh has more than 2^32 vertices");
  mesh.points.resize(std::size_t(np));
  for (vtkIdType i = 0; i < np; ++i) {
    double p[3];
    pts->GetPoint(i, p);
    mesh.points[std::size_t(i)] = glm::dvec3(p[0], p[1], p[2]);
  }
  if (withNormals) {
    vtkDataArray* n = poly->GetPointData()->GetNormals();
    if (!n || n->GetNumberOfTuples() != np) return Status::failure(where + ": VTK computed no vertex normals");
    mesh.normals.resize(std::size_t(np));
    for (vtkIdType i = 0; i < np; ++i) {
      double v[3];
      n->GetTuple(i, v);
      glm::dvec3 g(v[0], v[1], v[2]);
      const double len = glm::length(g);
      mesh.normals[std::size_t(i)] = len > 0.0 ? g / len : glm::dvec3(0.0);
    }
  }
  mesh.triangles.reserve(std::size_t(polys->GetNumberOfCells()) * 3);
  auto it = vtk::TakeSmartPointer(polys->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    it->GetCurrentCell(n, ids);
    if (n != 3) return Status::failure(where + ": VTK returned a polygon with " + std::to_string(n) + " vertices");
    for (int k = 0; k < 3; ++k) mesh.triangles.push_back(std::uint32_t(ids[k]));
  }
  return mesh;
}

}  // namespace peakcast::oracle
