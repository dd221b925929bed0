#!/usr/bin/env bash
# No input crashes or hangs any program (issue 15): hostile PCD files, cut files, FIFOs and
# directories named *.pcd through predmap_process, predmap_plan and the viewer's replay;
# out-of-range and malformed options for all four programs; outputs that stay valid when a
# run fails; bad frames in a sequence skipped and counted. Each case must end within 20 s
# with exit 2 (or a counted skip), never a signal, and say in one line what was wrong.
# Usage: test_bad_input.sh PREDMAP_PROCESS PREDMAP_PLAN PREDMAP_SIM PREDMAP_OPENNI_VIEWER PCD_DIR
set -u
process=$1 plan=$2 sim=$3 viewer=$4 pcd=$5
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0"  # VTK / OpenNI leak at exit in the viewer
fail=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }
# expect CODE DESCRIPTION PATTERN COMMAND...: exit CODE within 20 s, stderr+stdout match PATTERN
expect() {
  local code=$1 what=$2 pattern=$3; shift 3
  timeout 20 "$@" >"$work/out.txt" 2>&1; local got=$?
  if [ "$got" = 124 ]; then bad "$what: hung (killed after 20 s)"; return; fi
  if [ "$got" -ge 128 ]; then bad "$what: died on signal $((got - 128))"; tail -3 "$work/out.txt"; return; fi
  if [ "$got" != "$code" ]; then bad "$what: exit $got, wanted $code"; tail -3 "$work/out.txt"; return; fi
  if ! grep -q -- "$pattern" "$work/out.txt"; then bad "$what: output lacks '$pattern'"; tail -3 "$work/out.txt"; return; fi
  ok "$what"
}
# one_line CODE DESCRIPTION PATTERN COMMAND...: as expect, and the output is exactly one line
one_line() {
  expect "$@"
  [ "$(wc -l <"$work/out.txt")" = 1 ] || bad "$2: more than one line of output"
}

