#!/usr/bin/env bash
# Installs the Debian 12 packages MesoGraph needs to build, test and run.
# Idempotent and quick when everything is present: apt is only touched for missing packages.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  qt6-base-dev qt6-qpa-plugins libqt6opengl6-dev libgl-dev libegl-dev libgl1-mesa-dri
  libxkbcommon-x11-0 fonts-dejavu-core
  libglm-dev libopenexr-dev libimath-dev libeigen3-dev libosd-dev libopencolorio-dev
  libfftw3-dev libpng-dev libjpeg-dev libbenchmark-dev
  xvfb xauth
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
