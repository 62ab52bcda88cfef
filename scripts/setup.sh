#!/usr/bin/env bash
# Installs every Debian package ibrac needs (idempotent: quick when all are present).
set -euo pipefail
PKGS=(
  build-essential cmake pkg-config ninja-build
  libvtk9-dev libvtk9-qt-dev
  libinsighttoolkit5-dev libgdcm-dev libgdcm-tools libfftw3-dev
  libopenimageio-dev openimageio-tools libopenexr-dev libjpeg-dev libgif-dev
  qtbase5-dev libqt5opengl5-dev libqt5charts5-dev
  zlib1g-dev libzstd-dev libpng-dev libavcodec-dev libavformat-dev libavutil-dev libswscale-dev ffmpeg
  libembree-dev libtbb-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libasio-dev libssl-dev
  xvfb xauth libgl1-mesa-dri libglx-mesa0
  libaom-dev libdav1d-dev libhwy-dev libjxl-dev libcharls-dev libcurl4-openssl-dev orthanc orthanc-dicomweb socat
  mricron-data python3-matplotlib openssl
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages present"
  exit 0
fi
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
