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
SIZE=${FIGURE_SIZE:-960x540}  # docs size; 1280x720 and more work the same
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
# Close-ups of one target (the first accepted one, else the first), with
# bigger points so the cloud reads as a surface.
close() { render "$@" --target accepted --camera target --point-size 4; }

# Fig. 4: the two voxel resolutions (sparse over the cloud; dense expanded).
close "$S1" --stage sparse   --out "$IMG/fig04_sparse_voxels.png"
close "$S1" --stage expanded --out "$IMG/fig04_dense_voxels.png"
# Fig. 5: RGB scatter of the classified voxel colours with the SVM boundary.
render "$S2" --stage svm-scatter --out "$IMG/fig05_svm_scatter.png"
# The SVM labels in 3D (the studio's svm stage).
render "$S2" --stage svm --out "$IMG/fig05b_svm_labels.png"
# Fig. 7: tomato clusters, one colour each.
render "$S2" --stage clusters --out "$IMG/fig07_clusters.png"
# Fig. 8: slices, slicing planes and the search direction (vertical and landscape).
close "$S1" --stage slices --out "$IMG/fig08_slices_vertical.png"
close "$S3" --stage slices --out "$IMG/fig08_slices_horizontal.png"
# Fig. 9: voxels with their directed acyclic graph; the longest paths.
close "$S1" --stage dag   --out "$IMG/fig09_dag.png"
close "$S1" --stage paths --out "$IMG/fig09_paths.png"
# Figs. 9 and 10 as the paper draws them: the slice graph as a graph (rows =
# slices, nodes by role, the longest paths, the kept one bold), PNG and SVG.
render "$S1" --stage dag-graph --target accepted --out "$IMG/fig10_dag_graph.png"
render "$S1" --stage dag-graph --target accepted --out "$IMG/fig10_dag_graph.svg"
# Figs. 11-13: point cloud with cutting points, short / medium / long, with
# ground truth. As in the paper, each shows a detection that counts: the
# first scene of a fixed table1 draw whose every reported point is a hit on a
# target of that bin (`eval`'s own scoring picks it, not us).
TABLE1_TMP=$(mktemp -d)
trap 'rm -rf "$TABLE1_TMP"; case "$DATA" in "$ROOT/data") ;; *) rm -rf "$DATA" ;; esac' EXIT
TABLE1="$TABLE1_TMP/table1_seed1"  # the figure titles name this folder
"$CUTPOINT" generate --preset table1 --seed 1 --count 40 --out "$TABLE1" --quiet
"$CUTPOINT" eval "$TABLE1" --run --method proposed --csv "$TABLE1/eval.csv" --out-pred "$TABLE1/pred" >/dev/null
hit_scenes() {  # the scenes whose reported points are all hits, one at least on a $1 target ("" = any bin)
  awk -F, -v bin="$1" '$3 == "point" { seen[$2] = 1; if ($6 != "hit") bad[$2] = 1; else if (bin == "" || $5 == bin) ok[$2] = 1 }
    END { for (s in seen) if (ok[s] && !bad[s]) print s }' "$TABLE1/eval.csv" | sort
}
hit_scene() { hit_scenes "$1" | head -n 1; }
horizontal_hit_scene() {  # the first all-hit scene, not in $USED, with a cut found in the horizontal direction
  for s in $(hit_scenes ""); do
    case " $USED " in *" $s "*) continue ;; esac
    if grep -q '"direction": "horizontal"' "$TABLE1/pred/proposed/$s.json"; then echo "$s"; return; fi
  done
}
USED=""
for pair in short:fig11_cut_short medium:fig12_cut_medium long:fig13_cut_long; do
  name=$(hit_scene "${pair%%:*}")
  USED="$USED $name"
  [ -n "$name" ] || { echo "make_figures.sh: no ${pair%%:*} hit in the table1 draw" >&2; exit 1; }
  close "$TABLE1/$name.rgbd.json" --stage cut --labels --out "$IMG/${pair#*:}.png"
done
name=$(horizontal_hit_scene)
[ -n "$name" ] || { echo "make_figures.sh: no horizontal hit in the table1 draw" >&2; exit 1; }
close "$TABLE1/$name.rgbd.json" --stage cut --labels --out "$IMG/fig13b_cut_horizontal.png"
# Mahalanobis curves D(n), w(n), d(n) along the kept path, both directions.
render "$S1" --stage curve --out "$IMG/curve_medium.png"
render "$S3" --stage curve --out "$IMG/curve_horizontal.png"
# Every stage of one capture on one sheet, and a vector version of one figure.
"$CUTPOINT" render "$S1" --stage raw,svm,sparse,clusters,expanded,slices,dag,paths,cut --camera target \
  --size 640x360 --sheet "$IMG/sheet_medium.png"
close "$S1" --stage dag --no-raw --out "$IMG/fig09_dag.svg"
render "$S1" --stage curve --out "$IMG/curve_medium.svg"

# A real frame (Azure Kinect, rolled camera: the manifest carries up = -x).
REAL="$ROOT/../shared/real"
if [ -d "$REAL" ]; then
  for frame in 20230628_p5; do
    [ -f "$REAL/$frame/capture.rgbd.json" ] || continue
    # The whole frame, then every stage around its first accepted target.
    "$CUTPOINT" render "$REAL/$frame/capture.rgbd.json" --stage raw,svm,clusters,cut,curve,dag-graph \
      --size "$SIZE" --out "$IMG/real"
    "$CUTPOINT" render "$REAL/$frame/capture.rgbd.json" --stage raw,svm,sparse,clusters,expanded,slices,dag,paths,cut \
      --target accepted --camera target --point-size 4 --size 640x360 --sheet "$IMG/real/${frame}_target_sheet.png"
  done
else
  echo "make_figures.sh: $REAL not found; skipping the real frame" >&2
fi
echo "make_figures.sh: figures in $IMG"
