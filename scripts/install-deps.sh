#!/usr/bin/env bash
# Installs every build and run dependency of hydrosteer from Debian 12's packages.
# Idempotent: installs only what is missing. Needs root (or sudo) for apt-get.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ccache
  libeigen3-dev libcli11-dev libtomlplusplus-dev libfmt-dev nlohmann-json3-dev libmatio-dev
  libsundials-dev libtbb-dev libnlopt-dev libnlopt-cxx-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 libfuzzer-14-dev
  clang-format-14 clang-tidy-14  # scripts/check_format.sh (CI) and make tidy
  libsodium-dev libcomedi-dev
  libcivetweb-dev libjs-dygraphs  # the browser panel: HTTP + WebSocket server, the page's plots
  chromium chromium-driver python3-selenium  # the panel's browser test (headless Chromium)
  libsqlite3-dev sqlite3
  python3-numpy python3-scipy python3-matplotlib python3-dev pybind11-dev
  cmark cmark-gfm
  doxygen
  libopenmpi-dev openmpi-bin  # MPI campaigns (the plug-in and mpirun; docs/campaigns.md)
  libfftw3-dev                # frequency response (analysis) and identify: the FFT (private)
  libceres-dev                # identify: the least squares (Ceres Solver, private)
  octave octave-control       # the MATLAB-compatible client test of the exported models
)

# One dpkg-query call for the whole list (tens of ms): apt runs only when something is missing,
# so `make test` on a ready machine never touches apt or the network.
installed=$(dpkg-query -W -f='${Package} ${db:Status-Abbrev}\n' "${packages[@]}" 2>/dev/null || true)
missing=()
for p in "${packages[@]}"; do
  if [[ $'\n'"$installed"$'\n' != *$'\n'"$p ii "$'\n'* ]]; then  # "ii": installed
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
