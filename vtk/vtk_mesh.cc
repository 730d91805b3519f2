#include "vtk/vtk_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>
#include <vtkStaticPointLocator.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::vtk {
namespace {

vtkSmartPointer<vtkPolyData> ToPolyData(const io::Mesh& mesh) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), mesh.vertices[i].x(), mesh.vertices[i].y(),
                     mesh.vertices[i].z());
  vtkNew<vtkCellArray> triangles;
  triangles->AllocateExact(static_cast<vtkIdType>(mesh.faces.size()),
                           static_cast<vtkIdType>(3 * mesh.faces.size()));
  for (const Eigen::Vector3i& f : mesh.faces) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    triangles->InsertNextCell(3, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(triangles);
  if (mesh.colors.size() == mesh.vertices.size() && !mesh.colors.empty()) {
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetName("rgb");
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples(static_cast<vtkIdType>(mesh.colors.size()));
    for (std::size_t i = 0; i < mesh.colors.size(); ++i)
      for (int c = 0; c < 3; ++c)
        rgb->SetValue(static_cast<vtkIdType>(3 * i + c), mesh.colors[i][c]);
    poly->GetPointData()->AddArray(rgb);
  }
  if (mesh.normals.size() == mesh.vertices.size() && !mesh.normals.empty()) {
    vtkNew<vtkFloatArray> normals;
    normals->SetName("normals");
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(static_cast<vtkIdType>(mesh.normals.size()));
    for (std::size_t i = 0; i < mesh.normals.size(); ++i)
      normals->SetTuple3(static_cast<vtkIdType>(i), mesh.normals[i].x(), mesh.normals[i].y(),
                         mesh.normals[i].z());
    poly->GetPointData()->SetNormals(normals);
  }
  return poly;
}

// The colours of `poly`: its "rgb" array, else 3-component active scalars.
vtkDataArray* Colours(vtkPolyData* poly) {
  vtkDataArray* a = poly->GetPointData()->GetArray("rgb");
  if (a == nullptr) a = poly->GetPointData()->GetScalars();
  return a != nullptr && a->GetNumberOfComponents() == 3 ? a : nullptr;
}

io::Mesh FromPolyData(vtkPolyData* poly) {
  io::Mesh mesh;
  const vtkIdType n = poly->GetNumberOfPoints();
  mesh.vertices.reserve(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    double p[3];
    poly->GetPoint(i, p);
    mesh.vertices.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                               static_cast<float>(p[2]));
  }
  vtkNew<vtkIdList> ids;
  vtkCellArray* polys = poly->GetPolys();
  for (polys->InitTraversal(); polys->GetNextCell(ids);) {
    for (vtkIdType k = 1; k + 1 < ids->GetNumberOfIds(); ++k)  // a fan: polygons split
      mesh.faces.emplace_back(static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(k)),
                              static_cast<int>(ids->GetId(k + 1)));
  }
  if (vtkDataArray* rgb = Colours(poly); rgb != nullptr && rgb->GetNumberOfTuples() == n) {
    // 8-bit colours as they are; floating-point ones in [0, 1] (VTK's and
    // ParaView's convention) scaled to 8 bits.
    double largest = 0;
    for (int c = 0; c < 3; ++c) largest = std::max(largest, rgb->GetRange(c)[1]);
    const bool floating = rgb->GetDataType() == VTK_FLOAT || rgb->GetDataType() == VTK_DOUBLE;
    const double scale = floating && largest <= 1.0 ? 255.0 : 1.0;
    for (vtkIdType i = 0; i < n; ++i) {
      Eigen::Matrix<std::uint8_t, 3, 1> colour;
      for (int k = 0; k < 3; ++k)
        colour[k] = static_cast<std::uint8_t>(
            std::clamp(std::lround(scale * rgb->GetComponent(i, k)), 0L, 255L));
      mesh.colors.push_back(colour);
    }
  }
  if (vtkDataArray* normals = poly->GetPointData()->GetNormals();
      normals != nullptr && normals->GetNumberOfTuples() == n) {
    for (vtkIdType i = 0; i < n; ++i) {
      double v[3];
      normals->GetTuple(i, v);
      mesh.normals.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]),
                                static_cast<float>(v[2]));
    }
  }
  return mesh;
}

double MeanEdge(const io::Mesh& mesh) {
  double sum = 0;
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int c = 0; c < 3; ++c)
      sum += (mesh.vertices[static_cast<std::size_t>(f[c])] -
              mesh.vertices[static_cast<std::size_t>(f[(c + 1) % 3])])
                 .norm();
  return mesh.faces.empty() ? 0 : sum / (3.0 * static_cast<double>(mesh.faces.size()));
}

}  // namespace

