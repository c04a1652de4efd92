#!/usr/bin/env bash
# Install the Debian packages spraybed needs to build, test and run.
# Idempotent and quiet when everything is present.  Run as root (or with sudo).
set -euo pipefail
pkgs=(build-essential cmake pkg-config petsc-dev libhdf5-openmpi-dev libconfig-dev
      libudunits2-dev libgsl-dev libplplot-dev libcmocka-dev openmpi-bin zlib1g-dev python3
      plplot-driver-cairo
      # the tests that open the outputs where users look: tests/cli/track_pandas.sh
      # (pandas, h5py), tests/cli/paraview.sh, report_browser.sh
      python3-pandas python3-h5py paraview python3-paraview chromium)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
