#!/bin/sh
# Installs a Vantage build tree into a temporary prefix and builds and runs the consumer
# project against it (tests/package/CMakeLists.txt).
# Usage: package_test.sh BUILD_DIR CONSUMER_DIR SOURCE_DIR CXX [EXE_LINKER_FLAGS]
set -eu
build=$1
consumer=$2
source=$3
cxx=$4
link_flags=${5:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage-package-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
step() {
  log="$work/$1.log"
  shift
  if ! "$@" >"$log" 2>&1; then
    cat "$log"
    echo "package_test: failed: $*" >&2
    exit 1
  fi
}
step install cmake --install "$build" --prefix "$work/prefix"
step configure cmake -S "$consumer" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_EXE_LINKER_FLAGS="$link_flags"
step build cmake --build "$work/build" -j 1
# The headers must come from the prefix, not from the source tree the package was built from.
if grep -q -- "$source" "$work/build/CMakeFiles/vantage_consumer.dir/flags.make"; then
  cat "$work/build/CMakeFiles/vantage_consumer.dir/flags.make"
  echo "package_test: the consumer's flags name the source tree $source" >&2
  exit 1
fi
for binary in vantage vantage-fly; do
  if [ ! -x "$work/prefix/bin/$binary" ]; then
    echo "package_test: $binary was not installed into bin/" >&2
    exit 1
  fi
done
"$work/build/vantage_consumer"
