// Internal: vtkPolyData for each StructureKind. Geometry is generated
// explicitly (no glyph filters) so every exporter (GL2PS vector output)
// sees plain polygons, lines and vertices.
#pragma once
#include <vtkSmartPointer.h>

#include "cutpoint/scene/scene.h"

class vtkPolyData;

namespace cutpoint::scene::vtkgeom {

// Vertices, one per element, colours as point scalars ("colors").
vtkSmartPointer<vtkPolyData> points(const Structure& s);
// Axis-aligned cubes (24 points, 6 quads each, flat normals), point colours.
vtkSmartPointer<vtkPolyData> cubes(const Structure& s);
// Low-resolution spheres with normals, point colours.
vtkSmartPointer<vtkPolyData> spheres(const Structure& s);
// One polyline cell per element, colours as cell scalars.
vtkSmartPointer<vtkPolyData> lines(const Structure& s);
// One polygon cell per element, colours as cell scalars.
vtkSmartPointer<vtkPolyData> discs(const Structure& s);

}  // namespace cutpoint::scene::vtkgeom