# ---- hostile PCD files ----
hdr() {  # FIELDS SIZE TYPE COUNT WIDTH HEIGHT POINTS DATA [VIEWPOINT]
  printf '# .PCD v0.7\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %s\nHEIGHT %s\nVIEWPOINT %s\nPOINTS %s\nDATA %s\n' \
    "$1" "$2" "$3" "$4" "$5" "$6" "${9:-0 0 0 1 0 0 0}" "$7" "$8"
}
d=$work/pcd
mkdir -p "$d"
{ hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 2 binary_compressed; printf '\0\0\0\0\0\0\0\0'; } >"$d/compressed_zero.pcd"
{ hdr "x y z" "4 4 4" "F F F" "1 1 1" 320 240 76800 binary_compressed; printf '\x0a\0\0\0\xf0\xff\xff\xffaaaaaaaaaa'; } >"$d/compressed_huge.pcd"
hdr "x y z" "4 4 4" "F F F" "-1 1 1" 2 1 2 binary >"$d/count_negative.pcd"
hdr "x y z" "4 4 4" "F F F" "1000000 1 1" 2 1 2 binary >"$d/count_huge.pcd"
hdr "x y z" "-4 4 4" "F F F" "1 1 1" 2 1 2 binary >"$d/size_negative.pcd"
hdr "x y z" "1000000 4 4" "F F F" "1 1 1" 2 1 2 binary >"$d/size_huge.pcd"
hdr "x y z" "3 4 4" "F F F" "1 1 1" 2 1 2 ascii >"$d/size_3.pcd"
hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 4294967295 binary >"$d/points_max.pcd"
hdr "x y z" "4 4 4" "F F F" "1 1 1" 4294967295 1 4294967295 binary >"$d/width_max.pcd"
hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 -1 binary >"$d/points_negative.pcd"
{ hdr "x y z" "4 4 4" "I F F" "1 1 1" 2 1 2 ascii; printf '1 2 3\n4 5 6\n'; } >"$d/type_int.pcd"
{ hdr "x y z" "4 4 4" "F U F" "1 1 1" 2 1 2 ascii; printf '1 2 3\n4 5 6\n'; } >"$d/type_unsigned.pcd"
{ hdr "x y z" "4 4 4" "F F Q" "1 1 1" 2 1 2 ascii; printf '1 2 3\n4 5 6\n'; } >"$d/type_unknown.pcd"
{ hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 2 ascii; printf 'garbage here now\n4 5 6\n'; } >"$d/ascii_garbage.pcd"
{ hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 2 ascii; printf '1 2 3\n4 5\n'; } >"$d/ascii_short_line.pcd"
{ hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 2 ascii "0 0 0 0 0 0 0"; printf '1 2 3\n4 5 6\n'; } >"$d/zero_quaternion.pcd"
{ hdr "x y z" "4 4 4" "F F F" "1 1 1" 2 1 2 binary; printf '0123456789abcdef'; } >"$d/data_short.pcd"
{ hdr "x y x" "4 4 4" "F F F" "1 1 1" 2 1 2 ascii; printf '1 2 3\n4 5 6\n'; } >"$d/duplicate_x.pcd"
{ hdr "x y w" "4 4 4" "F F F" "1 1 1" 2 1 2 ascii; printf '1 2 3\n4 5 6\n'; } >"$d/missing_z.pcd"
printf 'not a pcd file\n' >"$d/text.pcd"
for n in 1 10 50 400 5000; do head -c $n "$pcd/cloud_0000.pcd" >"$d/cut_$n.pcd"; done
mkfifo "$d/fifo.pcd"
mkdir "$d/directory.pcd"
# Each case is its own run of predmap_process: exit 2, one line naming the file.
for f in "$d"/*.pcd; do
  name=$(basename "$f")
  one_line 2 "predmap_process rejects $name" "$name" "$process" "$f" --out "$work/o_$name"
done
grep -q "SIZE" <(timeout 20 "$process" "$d/size_huge.pcd" --out "$work/o" 2>&1) && ok "the error names the field (SIZE)" ||
  bad "the SIZE error does not name SIZE"
# predmap_plan on a directory of only bad files: an error, never a crash.
mkdir -p "$work/plan_bad"
cp "$d/compressed_zero.pcd" "$d/count_negative.pcd" "$d/size_negative.pcd" "$d/cut_50.pcd" "$work/plan_bad/"
expect 2 "predmap_plan on a directory of bad PCDs" "could be processed" "$plan" --pcd "$work/plan_bad" --out "$work/p"
# A sequence with one bad frame among good ones: skipped and counted, the rest processed.
seq=$work/seq
mkdir -p "$seq"
cp "$pcd/cloud_0000.pcd" "$seq/a.pcd"; cp "$d/cut_5000.pcd" "$seq/b.pcd"; cp "$pcd/cloud_0001.pcd" "$seq/c.pcd"
expect 0 "predmap_process skips a bad frame in a sequence" "skipped" "$process" "$seq" --fps 15 --out "$work/skip"
if command -v python3 >/dev/null; then
  python3 -c "
import json,sys
s=json.load(open(sys.argv[1]))
assert s['complete'] and len(s['frames'])==2 and len(s['skipped'])==1 and s['skipped'][0]['file']=='b.pcd', s
" "$work/skip/summary.json" && ok "summary.json lists the skipped frame" || bad "summary.json of the skipping run"
fi
expect 2 "--stop-on-bad-frame stops at it" "b.pcd" "$process" "$seq" --fps 15 --stop-on-bad-frame --out "$work/stop"
if command -v python3 >/dev/null; then
  python3 -c "
import json,sys
s=json.load(open(sys.argv[1]))
assert not s['complete'] and 'b.pcd' in s['error'] and len(s['frames'])==1, s
" "$work/stop/summary.json" && ok "summary.json stays valid after a failed run" || bad "summary.json after a failed run"
fi
check_no_tmp() { ! find "$1" -name '.tmp*' | grep -q .; }
check_no_tmp "$work/stop" && ok "no temporary files left" || bad "temporary files left in the output"
# (exit 0 with a plan or 1 without one: here only the skip is tested)
timeout 20 "$plan" --pcd "$seq" --fps 15 --out "$work/p2" >"$work/out.txt" 2>&1; got=$?
if [ "$got" -le 1 ] && grep -q "frame skipped: .*b.pcd" "$work/out.txt" && grep -q "1 of 3 frames skipped" "$work/out.txt"; then
  ok "predmap_plan skips a bad frame and counts it"
else
  bad "predmap_plan with a bad frame (exit $got)"; tail -3 "$work/out.txt"
fi

# ---- the viewer's replay: bad files skipped and counted, never a stall ----
rep=$work/replay
mkdir -p "$rep"
cp "$pcd/cloud_0000.pcd" "$rep/a.pcd"; cp "$d/text.pcd" "$rep/b.pcd"; cp "$d/cut_10.pcd" "$rep/c.pcd"
cp "$d/compressed_zero.pcd" "$rep/d.pcd"; mkfifo "$rep/e.pcd"; mkdir "$rep/f.pcd"; cp "$pcd/cloud_0001.pcd" "$rep/g.pcd"
expect 0 "viewer replay with bad files among good ones" "done: 2 frames processed, .*5 unreadable" \
  "$viewer" --replay "$rep" --rate 30 --headless --out "$work/v"
expect 2 "viewer replay --stop-on-bad-frame" "b.pcd" "$viewer" --replay "$rep" --rate 30 --headless --stop-on-bad-frame --out "$work/v"
one_line 2 "viewer window mode without a display" "DISPLAY" env -u DISPLAY "$viewer" --replay "$pcd"

# ---- options: malformed, out of range, unknown ----
p_opts=("--resolution 1e-7" "--resolution 1e-30" "--fps 1e-30" "--fps nan" "--fps inf" "--fps 1e400" "--fps 5x"
        "--rows 1.5" "--rows 1e20" "--maps -1" "--inflation 1e9" "--min-planar-cells abc" "--bogus"
        "--image-scale 0" "--image-scale 17" "--image-scale 2.5")
for opt in "${p_opts[@]}"; do
  # shellcheck disable=SC2086
  one_line 2 "predmap_process $opt" "${opt%% *}" "$process" "$pcd" $opt --out "$work/x"
done
one_line 2 "predmap_process --poses DIR" "not a regular file" "$process" "$pcd" --poses "$pcd" --out "$work/x"
one_line 2 "predmap_process inflation too many cells" "cells" "$process" "$pcd" --resolution 0.001 --inflation 1 --out "$work/x"
l_opts=("--observe 1e9" "--seed -1" "--seed 1e30" "--seed 1.5" "--budget nan" "--fps 0" "--bogus")
for opt in "${l_opts[@]}"; do
  # shellcheck disable=SC2086
  one_line 2 "predmap_plan $opt" "${opt%% *}" "$plan" --scenario gap $opt --out "$work/x"
done
one_line 2 "predmap_plan --start with too few values" "--start" "$plan" --scenario gap --start 1 2 --out "$work/x"
s_opts=("--frames abc" "--frames 1e20" "--seed x" "--fps 0" "--dropout 1" "--bogus")
for opt in "${s_opts[@]}"; do
  # shellcheck disable=SC2086
  one_line 2 "predmap_sim $opt" "${opt%% *}" "$sim" --scenario fig5 --frames 1 $opt --out "$work/s"
done
v_opts=("--rate 1e-30" "--frames 1e20" "--png-every 1e20" "--timeout -1" "--pitch 1e9" "--bogus")
for opt in "${v_opts[@]}"; do
  # shellcheck disable=SC2086
  one_line 2 "viewer $opt" "${opt%% *}" "$viewer" --replay "$pcd" --headless $opt
done
exit $fail
