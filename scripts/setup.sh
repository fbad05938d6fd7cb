#!/usr/bin/env bash
# Installs every Debian 12 package doac needs to build, test and run.
# Idempotent: when everything is present it returns in about a second.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libtorch-dev libopenblas0-pthread libopenblas0-openmp
  libopencv-dev ffmpeg
  libexiv2-dev exiv2
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libxlsxwriter-dev python3-openpyxl
  python3-requests
  clang libclang-rt-14-dev
  gstreamer1.0-rtsp libgstrtspserver-1.0-dev gir1.2-gst-rtsp-server-1.0 python3-gi
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-plugins-ugly
  gstreamer1.0-libav gstreamer1.0-tools
  libcpp-httplib-dev chromium chromium-driver python3-selenium
  slurm-wlm munge jq
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# node-mavlink interoperability tests need Node.js and npm; a machine that
# already has them (from any source) keeps its own.
if ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup: all packages present"
