#!/bin/sh
# Installs the built tree to a scratch prefix, then builds and runs two downstream projects
# against it (tests/consumer/CMakeLists.txt):
#   1. find_package(hydrosteer COMPONENTS control sim): must load no SUNDIALS, NLopt, matio or
#      TBB package and its binary must not need their libraries (readelf NEEDED);
#   2. find_package(hydrosteer COMPONENTS rt hil comedi): the real-time runtime, the HIL link and
#      the DAQ backend; the same check (libsodium and comedilib are theirs, and expected);
#   3. find_package(hydrosteer) linking hydrosteer::hydrosteer (the full export): it does not
#      need libmatio either, and writing a .mat loads the prefix's matio plug-in
#      (<prefix>/<libdir>/hydrosteer/libhydrosteer_matio.so, found through the RUNPATH the
#      exported hydrosteer::io gives it), not the build tree's.
# Usage: run.sh BUILD_DIR SOURCE_DIR WORK_DIR [EXTRA_CXX_FLAGS]
set -eu
build=$1 source=$2 work=$3 flags=${4:-}
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
launcher=$(command -v ccache || true)
for kind in control_sim rt full; do
  case $kind in
    control_sim) components="control;sim" ;;
    rt) components="rt;hil;comedi" ;;
    full) components="" ;;
  esac
  cmake -S "$source" -B "$work/$kind" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$work/prefix" -DCONSUMER_COMPONENTS="$components" \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher} > "$work/$kind.configure.log"
  cmake --build "$work/$kind" > "$work/$kind.build.log"
  if [ "$kind" = full ]; then
    LD_DEBUG=files "$work/$kind/consumer" "$work/full.mat" 2> "$work/full.ld"
    test -s "$work/full.mat"
    test -s "$work/full.mat.sqlite"  # the campaign database: SQLite reached through io
    if ! grep -q "file=$work/prefix/.*/hydrosteer/libhydrosteer_matio.so" "$work/full.ld" &&
       ! grep -Eq "calling init: $work/prefix/[^ ]*/hydrosteer/libhydrosteer_matio.so" "$work/full.ld"; then
      echo "FAIL: the full consumer did not load the matio plug-in of $work/prefix:" >&2
      grep libhydrosteer_matio "$work/full.ld" >&2 || true
      exit 1
    fi
    if readelf -d "$work/full/consumer" | grep NEEDED | grep -i matio; then
      echo "FAIL: the full consumer needs libmatio (io should load it through the plug-in)" >&2
      exit 1
    fi
    echo "consumer test: full consumer wrote a .mat through $(grep -o "$work/prefix/[^ ]*libhydrosteer_matio.so" "$work/full.ld" | head -n 1)"
  else
    "$work/$kind/consumer"
  fi
done
for kind in control_sim rt; do
  needed=$(readelf -d "$work/$kind/consumer" | grep NEEDED)
  echo "$kind consumer NEEDED:"
  echo "$needed"
  if echo "$needed" | grep -Ei 'sundials|nlopt|matio|tbb|toml|sqlite'; then
    echo "FAIL: the $kind consumer needs a library of a higher component" >&2
    exit 1
  fi
  if grep -Eio '[^ ]*(sundials|nlopt|matio|tbb|toml|sqlite)[^ ]*' "$work/$kind/CMakeFiles/consumer.dir/link.txt"; then
    echo "FAIL: the $kind consumer's link line names a library of a higher component" >&2
    exit 1
  fi
  if [ "$kind" = rt ] && ! { echo "$needed" | grep -q sodium && echo "$needed" | grep -q comedi; }; then
    echo "FAIL: the rt consumer does not need libsodium and comedilib (hil, comedi not linked?)" >&2
    exit 1
  fi
  echo "consumer test: $kind links only $(echo "$needed" | sed 's/.*\[\(.*\)\]/\1/' | tr '\n' ' ')"
done
# The README's library example (examples/library): built against the prefix like any downstream
# project, run, and compared with the README (the program's text and its printed output).
repo=$(cd "$source/../.." && pwd)
cmake -S "$repo/examples/library" -B "$work/example" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher} > "$work/example.configure.log"
cmake --build "$work/example" > "$work/example.build.log"
"$work/example/my_rig" > "$work/example.out"
cat "$work/example.out"
/usr/bin/python3 "$repo/tests/consumer/check_readme_example.py" "$repo/README.md" "$repo" \
  "$work/example.out"
