#!/usr/bin/env bash
# The paper's Table 1 on the table1 preset (150 generated scenes): runs the
# proposed method and the layers baseline with `cutpoint eval --run` and
# checks what must hold:
#   - the proposed method makes no stem cut;
#   - it detects more targets than the baseline in every bin;
#   - it detects more than the baseline on the scenes whose peduncle runs
#     beside the stem (scored by `eval --pred` on just those scenes).
# The table (table1.txt, table1.md) and the per-scene list (scenes.csv) are
# kept in OUT for the closing note.
#   table1_eval.sh BIN_DIR [OUT]
set -euo pipefail
BIN=$1
OUT=${2:-$(mktemp -d)}
mkdir -p "$OUT"
# Scenes are kept between runs, but remade whenever the binary is newer:
# scenes from an older generator (or another compiler's) gave stale tables.
# CUTPOINT_TABLE1_SCENES=DIR scores a set made before instead: .ci/sanitize
# scores the Release build's set, since generating 150 scenes under ASan
# takes many minutes and the generator makes the same bytes with either
# compiler (tests/test_synth.cpp checks that).
if [ -n "${CUTPOINT_TABLE1_SCENES:-}" ]; then
  if [ ! -f "$CUTPOINT_TABLE1_SCENES/generate.json" ]; then
    echo "CUTPOINT_TABLE1_SCENES=$CUTPOINT_TABLE1_SCENES holds no generated set (no generate.json)" >&2
    exit 1
  fi
  rm -rf "$OUT/scenes" "$OUT/adjacent"
  ln -s "$(cd "$CUTPOINT_TABLE1_SCENES" && pwd)" "$OUT/scenes"
elif [ ! -f "$OUT/scenes/generate.json" ] || [ "$BIN/cutpoint" -nt "$OUT/scenes/generate.json" ]; then
  rm -rf "$OUT/scenes" "$OUT/adjacent"
  "$BIN/cutpoint" generate --preset table1 --out "$OUT/scenes" --quiet
fi

# The scenes whose main truss has its peduncle beside the stem, as links.
mkdir -p "$OUT/adjacent"
python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
for s in json.load(open(f"{out}/scenes/generate.json"))["scenes"]:
    if s["kind"] != "adjacent":
        continue
    for f in os.listdir(f"{out}/scenes"):
        if f.startswith(s["name"] + ".") and not os.path.exists(f"{out}/adjacent/{f}"):
            os.symlink(f"{out}/scenes/{f}", f"{out}/adjacent/{f}")
PY

# One run scores every method (proposed, paper when it differs, layers): one
# table, a row per method. The checks below tally the per-scene list.
"$BIN/cutpoint" eval "$OUT/scenes" --run --csv "$OUT/scenes.csv" --md "$OUT/table1.md" \
  --out-pred "$OUT/pred" > "$OUT/table1.txt" 2> "$OUT/table1.log"
for m in proposed layers; do
  "$BIN/cutpoint" eval "$OUT/adjacent" --pred "$OUT/pred/$m" --csv "$OUT/${m}_adjacent.csv" > /dev/null 2>&1
done
sed -n '1,/^Legend:/p' "$OUT/table1.txt" | grep -v '^Legend:'

python3 - "$OUT" <<'PY'
import csv, sys
out = sys.argv[1]
BINS = ["short", "medium", "long"]
def tally(name, method=None):
    """metric -> [short, medium, long, all] from a per-scene list."""
    t = {k: [0, 0, 0, 0] for k in ("samples", "detected", "stem_cuts")}
    for r in csv.DictReader(open(f"{out}/{name}.csv")):
        if method is not None and r["method"] != method:
            continue
        cols = [BINS.index(r["bin"]), 3] if r["bin"] in BINS else [3]
        for c in cols:
            if r["kind"] == "target":
                t["samples"][c] += 1
                t["detected"][c] += r["outcome"] == "detected"
            elif r["outcome"] == "stem cut":
                t["stem_cuts"][c] += 1
    return t
p, l = tally("scenes", "proposed"), tally("scenes", "layers [20]")
pa, la = tally("proposed_adjacent"), tally("layers_adjacent")
failures = []
if p["samples"][3] == 0:
    failures.append("no target was scored")
if p["stem_cuts"][3] != 0:
    failures.append(f"proposed method made {p['stem_cuts'][3]} stem cut(s)")
for i, b in enumerate(BINS + ["all"]):
    if not p["detected"][i] > l["detected"][i]:
        failures.append(f"{b}: proposed {p['detected'][i]} not above layers {l['detected'][i]}")
print(f"beside the stem: proposed {pa['detected'][3]}/{pa['samples'][3]}, layers {la['detected'][3]}/{la['samples'][3]}")
if not pa["detected"][3] > la["detected"][3]:
    failures.append("beside the stem: proposed not above layers")
for f in failures:
    print("FAIL:", f)
print(f"{4 + 1 + 1 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
PY
