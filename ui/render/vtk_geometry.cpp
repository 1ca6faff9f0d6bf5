#include "cutpoint/render/vtk_geometry.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>

#include "cutpoint/scene/shapes.h"

namespace cutpoint::scene::vtkgeom {

namespace {
constexpr int kSphereTheta = 12, kSpherePhi = 8;  // glyph resolution: enough at figure sizes

std::uint8_t byte(float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f)); }

vtkSmartPointer<vtkUnsignedCharArray> colorArray(vtkIdType tuples) {
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetName("colors");
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(tuples);
  return colors;
}

void setColor(vtkUnsignedCharArray* a, vtkIdType i, const Color& c) {
  const unsigned char rgb[3] = {byte(c.r), byte(c.g), byte(c.b)};
  a->SetTypedTuple(i, rgb);
}

// Copies of a template mesh (unit size, centred at 0) scaled and moved to each element.
vtkSmartPointer<vtkPolyData> instances(const Structure& s, vtkPolyData* unit) {
  const vtkIdType n = s.elementCount();
  const vtkIdType np = unit->GetNumberOfPoints();
  vtkDataArray* unit_normals = unit->GetPointData()->GetNormals();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(n * np);
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(n * np);
  auto colors = colorArray(n * np);
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  vtkCellArray* unit_polys = unit->GetPolys();
  for (vtkIdType e = 0; e < n; ++e) {
    const Eigen::Vector3f& c = s.positions[e];
    const double k = s.sizeOf(static_cast<int>(e));
    const Color col = s.colorOf(static_cast<int>(e));
    for (vtkIdType p = 0; p < np; ++p) {
      double q[3];
      unit->GetPoint(p, q);
      pts->SetPoint(e * np + p, c.x() + q[0] * k, c.y() + q[1] * k, c.z() + q[2] * k);
      if (unit_normals) normals->SetTuple(e * np + p, unit_normals->GetTuple3(p));
      setColor(colors, e * np + p, col);
    }
    vtkIdType count;
    const vtkIdType* ids;
    std::vector<vtkIdType> shifted;
    for (unit_polys->InitTraversal(); unit_polys->GetNextCell(count, ids);) {
      shifted.assign(ids, ids + count);
      for (auto& id : shifted) id += e * np;
      polys->InsertNextCell(count, shifted.data());
    }
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(pts);
  out->SetPolys(polys);
  if (unit_normals) out->GetPointData()->SetNormals(normals);
  out->GetPointData()->SetScalars(colors);
  return out;
}

vtkSmartPointer<vtkPolyData> unitCube() {
  // 4 points per face so each face has its own (flat) normal.
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  normals->SetName("Normals");
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (const shapes::CubeFace& face : shapes::cubeFaces()) {
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3f c = shapes::cubeCorner(face.corners[k]);
      ids[k] = pts->InsertNextPoint(c.x(), c.y(), c.z());
      normals->InsertNextTuple3(face.normal.x(), face.normal.y(), face.normal.z());
    }
    polys->InsertNextCell(4, ids);
  }
  auto cube = vtkSmartPointer<vtkPolyData>::New();
  cube->SetPoints(pts);
  cube->SetPolys(polys);
  cube->GetPointData()->SetNormals(normals);
  return cube;
}
}  // namespace

vtkSmartPointer<vtkPolyData> points(const Structure& s) {
  const vtkIdType n = s.elementCount();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(n);
  auto colors = colorArray(n);
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->AllocateExact(n, n);
  for (vtkIdType i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = s.positions[i];
    pts->SetPoint(i, p.x(), p.y(), p.z());
    setColor(colors, i, s.colorOf(static_cast<int>(i)));
    verts->InsertNextCell(1, &i);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(pts);
  out->SetVerts(verts);
  out->GetPointData()->SetScalars(colors);
  return out;
}

vtkSmartPointer<vtkPolyData> cubes(const Structure& s) {
  auto unit = unitCube();
  return instances(s, unit);
}

vtkSmartPointer<vtkPolyData> spheres(const Structure& s) {
  auto source = vtkSmartPointer<vtkSphereSource>::New();
  source->SetRadius(0.5);  // unit diameter: size = diameter
  source->SetThetaResolution(kSphereTheta);
  source->SetPhiResolution(kSpherePhi);
  source->Update();
  return instances(s, source->GetOutput());
}

vtkSmartPointer<vtkPolyData> lines(const Structure& s) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToFloat();
  for (const auto& p : s.positions) pts->InsertNextPoint(p.x(), p.y(), p.z());
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  auto colors = colorArray(0);
  std::vector<vtkIdType> ids;
  for (int e = 0; e < s.elementCount(); ++e) {
    ids.assign(s.polylines[e].begin(), s.polylines[e].end());
    cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    const Color c = s.colorOf(e);
    colors->InsertNextTuple3(byte(c.r), byte(c.g), byte(c.b));
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(pts);
  out->SetLines(cells);
  out->GetCellData()->SetScalars(colors);
  return out;
}

vtkSmartPointer<vtkPolyData> discs(const Structure& s) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  auto colors = colorArray(0);
  std::vector<vtkIdType> ids;
  for (int e = 0; e < s.elementCount() && e < static_cast<int>(s.normals.size()); ++e) {
    const auto vertices = shapes::discVertices(s.positions[e], s.normals[e], s.sizeOf(e), s.disc_sides);
    if (vertices.empty()) continue;
    const Eigen::Vector3f n = s.normals[e].normalized();
    ids.clear();
    for (const auto& p : vertices) {
      ids.push_back(pts->InsertNextPoint(p.x(), p.y(), p.z()));
      normals->InsertNextTuple3(n.x(), n.y(), n.z());
    }
    cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    const Color col = s.colorOf(e);
    colors->InsertNextTuple3(byte(col.r), byte(col.g), byte(col.b));
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(pts);
  out->SetPolys(cells);
  out->GetPointData()->SetNormals(normals);
  out->GetCellData()->SetScalars(colors);
  return out;
}

}  // namespace cutpoint::scene::vtkgeom
