// The studio application object: one GLFW window with Dear ImGui panels and
// the VTK view of the core's Trace. It runs interactively (run()), or is
// driven frame by frame by a script or a test (frame(), runScript()), which
// feed synthetic input to the very same widgets.
#pragma once
#include <Eigen/Core>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/curve.h"
#include "cutpoint/scene/dag_layout.h"
#include "cutpoint/scene/scene.h"
#include "cutpoint/scene/stage.h"
#include "cutpoint/studio/detection_runner.h"
#include "cutpoint/studio/frame_timer.h"
#include "cutpoint/studio/gl_window.h"
#include "cutpoint/studio/image.h"
#include "cutpoint/studio/image_view.h"
#include "cutpoint/studio/label_session.h"
#include "cutpoint/studio/label_tools.h"
#include "cutpoint/studio/preferences.h"
#include "cutpoint/studio/refit.h"
#include "cutpoint/studio/scene_view.h"
#include "cutpoint/studio/script.h"
#include "cutpoint/studio/target_list.h"

struct ImDrawList;

namespace cutpoint::studio {

struct StudioOptions {
  std::string input;                  // capture or folder to open at start
  std::string config_file;            // DetectorConfig JSON
  std::optional<Eigen::Vector3f> up;  // --up: wins over manifests and the config
  std::string stage;                  // initial stage name; empty = the saved one
  std::string camera;                 // camera preset once the first trace shows ("target 0")
  int width = 0, height = 0;          // window size; 0 = the saved one
  bool persist = true;                // read and write preferences and imgui.ini
  bool visible = true;
  bool vsync = true;
};

enum class CaptureStatus { NotRun, Running, Done, Error };
struct DatasetEntry {
  std::string file;
  CaptureStatus status = CaptureStatus::NotRun;
  int targets = 0, accepted = 0;
  std::string error;
  int labelled_targets = -1;  // in its .labels.json; -1: no labels file
};

// A rectangle in window pixels (top-left origin).
struct Rect {
  float x = 0, y = 0, w = 0, h = 0;
  bool contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
};

// The DetectorConfig keys the Parameters panel edits, in its order.
std::vector<std::string> parameterKeys();

class StudioApp {
 public:
  explicit StudioApp(StudioOptions options);
  ~StudioApp();
  StudioApp(const StudioApp&) = delete;
  StudioApp& operator=(const StudioApp&) = delete;

  // Opens the window (throws std::runtime_error with one line) and the input.
  void init();

  // --- Documents
  void open(const std::string& path);  // capture or folder (dataset)
  // Shows a ready trace (tests, fixtures); `name` labels it.
  void showTrace(std::shared_ptr<const Trace> trace, const std::string& name);
  // Blocks until the running detection's result is shown (drawing frames).
  // Returns false if it failed (lastError() says why) or nothing was running.
  bool waitForDetection();
  void rerun();
  void nextCapture(int delta);  // within the dataset
  const Trace* trace() const { return trace_.get(); }
  const std::string& currentCapture() const { return capture_; }
  const std::vector<DatasetEntry>& dataset() const { return dataset_.entries; }
  const std::string& status() const { return status_.text; }
  const std::string& lastError() const { return status_.error; }
  bool detectionBusy() const { return runner_.busy(); }

  // --- Stage and selection
  scene::Stage stage() const { return stage_; }
  void setStage(scene::Stage stage);
  void stepStage(int delta);
  const scene::PickId& selection() const { return selection_; }
  void select(const scene::PickId& id);
  void selectTarget(int target);  // selects its cut (or fruit top) and frames it
  const std::optional<scene::PickId>& hovered() const { return hovered_; }

  // --- Parameters
  const DetectorConfig& config() const { return config_; }
  void setConfig(const DetectorConfig& config);  // re-runs detection
  // `value` is JSON ("0.004", "true", "\"stats.json\"") or a bare string.
  // Throws InputError naming the knob on unknown keys or bad values.
  void setParameter(const std::string& key, const std::string& value);
  void loadConfigFile(const std::string& file);  // throws InputError
  void saveConfigFile(const std::string& file) const;

  // --- View
  void cameraPreset(const std::string& name);  // front side top reset selection "target N"
  void orbit(double yaw_deg, double pitch_deg);
  SceneView& view() { return view_; }
  LayerSettings& layers() { return layers_; }
  void layersChanged();
  Rect viewRect() const { return layout_.view; }
  Rect curvesRect() const { return layout_.curves; }
  // Files dropped on the window (the GLFW drop callback lands here too).
  void dropFiles(const std::vector<std::string>& files);
  // Window pixel of a world point in the 3D view (as drawn last frame).
  std::optional<Eigen::Vector2f> windowPixelOf(const Eigen::Vector3f& world) const;

