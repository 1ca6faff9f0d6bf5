#!/usr/bin/env bash
# The paper's Table 1 on the table1 preset (150 generated scenes): runs the
# proposed method and the layers baseline with `cutpoint eval --run` and
# checks what must hold:
#   - the proposed method makes no stem cut;
#   - it detects more targets than the baseline in every bin;
#   - it detects more than the baseline on the scenes whose peduncle runs
#     beside the stem (scored by `eval --pred` on just those scenes).
# Both tables are printed and kept in OUT for the closing note.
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

for m in proposed layers; do
  "$BIN/cutpoint" eval "$OUT/scenes" --run --method $m --csv "$OUT/$m.csv" --md "$OUT/$m.md" \
    --out-pred "$OUT/pred_$m" > "$OUT/$m.txt" 2> "$OUT/$m.log"
  "$BIN/cutpoint" eval "$OUT/adjacent" --pred "$OUT/pred_$m" --csv "$OUT/${m}_adjacent.csv" > /dev/null 2>&1
  echo "== $m"; sed -n '3,9p' "$OUT/$m.md"; grep -E "^- (Stem cuts|False positives):" "$OUT/$m.md"
done

python3 - "$OUT" <<'PY'
import csv, sys
out = sys.argv[1]
def table(name):
    return {r[0]: r[1:] for r in csv.reader(open(f"{out}/{name}.csv"))}
p, l = table("proposed"), table("layers")
pa, la = table("proposed_adjacent"), table("layers_adjacent")
failures = []
if int(p["stem_cuts"][3]) != 0:
    failures.append(f"proposed method made {p['stem_cuts'][3]} stem cut(s)")
for i, b in enumerate(["short", "medium", "long", "all"]):
    if not int(p["detected"][i]) > int(l["detected"][i]):
        failures.append(f"{b}: proposed {p['detected'][i]} not above layers {l['detected'][i]}")
print(f"beside the stem: proposed {pa['detected'][3]}/{pa['samples'][3]}, layers {la['detected'][3]}/{la['samples'][3]}")
if not int(pa["detected"][3]) > int(la["detected"][3]):
    failures.append("beside the stem: proposed not above layers")
for f in failures:
    print("FAIL:", f)
print(f"{4 + 1 + 1 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
PY
