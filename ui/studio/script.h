// The studio's action scripts (`cutpoint-studio --script FILE`): one action a
// line, `#` starts a comment. Tests and the documentation screenshots use
// them to drive the real application headless.
//
//   open PATH                 open a capture or a folder (relative to the script)
//   wait-detection            block until the running detection is shown
//   stage NAME                raw svm sparse clusters expanded slices dag paths cut
//   key NAME [ctrl] [shift]   left right up down pageup pagedown home end escape f r
//                             or one letter/digit; pressed for one frame
//   click X Y [right]         window pixels from the top-left corner
//   drag X0 Y0 X1 Y1 [FRAMES] [right]   a mouse drag (left button orbits)
//   wheel X Y AMOUNT          mouse wheel at a position (zoom)
//   click-node T D N          click where node N of target T, direction D is drawn
//   click-cut T               click where target T's cutting point is drawn
//   select-node T D N         select without clicking
//   select-target T           select a target in the list (frames it)
//   set KNOB VALUE            change a detector parameter (re-runs detection)
//   tool NAME                 label tool: inspect fruit-top centreline width cutting-point brush rectangle
//   label-from-detection T    start a labelled target from what the core found for target T
//   save-labels               write the capture's .labels.json
//   expect labels N           N labelled targets
//   camera NAME               front side top reset selection
//   orbit DEGREES FRAMES      orbit the camera by steps, one per frame
//   wait N                    draw N frames
//   screenshot FILE           save the whole window (PNG)
//   view-screenshot FILE      save the 3D view only (PNG)
//   reset-timer               forget the frame times so far
//   print-timer LABEL         print the frame-time statistics to stdout
//   print-scene               print the shown stage's structures and their sizes
//   refit-open                open the Refit window over the open dataset
//   refit-stats               fit mu/sigma from the dataset's labels and ground truth
//   refit-svm                 cross-validate and train the colour SVM (waits, drawing frames)
//   refit-write-stats FILE    write the refit statistics (atomic)
//   refit-write-svm FILE      write the refit colour model (atomic)
//   refit-compare             re-run detection with current and refit files (waits)
//   expect refit-stats N      the statistics fit used N peduncles
//   expect refit-table BIN N  before and after Table 1 both have N samples in BIN
//   image-layout side|tabbed  the image panel beside the 3D view, or tabbed with it
//   image-tab 3d|image        tabbed: which one is in front
//   image-click X Y [right]   click at image pixel (X, Y) of the image panel (as laid out now)
//   image-drag X0 Y0 X1 Y1 [FRAMES]  a left drag between image pixels (brush, rectangle, pan,
//                             or, with the Labels tab open, moving the labelled point at X0 Y0)
//   image-zoom Z X Y          Z window pixels per image pixel, centred on image pixel (X, Y)
//   image-fit                 the whole image in the panel
//   image-layer NAME on|off [OPACITY]  colour depth organs svm clusters expanded fruit-tops dag
//                             path cut labels ground-truth
//   image-stretch on|off      the colour layer's levels stretched per channel
//   new-label-target          a new, empty labelled target becomes the active one
//   label-target N            labelled target N becomes the active one
//   peduncle-visible yes|no   the active labelled target's "peduncle not visible" field
//   expect image-selection X Y TOL  the selection is marked within TOL pixels of image pixel (X, Y)
//   expect label-width T MM TOL     labelled target T's mean width is MM +/- TOL millimetres
//   expect label-point T WHAT X Y TOL [estimated|measured]  labelled target T's point WHAT
//                             (fruit-top, cutting-point, centreline:I, width:I:a|b) is drawn
//                             within TOL pixels of image pixel (X, Y)
//   expect stage NAME
//   expect selection none|node T D N|cut T|point|sparse|dense
//   expect targets N [accepted M]
//   expect pixel X Y R G B TOLERANCE
//   expect status-contains TEXT
//   quit
#pragma once
#include <string>
#include <vector>

namespace cutpoint::studio {

struct ScriptAction {
  int line = 0;
  std::string verb;
  std::vector<std::string> args;
  std::string text() const;  // the line as written, for messages
};

struct Script {
  std::string file;  // for messages and relative paths
  std::vector<ScriptAction> actions;
};

// Throws InputError naming `file` (and the line) on unknown verbs or wrong
// argument counts, so a typo fails before any window opens.
Script parseScript(const std::string& text, const std::string& file);
std::vector<std::string> scriptVerbs();  // every verb the parser accepts, sorted
Script loadScript(const std::string& file);

// Argument helpers: throw InputError("file:line", ...) on bad numbers.
int scriptInt(const Script& script, const ScriptAction& action, std::size_t i);
float scriptFloat(const Script& script, const ScriptAction& action, std::size_t i);

}  // namespace cutpoint::studio
