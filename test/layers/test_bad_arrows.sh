#!/usr/bin/env bash
# check_include_arrows.cmake must reject each kind of offence.
# Usage: test_bad_arrows.sh CMAKE SCRIPT
set -u
cmake=$1 script=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/include/predmap/grid" "$work/include/predmap/io" "$work/include/predmap/sim"
echo '#include <Eigen/Core>' >"$work/include/predmap/grid/a.h"
echo '#include <predmap/grid/a.h>' >"$work/include/predmap/io/b.h"
cat >"$work/layers.txt" <<'END'
layer core 
layer io core
header core grid/a.h
header io io/b.h
END
run() {
  "$cmake" -DMANIFEST="$work/layers.txt" -DINCLUDE_DIR="$work/include" -P "$script" >"$work/out" 2>&1
}
expect_fail() {  # $1: what must be named
  if run; then echo "FAIL: accepted $2"; exit 1; fi
  grep -q "$1" "$work/out" || { echo "FAIL: did not name '$1' for $2"; cat "$work/out"; exit 1; }
}
run || { echo "FAIL: rejected good headers"; cat "$work/out"; exit 1; }
echo '#include <predmap/io/b.h>' >"$work/include/predmap/grid/a.h"
expect_fail "does not build on" "core including io"
echo '#include <pcl/point_cloud.h>' >"$work/include/predmap/grid/a.h"
expect_fail "links no PCL" "core including PCL"
echo '#include <octomap/OcTree.h>' >"$work/include/predmap/io/b.h"
expect_fail "OctoMap stays out" "OctoMap in a header"
echo '#include <Eigen/Core>' >"$work/include/predmap/grid/a.h"
echo '' >"$work/include/predmap/io/b.h"
echo '' >"$work/include/predmap/sim/c.h"
expect_fail "belongs to no layer" "an unlisted header"
echo "include arrows checker: ok"
