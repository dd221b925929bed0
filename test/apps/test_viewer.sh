#!/usr/bin/env bash
# predmap_openni_viewer without a camera: headless replays of the bundled sequence and of
# the real grabber recording, the no-device message, bad arguments, and a screenshot
# under Xvfb (where xvfb-run is installed) that must not be blank.
# Usage: test_viewer.sh PREDMAP_OPENNI_VIEWER PCD_DIR [sanitized]   (real data from
# PREDMAP_REAL_DATA; "sanitized" skips the memory check, sanitizers hold freed memory back)
set -u
viewer=$1 pcd=$2 sanitized=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Third-party libraries (OpenNI2, VTK, Mesa) leak at exit; that is not ours to report.
export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; else echo "ok: $2"; fi; }
run() {  # CODE DESCRIPTION COMMAND...: the exit status must be CODE (within 120 s)
  local code=$1 what=$2; shift 2
  timeout 120 "$@" >"$work/out.txt" 2>&1; local got=$?
  if [ "$got" != "$code" ]; then echo "FAIL: $what (exit $got, wanted $code)"; tail -5 "$work/out.txt"; fail=1;
  else echo "ok: $what"; fi
}

run 0 "headless replay of the bundled sequence" "$viewer" --replay "$pcd" --rate 15 --headless --out "$work/fig5" --save-global-map "$work/fig5.bt"
# (Any frame's line: under load, as with the sanitizers and ctest -j2, frame 1 may be dropped.)
check 'grep -Eq "^frame [0-9]+: .*fps, cycle .* ms, dropped [0-9]*, [0-9]* known cells, [0-9]* moving objects" "$work/out.txt"' "status line per frame"
check 'grep -q "^done: 18 frames processed" "$work/out.txt" || grep -Eq "^done: [0-9]+ frames processed, [1-9][0-9]* dropped" "$work/out.txt"' "every frame processed or counted as dropped"
check 'ls "$work/fig5"/predictions_*.png >/dev/null 2>&1 && ls "$work/fig5"/classes_*.png >/dev/null 2>&1' "PNGs written periodically"
check 'grep -Eq "^frame [0-9]+: .* [1-9][0-9]* moving objects" "$work/out.txt"' "the moving objects are tracked"
check '[ -s "$work/fig5.bt" ] && grep -q "global map (.* frames integrated) saved" "$work/out.txt"' "the online global map is saved at the end"
run 2 "a missing --global-map is the program's error" "$viewer" --replay "$pcd" --headless --global-map "$work/none.bt" --out "$work/nomap"
check 'grep -q "none.bt" "$work/out.txt"' "the error names the file"

# Planning in the viewer: a plan per cycle (on the planner's thread, from the robot's feet
# taken as given), a line each, plan PNGs; the last frame's plan at the end.
run 0 "headless replay with a goal" "$viewer" --replay "$pcd" --rate 15 --headless --goal 3.0 0 0 --png-every 5 --image-scale 2 --out "$work/plan"
png_width() { od -An -tu1 -j16 -N4 "$1" | awk '{print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4}'; }
check '[ "$(png_width "$(ls "$work/plan"/predictions_*.png | head -1)")" = 400 ] && [ "$(png_width "$(ls "$work/plan"/plan_*.png | head -1)")" = 400 ]' "--image-scale 2 draws 400 x 400 PNGs"
check 'grep -Eq "^plan for frame [0-9]+: found, [0-9]+ footsteps, cost [0-9.]+, [0-9]+ expansions, [0-9.]+ ms" "$work/out.txt"' "a plan line per planned cycle"
check '[ "$(grep -c "^plan for frame" "$work/out.txt")" -ge 3 ]' "plans follow the cycles ($(grep -c "^plan for frame" "$work/out.txt") plans)"
n=$(sed -n 's/^done: \([0-9]*\) frames processed.*/\1/p' "$work/out.txt")
# The last frame's outcome depends on how far the replay got when it was planned (fig5's
# ball may stop on the goal early on: "toward (x, y) (the goal: ... a predicted object is
# there ...): found, ..."), so the check is that it was planned, with a plan or a reason.
check 'grep "^plan for frame" "$work/out.txt" | tail -1 | grep -Eq "^plan for frame ${n:-x}: (found|none \(.+\)|toward \(.+\): (found|none))"' "the last frame (${n:-?}) planned at the end"
check 'ls "$work/plan"/plan_*.png >/dev/null 2>&1' "plan PNGs written"
run 2 "a goal outside the grid is an error" "$viewer" --replay "$pcd" --headless --goal 9 0 0 --out "$work/nogoal"
check 'grep -q -- "--goal (9, 0) lies outside the grid" "$work/out.txt"' "the error names --goal and the grid"

