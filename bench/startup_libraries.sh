#!/bin/sh
# How many shared libraries the hydrosteer programs load at start-up (bench/README.md, "Shared
# libraries at start-up"). For each program: the lines of `ldd` (every library, transitively,
# plus linux-vdso), its own NEEDED entries, and the libraries whose initialisers the dynamic
# loader ran during a real run (LD_DEBUG=libs, "calling init:", dlopen'ed ones included).
# Usage: bench/startup_libraries.sh [BUILD_DIR]   (BUILD_DIR defaults to build; run `ctest -R
# install.consumer` first for the consumer rows)
set -eu
build=${1:-build}
source=$(cd "$(dirname "$0")/.." && pwd)
cli=$build/bin/hydrosteer
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

row() {  # name binary command...
  name=$1 binary=$2
  shift 2
  inits=$(LD_DEBUG=libs "$@" 2>&1 >/dev/null | grep -c 'calling init:' || true)
  printf '| %s | %s | %s | %s |\n' "$name" "$(ldd "$binary" | wc -l)" \
    "$(readelf -d "$binary" | grep -c NEEDED)" "$inits"
}

echo "| program | ldd lines | NEEDED | loaded (LD_DEBUG init calls) |"
echo "|---|---|---|---|"
row "hydrosteer --help" "$cli" "$cli" --help
row "hydrosteer simulate (default: writes trace.mat)" "$cli" "$cli" simulate --out "$scratch/simulate"
if "$cli" simulate --help | grep -q -- --trace; then
  row "hydrosteer simulate --trace none" "$cli" "$cli" simulate --trace none --out "$scratch/none"
fi
row "hydrosteer run (sim backend, 1 s)" "$cli" "$cli" run \
  --config "$source/tests/rt/data/run_absmc_1s.toml" --out "$scratch/run"
row "rt_tests (links hydrosteer::rt)" "$build/bin/rt_tests" "$build/bin/rt_tests" \
  --gtest_filter='Supervisor*'
consumers=$build/tests/layering/consumer
for kind in control_sim rt full; do
  if [ -x "$consumers/$kind/consumer" ]; then
    row "installed consumer: $kind" "$consumers/$kind/consumer" "$consumers/$kind/consumer"
  fi
done
plugin=$build/lib/hydrosteer/libhydrosteer_matio.so
if [ -e "$plugin" ]; then
  echo
  echo "the matio plug-in (dlopen'ed on the first .mat) brings $(ldd "$plugin" | wc -l) ldd lines"
  echo "(libmatio, HDF5 and its network/crypto chain); the CLI links $(ldd "$cli" | grep -c matio) matio"
fi
