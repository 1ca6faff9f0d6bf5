#include "cutpoint/render/offscreen.h"

#include <vtkGL2PSExporter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/render/curve_chart.h"
#include "cutpoint/render/display.h"
#include "cutpoint/render/vtk_scene.h"
#include "cutpoint/scene/svg_export.h"

namespace cutpoint::scene {

namespace {
constexpr int kMaxImageSide = 16384;

void checkSize(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
    throw InputError("--size", std::to_string(width) + "x" + std::to_string(height) +
                                   " is not a valid image size (1.." + std::to_string(kMaxImageSide) + ")");
}

std::string lowerExtension(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

void checkRasterName(const std::string& file) {
  if (lowerExtension(file) != ".png")
    throw InputError(file, "unknown image format '" + lowerExtension(file) + "' (use .png, .svg, .pdf or .eps)");
}

Image grabWindow(vtkRenderWindow* window) {
  const int* size = window->GetSize();
  Image image;
  image.width = size[0];
  image.height = size[1];
  auto data = vtkSmartPointer<vtkUnsignedCharArray>::New();
  window->GetPixelData(0, 0, size[0] - 1, size[1] - 1, 0, data, 0);
  image.rgb.resize(std::size_t(size[0]) * size[1] * 3);
  const std::size_t row = std::size_t(size[0]) * 3;
  for (int y = 0; y < size[1]; ++y)  // GL rows are bottom-up
    std::copy_n(data->GetPointer(std::size_t(size[1] - 1 - y) * row), row, image.rgb.data() + y * row);
  return image;
}

// GL2PS stamps SVG and PostScript with the time of writing; without it the
// same figure is the same bytes, so a rerun of docs/make_figures.sh changes
// only the figures whose content changed. (PDF keeps its stamp: its byte
// offsets would move.)
static std::string withoutCreationDate(const std::string& contents, const std::string& ext) {
  const std::string key = ext == ".svg" ? "CreationDate: " : ext == ".pdf" ? "" : "%%CreationDate: ";
  if (key.empty()) return contents;
  const std::size_t at = contents.find(key);
  if (at == std::string::npos || (at > 0 && contents[at - 1] != '\n')) return contents;
  const std::size_t end = contents.find('\n', at);
  return contents.substr(0, at) + (end == std::string::npos ? "" : contents.substr(end + 1));
}

// GL2PS writes `prefix.ext` itself; it goes to a private temp folder and is
// then moved into place atomically, so a failed export leaves no file.
void exportVector(vtkRenderWindow* window, const std::string& file) {
  const std::string ext = lowerExtension(file);
  auto exporter = vtkSmartPointer<vtkGL2PSExporter>::New();
  exporter->SetRenderWindow(window);
  if (ext == ".svg")
    exporter->SetFileFormatToSVG();
  else if (ext == ".pdf")
    exporter->SetFileFormatToPDF();
  else if (ext == ".eps")
    exporter->SetFileFormatToEPS();
  else if (ext == ".ps")
    exporter->SetFileFormatToPS();
  else
    throw InputError(file, "unknown vector format '" + ext + "' (use .svg, .pdf, .eps or .png)");
  exporter->CompressOff();
  exporter->DrawBackgroundOn();
  exporter->SetSortToBSP();
  exporter->Write3DPropsAsRasterImageOff();
  std::error_code ec;
  std::mt19937 rng(std::random_device{}());
  const auto dir = std::filesystem::temp_directory_path() / ("cutpoint_gl2ps_" + std::to_string(rng()));
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(file, "cannot create a temporary folder: " + ec.message());
  const std::string prefix = (dir / "figure").string();
  exporter->SetFilePrefix(prefix.c_str());
  exporter->Write();
  const std::string written = prefix + ext;
  std::string contents;
  try {
    contents = readFileText(written);
  } catch (const InputError&) {
    std::filesystem::remove_all(dir, ec);
    throw InputError(file, "the vector exporter (GL2PS) wrote nothing");
  }
  std::filesystem::remove_all(dir, ec);
  if (contents.empty()) throw InputError(file, "the vector exporter (GL2PS) wrote an empty file");
  writeFileAtomic(file, withoutCreationDate(contents, ext));
}

struct OffscreenRenderer::Impl {
  vtkSmartPointer<vtkRenderWindow> window;
  vtkSmartPointer<vtkRenderer> renderer;
  VtkScene view;
  int width = 0, height = 0;
};

OffscreenRenderer::OffscreenRenderer(int width, int height) : impl_(std::make_unique<Impl>()) {
  checkSize(width, height);
  ensureDisplay();
  impl_->window = vtkSmartPointer<vtkRenderWindow>::New();
  impl_->window->SetOffScreenRendering(1);
  impl_->window->SetMultiSamples(0);  // identical pixels run to run, and faster on llvmpipe
  impl_->renderer = vtkSmartPointer<vtkRenderer>::New();
  impl_->window->AddRenderer(impl_->renderer);
  impl_->view.attach(impl_->renderer);
  resize(width, height);
}

OffscreenRenderer::~OffscreenRenderer() {
  impl_->view.detach();
  if (impl_->window) impl_->window->Finalize();
}

void OffscreenRenderer::resize(int width, int height) {
  checkSize(width, height);
  impl_->width = width;
  impl_->height = height;
  impl_->window->SetSize(width, height);
}
int OffscreenRenderer::width() const { return impl_->width; }
int OffscreenRenderer::height() const { return impl_->height; }

Image OffscreenRenderer::render(const Scene& scene, const Camera& camera) {
  impl_->view.setScene(scene);
  impl_->view.setCamera(camera);
  impl_->window->Render();
  return grabWindow(impl_->window);
}

void OffscreenRenderer::renderToFile(const Scene& scene, const Camera& camera, const std::string& file) {
  if (lowerExtension(file) == ".svg") {  // our own writer: GL2PS would drop the 3D geometry
    writeFileAtomic(file, sceneToSvg(scene, camera, impl_->width, impl_->height));
    return;
  }
  if (isVectorFile(file)) {
    impl_->view.setScene(scene);
    impl_->view.setCamera(camera);
    impl_->window->Render();
    exportVector(impl_->window, file);
    return;
  }
  checkRasterName(file);
  writePng(render(scene, camera), file);
}

Image OffscreenRenderer::renderCurves(const std::vector<CurveData>& curves) {
  return renderCurveImage(curves, impl_->width, impl_->height);
}

void OffscreenRenderer::renderCurvesToFile(const std::vector<CurveData>& curves, const std::string& file) {
  renderCurveFile(curves, impl_->width, impl_->height, file);
}

Image renderToImage(const Scene& scene, const Camera& camera, int width, int height) {
  OffscreenRenderer r(width, height);
  return r.render(scene, camera);
}

void renderToPng(const Scene& scene, const Camera& camera, int width, int height, const std::string& file) {
  writePng(renderToImage(scene, camera, width, height), file);
}

void renderToFile(const Scene& scene, const Camera& camera, int width, int height, const std::string& file) {
  OffscreenRenderer r(width, height);
  r.renderToFile(scene, camera, file);
}

}  // namespace cutpoint::scene