if [ -n "${PREDMAP_REAL_DATA:-}" ] && [ -d "$PREDMAP_REAL_DATA/pcl_grabber_sequence" ]; then
  run 0 "headless replay of the real grabber sequence (levelled)" "$viewer" --replay "$PREDMAP_REAL_DATA/pcl_grabber_sequence" --rate 4 --headless --out "$work/real"
  check 'grep -q "^done: 3 frames processed" "$work/out.txt"' "its 3 frames processed"
  # Its VIEWPOINT is the OpenNI grabber's display orientation, no pose: levelled, the
  # floor in front of the camera fills the grid's near part (taken as a pose, 7-26 cells).
  check 'grep "^frame 3:" "$work/out.txt" | grep -Eq " [0-9]{4,} known cells"' "levelled: thousands of known cells"
else
  echo "skip: PREDMAP_REAL_DATA/pcl_grabber_sequence absent"
fi

# No camera here (or one: then it runs a frame and stops). Never hangs.
timeout 60 "$viewer" --headless --frames 1 --timeout 10 --out "$work/live" >"$work/out.txt" 2>&1; got=$?
if [ "$got" = 2 ]; then
  check '[ "$(wc -l < "$work/out.txt")" = 1 ] && grep -q -- "--replay" "$work/out.txt"' "no device: one line that suggests --replay"
elif [ "$got" = 0 ]; then
  echo "ok: a device is connected; it ran"
else
  echo "FAIL: live source ended with $got"; cat "$work/out.txt"; fail=1
fi

# Load: a looped replay far faster than the pipeline. The mailbox keeps one frame, so the
# latency stays bounded, the extra frames are counted as dropped, and memory stays flat.
"$viewer" --replay "$pcd" --rate 1000 --loop --headless --timeout 8 --png-every 1000000 --out "$work/load" \
  >"$work/load.txt" 2>&1 &
pid=$!
sleep 3; rss1=$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || echo 0)
sleep 4; rss2=$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || echo 0)
wait $pid; got=$?
check '[ "$got" = 0 ]' "overloaded replay ends cleanly (exit $got)"
done_line=$(grep "^done:" "$work/load.txt")
echo "  $done_line; RSS $rss1 -> $rss2 KiB"
dropped=$(echo "$done_line" | sed -n 's/.* \([0-9]*\) dropped.*/\1/p')
latency=$(echo "$done_line" | sed -n 's/.*max latency \([0-9.]*\) ms.*/\1/p')
check '[ "${dropped:-0}" -gt 0 ]' "frames the pipeline cannot take are dropped and counted"
check 'awk -v l="${latency:-1e9}" "BEGIN { exit !(l < 1000) }"' "latency stays bounded (max ${latency:-?} ms < 1000)"
if [ -z "$sanitized" ]; then
  check '[ "$rss1" -gt 0 ] && [ $((rss2 - rss1)) -lt 10240 ]' "memory flat under load (grew $((rss2 - rss1)) KiB in 4 s)"
fi

run 2 "bad rate" "$viewer" --replay "$pcd" --rate 0 --headless
check 'grep -q -- "--rate" "$work/out.txt"' "the error names --rate"
run 2 "missing replay directory" "$viewer" --replay "$work/none" --headless
run 2 "unknown argument" "$viewer" --bogus
run 0 "--help" "$viewer" --help

if command -v xvfb-run >/dev/null; then
  run 0 "window under Xvfb with a screenshot" xvfb-run -a -s "-screen 0 1280x1024x24" "$viewer" --replay "$pcd" --screenshot "$work/shot.png"
  if command -v python3 >/dev/null; then
    check 'python3 - "$work/shot.png" <<"PY"
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
pos, idat, width = 8, b"", 0
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    if kind == b"IHDR": width = struct.unpack(">I", data[pos + 8:pos + 12])[0]
    if kind == b"IDAT": idat += data[pos + 8:pos + 8 + n]
    pos += 12 + n
raw = zlib.decompress(idat)
# A blank window is one colour: its filtered rows hold almost no distinct byte values.
assert width > 100 and len(set(raw)) > 64, len(set(raw))
PY' "the screenshot is not blank"
  else
    check '[ "$(stat -c %s "$work/shot.png")" -gt 20000 ]' "the screenshot is not blank (by size)"
  fi
else
  echo "skip: xvfb-run is not installed"
fi
exit $fail