io::Mesh DecimateMesh(const io::Mesh& mesh, std::size_t max_faces, DecimationSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError("mesh: " + error);
  if (max_faces == 0) throw InputError("decimation: at least one face must stay");
  DecimationSummary s;
  s.faces_in = mesh.faces.size();
  io::Mesh out;
  if (mesh.faces.size() <= max_faces) {
    out = mesh;
  } else {
    // Geometry alone decides: with the colours in the error metric, VTK's
    // attribute quadrics are ill-conditioned at the mesh's border and pulled
    // vertices there tens of centimetres off the surface (tests/vtk). The
    // colours are then taken from the nearest vertex of the input.
    vtkSmartPointer<vtkPolyData> poly = ToPolyData(mesh);
    poly->GetPointData()->Initialize();
    const vtkSmartPointer<vtkPolyData> input = poly;
    // The reduction asked for is not always reached (topology can stop it):
    // ask again for the rest, a few times.
    for (int round = 0; round < 4 && poly->GetNumberOfPolys() > static_cast<vtkIdType>(max_faces);
         ++round) {
      vtkNew<vtkQuadricDecimation> decimate;
      decimate->SetInputData(poly);
      decimate->SetTargetReduction(1 - 0.98 * static_cast<double>(max_faces) /
                                           static_cast<double>(poly->GetNumberOfPolys()));
      decimate->AttributeErrorMetricOff();
      decimate->VolumePreservationOn();
      decimate->Update();
      poly = decimate->GetOutput();
    }
    out = FromPolyData(poly);
    if (out.faces.size() > max_faces)
      out.faces.resize(max_faces);  // never seen; a bound all the same
    if (mesh.colors.size() == mesh.vertices.size() && !mesh.colors.empty()) {
      vtkNew<vtkStaticPointLocator> nearest;
      nearest->SetDataSet(input);
      nearest->BuildLocator();
      out.colors.resize(out.vertices.size());
      for (std::size_t i = 0; i < out.vertices.size(); ++i) {
        const double p[3] = {out.vertices[i].x(), out.vertices[i].y(), out.vertices[i].z()};
        out.colors[i] = mesh.colors[static_cast<std::size_t>(nearest->FindClosestPoint(p))];
      }
    }
  }
  s.faces_out = out.faces.size();
  s.mean_edge_m = MeanEdge(out);
  s.seconds = SecondsSince(start);
  if (summary != nullptr) *summary = s;
  return out;
}

void WriteVtp(const std::string& path, const io::Mesh& mesh,
              const std::vector<PointScalar>& scalars) {
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError("mesh: " + error);
  vtkSmartPointer<vtkPolyData> poly = ToPolyData(mesh);
  for (std::size_t k = 0; k < scalars.size(); ++k) {
    const PointScalar& s = scalars[k];
    if (s.values.size() != mesh.vertices.size())
      throw InputError(path + ": point array '" + s.name + "' has " +
                       std::to_string(s.values.size()) + " values for " +
                       std::to_string(mesh.vertices.size()) + " vertices");
    vtkNew<vtkFloatArray> a;
    a->SetName(s.name.c_str());
    a->SetNumberOfTuples(static_cast<vtkIdType>(s.values.size()));
    for (std::size_t i = 0; i < s.values.size(); ++i)
      a->SetValue(static_cast<vtkIdType>(i), s.values[i]);
    if (k == 0)
      poly->GetPointData()->SetScalars(a);
    else
      poly->GetPointData()->AddArray(a);
  }
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(poly);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || !std::filesystem::exists(path))
    throw IoError(path + ": cannot write the VTK PolyData file");
}

io::Mesh ReadVtp(const std::string& path, std::vector<PointScalar>* scalars) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  vtkNew<vtkXMLPolyDataReader> reader;
  if (reader->CanReadFile(path.c_str()) == 0)
    throw InputError(path + ": not a VTK XML PolyData file (.vtp)");
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkNew<vtkTriangleFilter> triangles;  // strips and polygons to triangles
  triangles->SetInputConnection(reader->GetOutputPort());
  triangles->Update();
  vtkPolyData* poly = triangles->GetOutput();
  if (poly == nullptr || poly->GetNumberOfPoints() == 0)
    throw InputError(path + ": the PolyData has no points");
  io::Mesh mesh = FromPolyData(poly);
  if (scalars != nullptr) {
    scalars->clear();
    vtkPointData* data = poly->GetPointData();
    for (int k = 0; k < data->GetNumberOfArrays(); ++k) {
      vtkDataArray* a = data->GetArray(k);
      if (a == nullptr || a->GetNumberOfComponents() != 1 || a->GetName() == nullptr) continue;
      PointScalar s{a->GetName(), {}};
      for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
        s.values.push_back(static_cast<float>(a->GetTuple1(i)));
      scalars->push_back(std::move(s));
    }
  }
  return mesh;
}

}  // namespace flue::vtk
