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
  const std::vector<DatasetEntry>& dataset() const { return dataset_; }
  const std::string& status() const { return status_; }
  const std::string& lastError() const { return error_; }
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
  Rect viewRect() const { return view_rect_; }
  Rect curvesRect() const { return curves_rect_; }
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
  double lastStageLatencyMs() const { return stage_latency_ms_; }
  double lastRerunLatencyMs() const { return rerun_latency_ms_; }
  double lastDetectMs() const { return last_detect_ms_; }  // the shown trace's detection
  bool windowClosing() const { return window_.shouldClose(); }
  // --- Labels: the capture's labels document and the tools (label_session.h);
  // its messages go to the status bar.
  LabelSession& labels() { return labels_; }
  const LabelSession& labels() const { return labels_; }
  void saveLabels();  // and recounts the dataset's labelled targets

  // --- Targets list: which targets show and in which order (target_list.h).
  TargetFilter targetFilter() const { return target_filter_; }
  TargetSort targetSort() const { return target_sort_; }
  void setTargetOrder(TargetFilter filter, TargetSort sort) { target_filter_ = filter, target_sort_ = sort; }
  std::vector<int> listedTargets() const;  // as the Targets panel lists them

  // --- DAG panel (panel_dag.cpp): the slice graph of the selected target
  // (else the curve panel's) as the paper draws it, linked to the 3D view.
  const scene::DagLayout& dagLayout() const { return dag_.layout; }
  // Window pixel of a node's circle as drawn last frame (none if not drawn).
  std::optional<Eigen::Vector2f> dagPixelOf(int node) const;
  // The node the panel shows selected (the selection, if it is one of its nodes), else -1.
  int dagSelectedNode() const;
  Rect dagRect() const { return dag_rect_; }
  // --- Image panel: the capture's colour image with the pipeline's layers,
  // linked to the 3D view (panels_image.cpp).
  ImageView& imageView() { return image_view_; }
  bool imageSideBySide() const { return prefs_.image_side_by_side; }
  void setImageSideBySide(bool side);
  bool imageTabShown() const { return prefs_.image_tab; }  // tabbed: the image is in front
  void showImageTab(bool image);
  Rect imageRect() const { return image_rect_; }
  bool imageShown() const { return image_shown_; }  // the image panel was drawn last frame
  // Window pixel of an image pixel as laid out last frame (nullopt: no image shown).
  std::optional<Eigen::Vector2f> windowPixelOfImage(const Eigen::Vector2d& pixel) const;
  // The image pixel where the current selection is marked on the image.
  std::optional<Eigen::Vector2d> imageSelectionPixel() const;

  // --- Refit (issue 5 items 3-5): the Refit window over the open dataset.
  RefitSession& refit() { return refit_; }
  RefitViewState& refitView() { return refit_view_; }
  const std::string& datasetFolder() const { return dataset_folder_; }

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
  void drawStatusBar();
  void drawCurve(const scene::CurveData& curve, Rect area);
  void drawRefitWindow();  // panels_refit.cpp
  void drawDagPanel();     // panel_dag.cpp
  void drawViewModeBar();  // panels_image.cpp
  void drawImagePanel();
  void drawImageLabelPreview(ImDrawList* draw, const scene::CaptureImage& image);
  StudioOptions options_;
  Preferences prefs_;
  GlWindow window_;
  SceneView view_;
  LayerSettings layers_;
  DetectionRunner runner_;
  FrameTimer timer_;

  DetectorConfig config_;
  std::string capture_;  // file shown (or being loaded)
  std::string dataset_folder_;
  std::vector<DatasetEntry> dataset_;
  int dataset_index_ = -1;
  std::shared_ptr<const Trace> trace_;
  std::string status_, error_;
  double last_load_ms_ = 0, last_detect_ms_ = 0;

  scene::Stage stage_ = scene::Stage::Raw;
  scene::PickId selection_;
  std::optional<scene::PickId> hovered_;       // from the curve panel
  std::optional<scene::PickId> view_hovered_;  // under the cursor in the view
  int curve_target_ = -1;

  // Labelling (panels_labels.cpp).
  void openLabelsForCapture();
  void closeLabels();
  void drawLabelsTab();
  void drawLabelOverlay(ImDrawList* draw);
  bool handleLabelMouse();  // true when the left button belongs to a label tool
  void handleLabelShortcuts();
  void refreshDatasetLabels();
  LabelSession labels_;

  RefitSession refit_;
  RefitViewState refit_view_;

  TargetFilter target_filter_ = TargetFilter::All;
  TargetSort target_sort_ = TargetSort::ByD;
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
  DagPanel dag_;
  Rect dag_rect_;
  // Image panel.
  ImageView image_view_;
  Rect mode_rect_, image_area_, image_rect_;
  bool image_shown_ = false;  // drawn this frame
  int image_drag_button_ = -1;
  bool image_drag_moved_ = false;
  float image_press_x_ = 0, image_press_y_ = 0;

  // Layout (window pixels), recomputed when the window size changes.
  Rect menu_rect_, left_rect_, right_rect_, view_area_, curves_rect_, status_rect_;
  Rect view_rect_;  // where the 3D image is drawn
  int layout_w_ = 0, layout_h_ = 0;
  bool relayout_ = true;

  // Browser state.
  std::string browse_folder_;
  char path_input_[1024] = {};
  char config_path_[1024] = {};
  bool auto_rerun_ = true;
  bool config_dirty_ = false;

  // View interaction.
  bool dragging_ = false;
  int drag_button_ = -1;
  bool drag_moved_ = false;
  float press_x_ = 0, press_y_ = 0;
  std::string screenshot_folder_;

  // Latency bookkeeping.
  std::optional<Clock::time_point> stage_request_, rerun_request_;
  bool rerun_shown_this_frame_ = false;
  double stage_latency_ms_ = 0, rerun_latency_ms_ = 0;

  bool shown_trace_only_ = false;  // showTrace(): no file behind it to re-run
  std::string pending_camera_;     // StudioOptions::camera until it could be applied
  bool initialised_ = false;
  bool quit_ = false;
};

}  // namespace cutpoint::studio
