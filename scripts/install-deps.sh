#!/usr/bin/env bash
# Installs every Debian 12 package microsim needs to build, test and run.
# Idempotent: apt-get skips what is already there. Run as root (or with sudo).
set -euo pipefail

packages=(
  # toolchain (glslangValidator checks every shader program in the build)
  build-essential cmake ninja-build pkg-config git glslang-tools
  clang-14 libclang-rt-14-dev llvm-14
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # volumes: NIfTI (niftiio + znz), DICOM (GDCM), gzip, PNG output
  libnifti2-dev libgdcm-dev zlib1g-dev libpng-dev
  # configuration files
  nlohmann-json3-dev libcli11-dev
  # rendering: GL 4.5 core through Mesa (llvmpipe without a GPU), GLFW windows, EGL headless
  libglfw3-dev libglm-dev libgl-dev libegl-dev libopengl-dev libgl1-mesa-dri libegl-mesa0 mesa-utils
  xvfb xauth
  # devices: HID, USB, GPIO, and umockdev to emulate hardware in tests
  libhidapi-dev libusb-1.0-0-dev libgpiod-dev umockdev libumockdev-dev
  # real data: a head MRI with label atlases, small 3D/4D NIfTI test files
  mricron-data python3-nibabel
  # config schemas (config/schema/) are checked against the shipped files in the tests
  python3-jsonschema
  # session recordings: HDF5 (and its tools: h5ls, h5clear); h5py reads them in the tests
  libhdf5-dev libimgui-dev hdf5-tools python3-h5py
  # training results: every session's row in an embedded SQLite database
  libsqlite3-dev
  # ... and a training centre's PostgreSQL server (the tests start a real one)
  libpqxx-dev postgresql
  # the instruments' sound: OpenAL Soft (its null backend plays into nothing in CI)
  libopenal-dev
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