  // --- Frames
  void frame(const SyntheticInput* input = nullptr, RgbImage* capture = nullptr);
  int run();                            // until the window closes; returns the exit status
  int runScript(const Script& script);  // 0 when every expectation held
  RgbImage captureWindow();             // draws one frame and reads the whole window back
  RgbImage captureView();               // the 3D view only, as last rendered
  void saveScreenshot(const std::string& file);
  void saveViewScreenshot(const std::string& file);
  void resize(int width, int height);
  FrameTimer& frameTimer() { return timer_; }
  // Wall time from a stage step / parameter change to the end of the frame
  // that shows it (ms; 0 until measured).
  double lastStageLatencyMs() const { return timings_.stage_latency_ms; }
  double lastRerunLatencyMs() const { return timings_.rerun_latency_ms; }
  double lastDetectMs() const { return timings_.detect_ms; }  // the shown trace's detection
  bool windowClosing() const { return window_.shouldClose(); }
  // --- Labels: the capture's labels document and the tools (label_session.h);
  // its messages go to the status bar.
  LabelSession& labels() { return labels_; }
  const LabelSession& labels() const { return labels_; }
  void saveLabels();  // and recounts the dataset's labelled targets

  // --- Targets list: which targets show and in which order (target_list.h).
  TargetFilter targetFilter() const { return target_order_.filter; }
  TargetSort targetSort() const { return target_order_.sort; }
  void setTargetOrder(TargetFilter filter, TargetSort sort) {
    target_order_.filter = filter, target_order_.sort = sort;
  }
  std::vector<int> listedTargets() const;  // as the Targets panel lists them

  // --- DAG panel (panel_dag.cpp): the slice graph of the selected target
  // (else the curve panel's) as the paper draws it, linked to the 3D view.
  const scene::DagLayout& dagLayout() const { return dag_.layout; }
  // Window pixel of a node's circle as drawn last frame (none if not drawn).
  std::optional<Eigen::Vector2f> dagPixelOf(int node) const;
  // The node the panel shows selected (the selection, if it is one of its nodes), else -1.
  int dagSelectedNode() const;
  Rect dagRect() const { return layout_.dag; }
  // --- Image panel: the capture's colour image with the pipeline's layers,
  // linked to the 3D view (panels_image.cpp).
  ImageView& imageView() { return image_.view; }
  bool imageSideBySide() const { return prefs_.image_side_by_side; }
  void setImageSideBySide(bool side);
  bool imageTabShown() const { return prefs_.image_tab; }  // tabbed: the image is in front
  void showImageTab(bool image);
  Rect imageRect() const { return layout_.image; }
  bool imageShown() const { return layout_.image_shown; }  // the image panel was drawn last frame
  // Window pixel of an image pixel as laid out last frame (nullopt: no image shown).
  std::optional<Eigen::Vector2f> windowPixelOfImage(const Eigen::Vector2d& pixel) const;
  // The image pixel where the current selection is marked on the image.
  std::optional<Eigen::Vector2d> imageSelectionPixel() const;

  // --- Refit: the Refit window over the open dataset (refit.h).
  RefitSession& refit() { return refit_; }
  RefitViewState& refitView() { return refit_view_; }
  const std::string& datasetFolder() const { return dataset_.folder; }

  void requestQuit() { quit_ = true; }
  bool quitRequested() const { return quit_; }
  Preferences& preferences() { return prefs_; }
  void savePreferencesNow();

 private:
  using Clock = std::chrono::steady_clock;
  void openCapture(const std::string& file);
  void openDataset(const std::string& folder);
  void submitDetection();
  void applyResult(DetectionResult result);
  void handleShortcuts();
  void handleDrops();
  void computeLayout();
  void updateHighlight();

