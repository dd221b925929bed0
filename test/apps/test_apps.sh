#!/usr/bin/env bash
# End-to-end test of the command-line programs: simulate, process, and bad input.
# Usage: test_apps.sh PREDMAP_SIM PREDMAP_PROCESS PCD_DIR
set -u
sim=$1 process=$2 pcd=$3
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
expect_exit 0 "predmap_process on the sequence" "$process" "$work/seq" --out "$work/out"
check '[ -s "$work/out/frame_0000/grid.pcd" ] && [ -s "$work/out/frame_0001/grid.png" ]' "grid.pcd and grid.png per frame"
check 'grep -q "known cells" "$work/out.txt"' "progress line names the known cells"

expect_exit 0 "predmap_process on the bundled pcd/ data" "$process" "$pcd" --out "$work/bundled"
check '[ -s "$work/bundled/frame_0000/grid.pcd" ]' "bundled frame processed"

# Bad input: one-line errors, exit code 2, nothing half-written.
expect_exit 2 "unknown scenario" "$sim" --scenario nope --frames 1 --out "$work/bad1"
check 'grep -q "nope" "$work/out.txt"' "error names the scenario"
check '[ ! -e "$work/bad1" ] && [ ! -e "$work/bad1.partial" ]' "no output for a failed run"
expect_exit 2 "frames <= 0" "$sim" --scenario fig5 --frames 0 --out "$work/bad2"
check 'grep -q -- "--frames = 0" "$work/out.txt"' "error names --frames"
expect_exit 2 "negative noise" "$sim" --scenario fig5 --frames 1 --noise -1 --out "$work/bad3"
check 'grep -q -- "--noise = -1" "$work/out.txt"' "error names --noise"
expect_exit 2 "unwritable out" "$sim" --scenario fig5 --frames 1 --out /proc/predmap_no
expect_exit 2 "existing non-empty out" "$sim" --scenario fig5 --frames 1 --out "$work/seq"
printf 'not a pcd file\n' > "$work/corrupt.pcd"
expect_exit 2 "corrupt PCD" "$process" "$work/corrupt.pcd" --out "$work/bad4"
check 'grep -q "corrupt.pcd" "$work/out.txt"' "error names the file"
expect_exit 2 "missing input" "$process" "$work/none.pcd" --out "$work/bad5"
expect_exit 2 "resolution <= 0" "$process" "$work/seq" --resolution 0 --out "$work/bad6"
check 'grep -q "resolution = 0" "$work/out.txt"' "error names the resolution"
expect_exit 2 "absurd grid" "$process" "$work/seq" --rows 100000 --cols 100000 --out "$work/bad7"
expect_exit 0 "--help" "$process" --help
expect_exit 0 "predmap_sim --help" "$sim" --help
check 'grep -q "ground_truth.json" "$work/out.txt"' "help documents the outputs"
exit $fail
