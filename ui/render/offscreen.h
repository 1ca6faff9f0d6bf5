// Off-screen rendering of Scenes and curves to images and files: PNG, and
// vector SVG / PDF / EPS through VTK's GL2PS exporter. Needs an X display
// (Debian's VTK is GLX only): call ensureDisplay() (display.h) first; the
// free functions here do so themselves.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/curve.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint::scene {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row 0 = top, 3 bytes per pixel
  const std::uint8_t* at(int x, int y) const { return &rgb[(std::size_t(y) * width + x) * 3]; }
  std::uint8_t* at(int x, int y) { return &rgb[(std::size_t(y) * width + x) * 3]; }
  bool empty() const { return rgb.empty(); }
};

void writePng(const Image& image, const std::string& file);  // atomic; throws InputError
Image readPng(const std::string& file);                      // throws InputError
bool isVectorFile(const std::string& file);                  // .svg .pdf .eps .ps

// Several images in a grid with a caption strip under each (the figure sheet).
struct SheetOptions {
  int columns = 3;
  int gap = 8;              // pixels between tiles
  int caption_height = 28;  // 0 = no captions
  Color background{1.f, 1.f, 1.f};
};
Image tileImages(const std::vector<Image>& tiles, const std::vector<std::string>& captions,
                 const SheetOptions& options = {});

// One off-screen window reused across renders (batch jobs, tests).
class OffscreenRenderer {
 public:
  OffscreenRenderer(int width, int height);  // calls ensureDisplay()
  ~OffscreenRenderer();
  void resize(int width, int height);
  int width() const;
  int height() const;

  Image render(const Scene& scene, const Camera& camera);
  // By extension: .png raster, .svg/.pdf/.eps vector (GL2PS). Atomic.
  void renderToFile(const Scene& scene, const Camera& camera, const std::string& file);

  // Mahalanobis curves (one chart per CurveData, side by side).
  Image renderCurves(const std::vector<CurveData>& curves);
  void renderCurvesToFile(const std::vector<CurveData>& curves, const std::string& file);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot helpers.
Image renderToImage(const Scene& scene, const Camera& camera, int width, int height);
void renderToPng(const Scene& scene, const Camera& camera, int width, int height, const std::string& file);
void renderToFile(const Scene& scene, const Camera& camera, int width, int height, const std::string& file);

}  // namespace cutpoint::scene
