#include "vtk_geometry.h"

#include <Eigen/Geometry>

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
  static const int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                   {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  static const float kNormals[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0},
                                       {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  normals->SetName("Normals");
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  const auto corner = [](int c) {
    return Eigen::Vector3d((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5, (c & 4) ? 0.5 : -0.5);
  };
  for (int f = 0; f < 6; ++f) {
    // Counter-clockwise seen from outside: VTK's two-sided lighting flips
    // the normal of faces it sees from behind, which would turn them black.
    int order[4] = {kFaces[f][0], kFaces[f][1], kFaces[f][2], kFaces[f][3]};
    const Eigen::Vector3d n(kNormals[f][0], kNormals[f][1], kNormals[f][2]);
    if ((corner(order[1]) - corner(order[0])).cross(corner(order[2]) - corner(order[0])).dot(n) < 0)
      std::swap(order[1], order[3]);
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) {
      ids[k] = pts->InsertNextPoint(corner(order[k]).data());
      normals->InsertNextTuple(kNormals[f]);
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
  const int sides = std::max(3, s.disc_sides);
  constexpr double kPi = 3.14159265358979323846;
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  auto colors = colorArray(0);
  std::vector<vtkIdType> ids(sides);
  for (int e = 0; e < s.elementCount() && e < static_cast<int>(s.normals.size()); ++e) {
    Eigen::Vector3d n = s.normals[e].cast<double>();
    if (n.norm() < 1e-9) continue;
    n.normalize();
    // In-plane basis: u along the view's x as far as possible, so squares
    // (4 sides) read as squares from the sensor.
    Eigen::Vector3d ref = std::abs(n.x()) < 0.9 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, 1, 0);
    const Eigen::Vector3d u = (ref - n * n.dot(ref)).normalized(), v = n.cross(u);
    const Eigen::Vector3d c = s.positions[e].cast<double>();
    const double r = s.sizeOf(e) / std::cos(kPi / sides * (sides == 4 ? 1 : 0));
    for (int k = 0; k < sides; ++k) {
      const double a = 2 * kPi * k / sides + kPi / sides;
      const Eigen::Vector3d p = c + (u * std::cos(a) + v * std::sin(a)) * r;
      ids[k] = pts->InsertNextPoint(p.data());
      normals->InsertNextTuple3(n.x(), n.y(), n.z());
    }
    cells->InsertNextCell(sides, ids.data());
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
