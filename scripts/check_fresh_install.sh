#!/bin/sh
# The issue 13 check, by hand (too slow for CI: a full build): a fresh `git clone` of this
# repository's HEAD into a scratch directory, `make install PREFIX=<scratch>/prefix` there (the
# library, CLI, scripts and Python module; tests and benchmarks not built), then, from that
# prefix alone, tests/install/run.sh's checks: the installed `hydrosteer reproduce --quick`
# runs its installed report script, and /usr/bin/python3 with
# PYTHONPATH=<prefix>/lib/python3.X/dist-packages imports hydrosteer and runs a scenario.
# Usage: scripts/check_fresh_install.sh [WORK_DIR]   (default: a new mktemp -d; kept afterwards)
set -eu
repo=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
work=${1:-$(mktemp -d /tmp/hydrosteer_fresh_install.XXXXXX)}
rm -rf "$work/src" "$work/prefix"
mkdir -p "$work"
start=$(date +%s)
git clone --quiet "$repo" "$work/src"
echo "check_fresh_install: cloned $(git -C "$work/src" rev-parse HEAD) into $work/src"
make -C "$work/src" install PREFIX="$work/prefix" JOBS="${JOBS:-2}" \
  CMAKE_FLAGS="-DHYDROSTEER_BUILD_TESTS=OFF -DHYDROSTEER_BUILD_BENCH=OFF" > "$work/make_install.log" 2>&1 ||
  { tail -n 30 "$work/make_install.log"; echo "check_fresh_install: make install FAILED" >&2; exit 1; }
echo "check_fresh_install: make install PREFIX=$work/prefix done ($(($(date +%s) - start)) s)"
sh "$work/src/tests/install/run.sh" - "$work" 1
echo "check_fresh_install: OK in $(($(date +%s) - start)) s (work dir $work)"
