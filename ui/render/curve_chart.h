// Internal: the Mahalanobis curves as VTK charts (vtkChartXY in a
// vtkContextView), off-screen, one chart per CurveData side by side.
#pragma once
#include <string>
#include <vector>

#include "cutpoint/render/offscreen.h"
#include "cutpoint/scene/curve.h"

class vtkRenderWindow;

namespace cutpoint::scene {

Image renderCurveImage(const std::vector<CurveData>& curves, int width, int height);
// .png raster or .svg/.pdf/.eps vector; atomic.
void renderCurveFile(const std::vector<CurveData>& curves, int width, int height, const std::string& file);

// Shared with offscreen.cpp.
Image grabWindow(vtkRenderWindow* window);
void exportVector(vtkRenderWindow* window, const std::string& file);
// Throws InputError unless `file` ends in .png.
void checkRasterName(const std::string& file);

}  // namespace cutpoint::scene
