#!/usr/bin/env bash
# Installs predmap into a temporary prefix, then configures, builds and runs a tiny outside
# project that uses find_package(predmap) and predmap::predmap.
# Usage: test_consumer.sh BUILD_DIR CONSUMER_SOURCE_DIR
set -eu
build=$1 consumer=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j2 >/dev/null
"$work/build/consumer"
