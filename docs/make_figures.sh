#!/bin/sh
# Renders the paper's figure list (docs/figures.md) into docs/img/ with
# `cutpoint render`, from the bundled sample scenes in data/ (or, if data/
# holds none, from `cutpoint generate --preset sample`), and, when
# ../shared/real/ is present, a real frame into docs/img/real/ (git-ignored:
# those frames are not ours to publish).
#
#   docs/make_figures.sh [BUILD_DIR]        (default: build)
#
# Needs no display: `cutpoint render` starts its own Xvfb when DISPLAY is unset.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-build}
case "$BUILD" in /*) ;; *) BUILD="$ROOT/$BUILD" ;; esac
CUTPOINT=${CUTPOINT:-$BUILD/bin/cutpoint}
[ -x "$CUTPOINT" ] || { echo "make_figures.sh: no $CUTPOINT (build it, or pass the build folder)" >&2; exit 2; }
IMG="$ROOT/docs/img"
SIZE=${FIGURE_SIZE:-1280x720}
mkdir -p "$IMG" "$IMG/real"

# The sample scenes: data/ if bundled, else generated (the same preset).
DATA="$ROOT/data"
if ! ls "$DATA"/scene_000.* >/dev/null 2>&1; then
  DATA=$(mktemp -d)
  trap 'rm -rf "$DATA"' EXIT
  "$CUTPOINT" generate --preset sample --out "$DATA" --quiet
fi
scene() { ls "$DATA/$1".pcd "$DATA/$1".ply "$DATA/$1".rgbd.json 2>/dev/null | head -n 1; }
S0=$(scene scene_000)   # short peduncle, vertical
S1=$(scene scene_001)   # medium
S2=$(scene scene_002)   # long, two targets
S3=$(scene scene_003)   # short, horizontal (landscape) peduncle

render() { "$CUTPOINT" render "$@" --size "$SIZE"; }

# Fig. 4: the two voxel resolutions (sparse over the cloud; dense expanded).
render "$S1" --stage sparse   --camera target --out "$IMG/fig04_sparse_voxels.png"
render "$S1" --stage expanded --camera target --out "$IMG/fig04_dense_voxels.png"
# Fig. 5: RGB scatter of the classified voxel colours with the SVM boundary.
render "$S2" --stage svm-scatter --out "$IMG/fig05_svm_scatter.png"
# The SVM labels in 3D (the studio's svm stage).
render "$S2" --stage svm --out "$IMG/fig05b_svm_labels.png"
# Fig. 7: tomato clusters, one colour each.
render "$S2" --stage clusters --out "$IMG/fig07_clusters.png"
# Fig. 8: slices, slicing planes and the search direction (vertical and landscape).
render "$S1" --stage slices --camera target --out "$IMG/fig08_slices_vertical.png"
render "$S3" --stage slices --camera target --out "$IMG/fig08_slices_horizontal.png"
# Fig. 9: voxels with their directed acyclic graph; the longest paths.
render "$S1" --stage dag   --camera target --out "$IMG/fig09_dag.png"
render "$S1" --stage paths --camera target --out "$IMG/fig09_paths.png"
# Figs. 11-13: point cloud with cutting points, short / medium / long, with ground truth.
render "$S0" --stage cut --camera target --labels --out "$IMG/fig11_cut_short.png"
render "$S1" --stage cut --camera target --labels --out "$IMG/fig12_cut_medium.png"
render "$S2" --stage cut --camera target --labels --out "$IMG/fig13_cut_long.png"
render "$S3" --stage cut --camera target --labels --out "$IMG/fig13b_cut_horizontal.png"
# Mahalanobis curves D(n), w(n), d(n) along the kept path, both directions.
render "$S1" --stage curve --out "$IMG/curve_medium.png"
render "$S3" --stage curve --out "$IMG/curve_horizontal.png"
# Every stage of one capture on one sheet, and a vector version of one figure.
"$CUTPOINT" render "$S1" --stage raw,svm,sparse,clusters,expanded,slices,dag,paths,cut --camera target \
  --size 640x360 --sheet "$IMG/sheet_medium.png"
render "$S1" --stage dag --camera target --no-raw --out "$IMG/fig09_dag.svg"
render "$S1" --stage curve --out "$IMG/curve_medium.svg"

# A real frame (Azure Kinect, rolled camera: the manifest carries up = -x).
REAL="$ROOT/../shared/real"
if [ -d "$REAL" ]; then
  for frame in 20230628_p5; do
    [ -f "$REAL/$frame/capture.rgbd.json" ] || continue
    "$CUTPOINT" render "$REAL/$frame/capture.rgbd.json" --stage raw,svm,clusters,cut,curve \
      --size "$SIZE" --out "$IMG/real"
    "$CUTPOINT" render "$REAL/$frame/capture.rgbd.json" --stage raw,svm,clusters,expanded,dag,cut \
      --size 640x360 --sheet "$IMG/real/${frame}_sheet.png"
  done
else
  echo "make_figures.sh: $REAL not found; skipping the real frame" >&2
fi
echo "make_figures.sh: figures in $IMG"