  // Panels (panels_*.cpp).
  void drawMenuBar();
  void drawFilesPanel();
  void drawLayersPanel();
  void drawParametersPanel();
  void drawTargetsPanel();
  void drawInspectorPanel();
  void drawSelectionInfo();
  void drawCurvesPanel();
  void drawViewPanel();
  void drawStageBar();  // panels_view.cpp
  void drawCameraTools();
  void handleViewMouse(bool hovered);
  void drawViewCaption(ImDrawList* draw);
  void drawStatusBar();
  void drawCurve(const scene::CurveData& curve, Rect area);
  void drawRefitWindow();  // panels_refit.cpp
  void drawDagPanel();     // panel_dag.cpp
  int updateDagLayout();
  void drawDagCanvas();
  void drawViewModeBar();  // panels_image.cpp
  void drawImagePanel();
  void drawImageToolRow();
  void handleImageMouse(const scene::CaptureImage& image, const scene::ImageOverlay& overlay, bool hovered);
  void showImageHover(const scene::CaptureImage& image, const scene::ImageOverlay& overlay);
  void drawImageLabelPreview(ImDrawList* draw, const scene::CaptureImage& image);
  // Labelling (panels_labels.cpp).
  void openLabelsForCapture();
  void closeLabels();
  void drawLabelsTab();
  void drawLabelsFileRow(const AnnotationDocument& doc);
  void drawLabelToolPicker(const CaptureLabels& labels);
  void drawLabelTargetList(const CaptureLabels& labels);
  void drawActiveLabelTarget(const CaptureLabels& labels);
  void drawSelectedLabelPoint(const CaptureLabels& labels);
  void drawLabelOverlay(ImDrawList* draw);
  bool handleLabelMouse();  // true when the left button belongs to a label tool
  void handleLabelShortcuts();
  void refreshDatasetLabels();

  // The status bar's line; `error` is also lastError() ("" when the last step went well).
  struct StatusLine {
    std::string text, error;
  };
  struct Dataset {
    std::string folder;
    std::vector<DatasetEntry> entries;
    int index = -1;  // of the capture shown
  };
  // Load and detection times of the shown trace, and the wall time from a
  // stage step / parameter change to the end of the frame that shows it.
  struct Timings {
    double load_ms = 0, detect_ms = 0;
    std::optional<Clock::time_point> stage_request, rerun_request;
    bool rerun_shown = false;  // this frame shows the re-run's result
    double stage_latency_ms = 0, rerun_latency_ms = 0;
  };
  struct TargetOrder {
    TargetFilter filter = TargetFilter::All;
    TargetSort sort = TargetSort::ByD;
  };
  // A mouse button held over a panel: a click if it moves less than the slop, else a drag.
  struct PointerDrag {
    int button = -1;  // -1: none held
    bool moved = false;
    float press_x = 0, press_y = 0;
    bool active() const { return button >= 0; }
  };
  struct DagPanel {
    const Trace* trace = nullptr;  // the layout is of this trace's target / direction
    int target = -1, direction = -1;
    scene::DagLayout layout;
    bool drawn = false;            // last frame drew the graph
    Eigen::Vector2f origin{0, 0};  // window pixel of layout (0, 0)
    float scale = 1;               // pixels per layout unit (y up in the layout, down on screen)
    Rect canvas;                   // the visible part of the graph, window pixels
    int scrolled_to = -1;          // the selected node last scrolled into view
  };
  struct ImagePanel {
    ImageView view;
    PointerDrag drag;  // pans; a left click selects
  };
  // Where the panels go (window pixels), recomputed when the window size changes.
  struct Layout {
    Rect menu, left, right, view_area, curves, status, mode, image_area, dag;
    Rect view;                 // where the 3D image is drawn
    Rect image;                // where the image panel draws the image
    bool image_shown = false;  // the image panel is drawn this frame
    int width = 0, height = 0;
    bool relayout = true;
  };
  // The Files and Parameters panels' inputs.
  struct BrowserState {
    std::string folder;
    char path_input[1024] = {};
    char config_path[1024] = {};
    bool auto_rerun = true;
    bool config_dirty = false;
    std::string screenshot_folder;
  };

  StudioOptions options_;  // `camera` is cleared once applied
  Preferences prefs_;
  GlWindow window_;
  SceneView view_;
  LayerSettings layers_;
  DetectionRunner runner_;
  FrameTimer timer_;

  DetectorConfig config_;
  std::string capture_;  // file shown (or being loaded)
  std::shared_ptr<const Trace> trace_;
  bool shown_trace_only_ = false;  // showTrace(): no file behind it to re-run
  Dataset dataset_;
  StatusLine status_;
  Timings timings_;

  scene::Stage stage_ = scene::Stage::Raw;
  scene::PickId selection_;
  std::optional<scene::PickId> hovered_;  // from the curve panel, the image or a list row
  int curve_target_ = -1;

  LabelSession labels_;
  RefitSession refit_;
  RefitViewState refit_view_;

  TargetOrder target_order_;
  DagPanel dag_;
  ImagePanel image_;
  Layout layout_;
  BrowserState browser_;
  PointerDrag view_drag_;  // left orbits (right with a label tool), middle pans, a left click selects

  bool initialised_ = false;
  bool quit_ = false;
};

}  // namespace cutpoint::studio
