#!/usr/bin/env bash
# End-to-end test of the command-line programs: simulate, process, and bad input.
# Usage: test_apps.sh PREDMAP_SIM PREDMAP_PROCESS PCD_DIR [PREDMAP_PLAN]
set -u
sim=$1 process=$2 pcd=$3 plan=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; else echo "ok: $2"; fi; }
expect_exit() {  # CODE DESCRIPTION COMMAND...
  local code=$1 what=$2; shift 2
  "$@" >"$work/out.txt" 2>&1; local got=$?
  if [ "$got" != "$code" ]; then echo "FAIL: $what (exit $got, wanted $code)"; cat "$work/out.txt"; fail=1;
  else echo "ok: $what"; fi
}

expect_exit 0 "predmap_sim writes a sequence" "$sim" --scenario fig5 --frames 2 --out "$work/seq"
check '[ -f "$work/seq/cloud_0000.pcd" ] && [ -f "$work/seq/cloud_0001.pcd" ]' "two clouds written"
check '[ "$(wc -l < "$work/seq/poses.txt")" = 2 ]' "one pose line per frame"
check '[ -f "$work/seq/ground_truth/labels_0001.pcd" ] && [ -s "$work/seq/ground_truth.json" ]' "ground truth written"
if command -v python3 >/dev/null; then
  check 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d[\"frames_data\"])==2 and len(d[\"objects\"])==6 and len(d[\"trajectories\"])==6" "$work/seq/ground_truth.json"' "ground_truth.json parses with frames, objects and trajectories"
fi
for sc in gap oncoming crossing random; do
  expect_exit 0 "predmap_sim --scenario $sc (QVGA, noise, dropout)" "$sim" --scenario $sc --frames 1 --qvga --noise 0.003 --dropout 0.05 --quantize 0.001 --seed 3 --out "$work/$sc"
done
expect_exit 0 "same seed, same output" "$sim" --scenario random --frames 1 --qvga --noise 0.003 --dropout 0.05 --quantize 0.001 --seed 3 --out "$work/random2"
check 'cmp -s "$work/random/cloud_0000.pcd" "$work/random2/cloud_0000.pcd"' "deterministic from the seed"
expect_exit 0 "predmap_process on the sequence" "$process" "$work/seq" --poses "$work/seq/poses.txt" --out "$work/out"
for f in grid.pcd segments.json height.png classes.png edges.png predictions.png objects.png; do
  check '[ -s "$work/out/frame_0000/$f" ] && [ -s "$work/out/frame_0001/$f" ]' "$f per frame"
done
check '[ -s "$work/out/summary.json" ]' "summary.json written"
# --image-scale: a 200 x 200 cell grid drawn 3 x 3 pixels a cell (the PNG's IHDR width).
png_width() { od -An -tu1 -j16 -N4 "$1" | awk '{print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4}'; }
expect_exit 0 "predmap_process --image-scale 3" "$process" "$work/seq" --poses "$work/seq/poses.txt" --out "$work/big" --image-scale 3
check '[ "$(png_width "$work/out/frame_0000/classes.png")" = 200 ] && [ "$(png_width "$work/big/frame_0000/classes.png")" = 600 ] && [ "$(png_width "$work/big/frame_0001/predictions.png")" = 600 ]' "--image-scale 3 draws 600 x 600 images"
# A recording named as PCL's OpenNI grabber names its frames: the stamps come from the names.
mkdir -p "$work/grabber"
cp "$work/seq/cloud_0000.pcd" "$work/grabber/frame_20121214T235959.900000.pcd"
cp "$work/seq/cloud_0001.pcd" "$work/grabber/frame_20121215T000000.150000.pcd"
expect_exit 0 "predmap_process on grabber-named files" "$process" "$work/grabber" --out "$work/gout"
check 'grep -q "time stamps from the file names: 2 frames over 0.25 s" "$work/out.txt"' "stamps from the file names, across midnight"
check 'grep -q "\[2/2\].*t = 0.25 s" "$work/out.txt"' "the second frame at 0.25 s"
expect_exit 0 "predmap_process --fps wins over the names" "$process" "$work/grabber" --fps 10 --out "$work/gout2"
check 'grep -q "\[2/2\].*t = 0.1 s" "$work/out.txt" && ! grep -q "from the file names" "$work/out.txt"' "--fps 10: the second frame at 0.1 s"
check 'grep -q "\[2/2\].*segments.*objects.*cycle" "$work/out.txt"' "progress line per frame"
check 'head -c 400 "$work/out/frame_0000/grid.pcd" | grep -q "FIELDS x y z label"' "grid.pcd is PointXYZL"
if command -v python3 >/dev/null; then
  check 'python3 -c "
import json,sys
d=json.load(open(sys.argv[1]+\"/frame_0001/segments.json\"))
assert d[\"grid\"][\"rows\"]==200 and d[\"maps\"][\"count\"]==21
assert any(s[\"class\"]==\"planar\" for s in d[\"segments\"])
assert len(d[\"objects\"])>=5 and all(len(o[\"predictions\"])==21 for o in d[\"objects\"])
s=json.load(open(sys.argv[1]+\"/summary.json\"))
assert len(s[\"frames\"])==2 and s[\"frames\"][1][\"ms\"][\"total\"]>0
" "$work/out"' "segments.json and summary.json parse with segments, objects and predictions"
fi
expect_exit 0 "predmap_process with --pose and --fps" "$process" "$work/seq" --pose 0 0 1.65 -2.356194 0 -1.570796 --fps 15 --out "$work/out2"
expect_exit 0 "predmap_process with --level" "$process" "$work/seq/cloud_0000.pcd" --level --out "$work/out3"
check '[ -s "$work/out3/frame_0000/segments.json" ]' "a single file with --level"
# PCL's OpenNI grabber writes no pose but a display VIEWPOINT (origin 0, a half turn about
# x): such a cloud is in the camera's optical frame and is levelled on its floor.
mkdir -p "$work/display"
src="$work/seq/cloud_0000.pcd"
data_line=$(grep -abm1 '^DATA ' "$src")  # BYTE_OFFSET:DATA ..., the header's last line
data_text=${data_line#*:}
header_bytes=$(( ${data_line%%:*} + ${#data_text} + 1 ))  # through its newline
{ head -c "$header_bytes" "$src" | sed 's/^VIEWPOINT .*/VIEWPOINT 0 0 0 0 1 0 0/'
  tail -c +$((header_bytes + 1)) "$src"; } >"$work/display/cloud.pcd"
expect_exit 0 "predmap_process on a cloud with the grabber's display VIEWPOINT" "$process" "$work/display/cloud.pcd" --out "$work/dout"
check 'grep -q "display VIEWPOINT of PCL.s OpenNI grabber.*levelled on its floor" "$work/out.txt" && ! grep -q "cells known from" "$work/out.txt"' "the display VIEWPOINT is said and levelled: the grid is not empty"
check 'grep -q "\"known_cells\": [0-9]\{5,\}," "$work/dout/summary.json"' "summary.json: at least 10 000 known cells"
# PCL writes an identity VIEWPOINT for a cloud without a pose: an organized cloud whose
# points lie on its pixels' rays is the camera's own, in its optical frame, and is levelled.
mkdir -p "$work/identity"
{ head -c "$header_bytes" "$src" | sed 's/^VIEWPOINT .*/VIEWPOINT 0 0 0 1 0 0 0/'
  tail -c +$((header_bytes + 1)) "$src"; } >"$work/identity/cloud.pcd"
expect_exit 0 "predmap_process on a camera's cloud with an identity VIEWPOINT" "$process" "$work/identity/cloud.pcd" --out "$work/iout"
check 'grep -q "identity VIEWPOINT, and its points lie on the rays of a camera.s pixels (fx 525.0, fy 525.0, cx 319.5, cy 239.5): it is in the camera.s optical frame" "$work/out.txt" && ! grep -q "cells known from" "$work/out.txt"' "the camera's own cloud is said, with its intrinsics, and levelled"
check 'grep -q "\"known_cells\": [0-9]\{5,\}," "$work/iout/summary.json" && ! grep -q "the grid starts at" "$work/out.txt"' "summary.json: at least 10 000 known cells; a head camera's grid stays at 0.5 m"
# A pose that puts every point below the height band: the nearly empty grid is explained.
expect_exit 0 "predmap_process with a pose under the floor" "$process" "$work/seq" --pose 0 0 -5 -2.356194 0 -1.570796 --out "$work/low"
check 'grep -q "of the grid.s 40000 cells known from [0-9]* finite points: the sensor pose puts the cloud outside" "$work/out.txt" && grep -q "2 of 2 frames left the grid almost empty" "$work/out.txt"' "a grid left almost empty is warned about once, with the count"

# The real recording of PCL's OpenNI grabber, as a user runs it first: no pose option.
if [ -n "${PREDMAP_REAL_DATA:-}" ] && [ -d "$PREDMAP_REAL_DATA/pcl_grabber_sequence" ]; then
  expect_exit 0 "predmap_process on the real grabber sequence, no pose option" "$process" "$PREDMAP_REAL_DATA/pcl_grabber_sequence" --out "$work/real"
  check '[ "$(grep -c "\"known_cells\": [0-9]\{4,\}," "$work/real/summary.json")" = 3 ]' "levelled: thousands of known cells in each of its 3 frames"
  check 'grep -q "\[3/3\].* [1-9][0-9]* objects (0 dynamic)" "$work/out.txt"' "the still scene's objects found, none dynamic"
  check 'grep -q "the grid starts at x = 0.2[0-9]* m, where the first levelled frame.s nearest points are" "$work/out.txt"' "the hand-held camera sees nearer than 0.5 m: the grid starts where its floor does"
  expect_exit 0 "predmap_process on the real grabber sequence, --origin given" "$process" "$PREDMAP_REAL_DATA/pcl_grabber_sequence" --origin 0.5 -2 --out "$work/real2"
  check '! grep -q "the grid starts at" "$work/out.txt"' "--origin keeps the grid where it says"
else
  echo "skip: PREDMAP_REAL_DATA/pcl_grabber_sequence absent"
fi
if [ -n "${PREDMAP_REAL_DATA:-}" ] && [ -d "$PREDMAP_REAL_DATA/scenes" ]; then
  expect_exit 0 "predmap_process on five_people.pcd (identity VIEWPOINT), no pose option" "$process" "$PREDMAP_REAL_DATA/scenes/five_people.pcd" --out "$work/people"
  check 'grep -q "lie on the rays of a camera.s pixels" "$work/out.txt" && grep -q "\[1/1\].* [0-9]\{4,\} known cells.* \([5-9]\|[1-9][0-9]\) objects" "$work/out.txt"' "levelled on the corridor's floor: thousands of known cells, the five people among its objects"
else
  echo "skip: PREDMAP_REAL_DATA/scenes absent"
fi

# A survey of the static scene builds a global map (as pcd/fig5/global_map.bt was made).
expect_exit 0 "predmap_sim --survey" "$sim" --scenario fig5 --frames 24 --qvga --survey --out "$work/survey"
if command -v python3 >/dev/null; then
  check 'python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d[\"survey\"] and len(d[\"objects\"])==3" "$work/survey/ground_truth.json"' "a survey holds the 3 static objects"
fi
check 'awk "NR == 13 { exit !(\$2 > 4.99 && \$2 < 5.01) }" "$work/survey/poses.txt"' "half-way round, the survey camera is at x = 5 m"
expect_exit 0 "predmap_process builds a map from the survey" "$process" "$work/survey" --poses "$work/survey/poses.txt" --map-every 1 --save-global-map "$work/survey.bt" --out "$work/sout"
check '[ -s "$work/survey.bt" ]' "the survey's map written"
expect_exit 0 "predmap_process with the survey's map" "$process" "$work/seq" --poses "$work/seq/poses.txt" --global-map "$work/survey.bt" --out "$work/sout2"
expect_exit 2 "--map-resolution out of range" "$process" "$work/seq" --map-resolution 0 --out "$work/sout3"
check 'grep -q "map-resolution" "$work/out.txt"' "error names --map-resolution"
expect_exit 0 "predmap_process on the bundled pcd/ data" "$process" "$pcd" --poses "$pcd/poses.txt" --out "$work/bundled"
check '[ -s "$work/bundled/frame_0017/predictions.png" ]' "bundled sequence processed"

# Bad input: one-line errors, exit code 2, nothing half-written.
# The walk: the camera moves (poses.txt), and predmap_process --follow moves the grid with it.
expect_exit 0 "predmap_sim --scenario walk (QVGA)" "$sim" --scenario walk --frames 16 --fps 3 --qvga --out "$work/walk"
check '[ "$(sed -n 16p "$work/walk/poses.txt" | cut -d" " -f2)" = 2.5 ]' "the walk's camera is 2.5 m on after 5 s"
expect_exit 0 "predmap_process --follow on the walk" "$process" "$work/walk" --poses "$work/walk/poses.txt" --follow --out "$work/walk_out"
if command -v python3 >/dev/null; then
  check 'python3 -c "
import json,sys
a=json.load(open(sys.argv[1]+\"/frame_0000/segments.json\"))[\"grid\"][\"origin\"][0]
b=json.load(open(sys.argv[1]+\"/frame_0015/segments.json\"))[\"grid\"][\"origin\"][0]
assert abs(a-0.5)<1e-4 and abs(b-3.0)<=0.26, (a, b)
" "$work/walk_out"' "the grid followed the camera 2.5 m (segments.json origin)"
fi
expect_exit 2 "--follow-margin out of range" "$process" "$work/walk" --follow --follow-margin -1 --out "$work/walk_bad"
expect_exit 2 "unknown scenario" "$sim" --scenario nope --frames 1 --out "$work/bad1"
check 'grep -q "nope" "$work/out.txt"' "error names the scenario"
check '[ ! -e "$work/bad1" ] && [ ! -e "$work/bad1.partial" ]' "no output for a failed run"
expect_exit 2 "frames <= 0" "$sim" --scenario fig5 --frames 0 --out "$work/bad2"
check 'grep -q -- "--frames = .0. is outside" "$work/out.txt"' "error names --frames"
expect_exit 2 "negative noise" "$sim" --scenario fig5 --frames 1 --noise -1 --out "$work/bad3"
check 'grep -q -- "--noise = .-1. is outside" "$work/out.txt"' "error names --noise"
expect_exit 2 "unwritable out" "$sim" --scenario fig5 --frames 1 --out /proc/predmap_no
expect_exit 2 "existing non-empty out" "$sim" --scenario fig5 --frames 1 --out "$work/seq"
printf 'not a pcd file\n' > "$work/corrupt.pcd"
expect_exit 2 "corrupt PCD" "$process" "$work/corrupt.pcd" --out "$work/bad4"
check 'grep -q "corrupt.pcd" "$work/out.txt"' "error names the file"
expect_exit 2 "missing input" "$process" "$work/none.pcd" --out "$work/bad5"
expect_exit 2 "resolution <= 0" "$process" "$work/seq" --resolution 0 --out "$work/bad6"
check 'grep -q "resolution = .0. is outside" "$work/out.txt"' "error names the resolution"
expect_exit 2 "absurd grid" "$process" "$work/seq" --rows 100000 --cols 100000 --out "$work/bad7"
expect_exit 2 "backwards stamps" "$process" "$work/seq" --fps -5 --out "$work/bad8"
check 'grep -q -- "--fps" "$work/out.txt"' "error names --fps"
printf '0 0 0 1 0 0 0 1\n0 0 0 1 0 0 0 1\n' > "$work/poses_back.txt"
expect_exit 2 "poses file whose stamps do not increase" "$process" "$work/seq" --poses "$work/poses_back.txt" --out "$work/bad9"
check 'grep -q "line 2" "$work/out.txt"' "error names the line"
printf '0 0 0 1 0 0 0 1\n' > "$work/poses_short.txt"
expect_exit 2 "poses file shorter than the sequence" "$process" "$work/seq" --poses "$work/poses_short.txt" --out "$work/bad10"
expect_exit 2 "unknown option" "$process" "$work/seq" --bogus --out "$work/bad11"
check 'grep -q -- "--bogus" "$work/out.txt"' "error names the option"
expect_exit 2 "bad threshold" "$process" "$work/seq" --maps 100 --out "$work/bad12"
check 'grep -q "maps = .100. is outside" "$work/out.txt"' "error names the parameter"
expect_exit 2 "pose with too few values" "$process" "$work/seq" --pose 1 2 --out "$work/bad13"
# The online global map: saved at the end, seeded from the file in the next run.
expect_exit 0 "predmap_process --save-global-map" "$process" "$pcd" --poses "$pcd/poses.txt" --out "$work/map1" --save-global-map "$work/map1.bt"
check '[ -s "$work/map1.bt" ] && head -c 64 "$work/map1.bt" | grep -q "Octomap"' "the map is an OctoMap file"
if command -v python3 >/dev/null; then
  check 'python3 -c "
import json,sys
g=json.load(open(sys.argv[1]))[\"global_map\"]
assert g[\"integrated_frames\"]==9 and g[\"jumped_frames\"]==0 and g[\"nodes\"]>1000 and g[\"saved\"].endswith(\"map1.bt\")
" "$work/map1/summary.json"' "summary.json counts the integrated frames"
fi
expect_exit 0 "predmap_process --global-map (seeded) --no-online-map" "$process" "$pcd" --poses "$pcd/poses.txt" --out "$work/map2" --global-map "$work/map1.bt" --no-online-map --save-global-map "$work/map2.bt"
check 'cmp -s "$work/map1.bt" "$work/map2.bt"' "without online mapping the seeded map is saved unchanged"
expect_exit 2 "--save-global-map needs .bt or .ot" "$process" "$work/seq" --out "$work/bad14" --save-global-map "$work/map.png"
check 'grep -q "save-global-map.*must end in .bt or .ot" "$work/out.txt"' "the error names the option"
expect_exit 2 "--map-every 0" "$process" "$work/seq" --out "$work/bad15" --map-every 0
expect_exit 0 "--help" "$process" --help
check 'grep -q "segments.json" "$work/out.txt" && grep -q -- "--poses" "$work/out.txt"' "process help documents outputs and options"
expect_exit 0 "predmap_sim --help" "$sim" --help
check 'grep -q "ground_truth.json" "$work/out.txt"' "help documents the outputs"
if [ -n "$plan" ]; then
  expect_exit 0 "predmap_plan on the crossing scenario" "$plan" --scenario crossing --out "$work/plan"
  check '[ -s "$work/plan/plan.json" ] && [ -s "$work/plan/plan.png" ]' "plan.json and plan.png written"
  check 'grep -q "no collision" "$work/out.txt"' "the plan is played against the simulator"
  expect_exit 0 "predmap_plan --static" "$plan" --scenario crossing --static --out "$work/plan2"
  expect_exit 2 "predmap_plan start outside the map" "$plan" --scenario gap --start 9 0 0 --out "$work/plan3"
  check 'grep -q "outside the map" "$work/out.txt"' "error names the start"
  expect_exit 1 "predmap_plan goal not planar" "$plan" --scenario gap --goal 2.2 0.9 0 --goal-tolerance 0.05 --out "$work/plan4"
  check 'grep -q "planar region" "$work/out.txt"' "the reason is printed"
  expect_exit 2 "predmap_plan negative goal tolerance" "$plan" --scenario gap --goal-tolerance -1 --out "$work/plan6"
  check 'grep -q "goal-tolerance" "$work/out.txt"' "error names --goal-tolerance"
  expect_exit 2 "predmap_plan zero budget" "$plan" --scenario gap --budget 0 --out "$work/plan5"
  expect_exit 2 "predmap_plan zero expansions" "$plan" --scenario gap --expansions 0 --out "$work/plan5"
  expect_exit 1 "predmap_plan with too few expansions" "$plan" --scenario gap --expansions 5 --out "$work/plan5"
  check 'grep -q "no path within the budget (5 expansions" "$work/out.txt"' "the budget is an expansion count"
  check 'grep -q "\"partial_gain\": " "$work/plan5/plan.json" && grep -q "\"partial\": \[" "$work/plan5/plan.json"' "plan.json holds the way to the nearest state reached"
  expect_exit 0 "predmap_plan --help" "$plan" --help
  expect_exit 0 "predmap_plan --pcd with a seeded global map" "$plan" --pcd "$pcd" --fps 15 --global-map "$work/map1.bt" --start 1.0 0 0 --goal 2.0 0 0 --out "$work/plan6" --save-global-map "$work/plan6.bt"
  expect_exit 0 "predmap_plan --pcd from the default start, whose feet the camera does not see" "$plan" --pcd "$pcd" --poses "$pcd/poses.txt" --out "$work/plan8"
  expect_exit 2 "predmap_plan --poses with the wrong count" "$plan" --pcd "$pcd" --poses "$work/seq/poses.txt" --out "$work/plan9"
  check 'grep -q "has 2 poses for 18 PCD files" "$work/out.txt"' "the error names both counts"
  # With --pcd the start is checked against the last frame's grid (with --follow known only then).
  expect_exit 2 "predmap_plan --pcd from a start outside the grid" "$plan" --pcd "$pcd" --poses "$pcd/poses.txt" --start 9 0 0 --out "$work/plan9b"
  check 'grep -q -- "--start (9, 0) lies outside the maps. grid (x 0.5..4.5, y -2..2)" "$work/out.txt"' "the error names --start and the grid"
  check '[ -s "$work/plan6.bt" ]' "predmap_plan saves the map it extended"
  # Saved prediction maps: the plan on them is the plan on the recording itself.
  expect_exit 0 "predmap_process --save-maps" "$process" "$pcd" --poses "$pcd/poses.txt" --out "$work/saved" --save-maps
  check '[ -s "$work/saved/frame_0000/maps.bin" ] && [ -s "$work/saved/frame_0017/maps.bin" ]' "maps.bin written per frame"
  expect_exit 0 "predmap_plan --maps" "$plan" --maps "$work/saved/frame_0017/maps.bin" --out "$work/plan10"
  check 'diff <(sed -n "/footsteps/,\$p" "$work/plan8/plan.json") <(sed -n "/footsteps/,\$p" "$work/plan10/plan.json")' "the same footsteps as planned from the recording"
  head -c 5000 "$work/saved/frame_0017/maps.bin" > "$work/cut.bin"
  expect_exit 2 "predmap_plan --maps on a truncated file" "$plan" --maps "$work/cut.bin" --out "$work/plan11"
  check 'grep -q "cut.bin.*hash does not match" "$work/out.txt"' "the error names the file and the damage"
  expect_exit 2 "predmap_plan --maps with --pcd" "$plan" --maps "$work/cut.bin" --pcd "$pcd" --out "$work/plan12"
  expect_exit 2 "predmap_plan --maps with --global-map" "$plan" --maps "$work/cut.bin" --global-map "$work/map1.bt" --out "$work/plan13"
  # The docs/usage.md examples of predmap_plan, exactly as written there (run from the root).
  root=$(cd "$pcd/../.." && pwd)
  plan_abs=$(cd "$(dirname "$plan")" && pwd)/$(basename "$plan")
  grep -E '^build/apps/predmap_plan ' "$root/docs/usage.md" | sed 's/ *#.*$//' > "$work/plan_examples.txt"
  check '[ "$(wc -l < "$work/plan_examples.txt")" -ge 5 ]' "docs/usage.md has the predmap_plan examples"
  while read -r line; do
    cmd=${line#build/apps/predmap_plan }
    # shellcheck disable=SC2086
    (cd "$root" && eval "\"$plan_abs\" ${cmd//--out /--out $work/doc_}") >"$work/out.txt" 2>&1
    got=$?
    if [ "$got" = 0 ]; then echo "ok: docs example: predmap_plan $cmd"; else echo "FAIL: docs example (exit $got): predmap_plan $cmd"; tail -2 "$work/out.txt"; fail=1; fi
  done < "$work/plan_examples.txt"
  expect_exit 2 "predmap_plan --global-map needs --pcd" "$plan" --scenario gap --global-map "$work/map1.bt" --out "$work/plan7"
fi
exit $fail
