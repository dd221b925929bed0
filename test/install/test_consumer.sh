#!/usr/bin/env bash
# Installs predmap into a temporary prefix, then configures, builds and runs two tiny outside
# projects: one with find_package(predmap) and predmap::predmap, one with
# find_package(predmap COMPONENTS core) and predmap::core alone (a planner-only user, whose
# program must not load PCL or OctoMap).
# Usage: test_consumer.sh BUILD_DIR CONSUMER_SOURCE_DIR CORE_CONSUMER_SOURCE_DIR
set -eu
build=$1 consumer=$2 core_consumer=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
configure() { cmake -S "$1" -B "$2" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null; }
configure "$consumer" "$work/build"
cmake --build "$work/build" -j2 >/dev/null
"$work/build/consumer"
configure "$core_consumer" "$work/core"
cmake --build "$work/core" -j2 >/dev/null
if ldd "$work/core/consumer_core" | grep -E "libpcl|liboctomap"; then
  echo "test_consumer.sh: the core consumer links PCL or OctoMap (above)" >&2
  exit 1
fi
"$work/core/consumer_core"
