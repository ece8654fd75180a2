#!/usr/bin/env bash
# The one place that lists and installs what swatchd needs on Debian 12 (bookworm).
# Used by the README commands, by .ci/run and by the container image (deploy/Containerfile).
#   install-deps.sh             the build set and the runtime set (the default)
#   install-deps.sh --runtime   only what the built binary needs to run (the image's last stage)
#   --bench      also what the benchmark reports need (the quality plot; wrk for bench_load.sh)
#   --browser    also what tests/browser/run.sh needs: Debian's chromium (playwright-core drives
#                it), and Node.js with npm unless the machine has them already
#   --fuzz       also clang-14 and its libFuzzer/sanitizer runtimes (tests/fuzz/)
#   --lint       also the C++ checks: clang-format-14 and clang-tidy-14 (deploy/check-format.sh,
#                deploy/lint.sh)
#   --manifests  Node.js with npm unless the machine has them (tests/manifests/run.sh)
#   --image      also what builds and tests the container image here (deploy/image.sh)
# Idempotent: packages already present are left alone; apt-get update runs only when something is missing.
set -euo pipefail

# What the built binary loads: its shared libraries (readelf -d build/swatchd), the Vulkan loader
# (dlopened) and lavapipe. Everything else it needs comes as their dependencies.
RUNTIME=(
  libvulkan1 mesa-vulkan-drivers                   # Vulkan loader, lavapipe
  libopenimageio2.4                                # EXR / HDR encode and decode, PNG decode
  libdeflate0                                      # PNG encode (deflate; server/image_io_png.cpp)
  libwebp7 libheif1                                # WebP and AVIF encode (server/image_io_webp.cpp, _avif.cpp)
  libcpp-httplib0.11                               # HTTP server and `swatchd health`'s client
  libssl3                                          # libcrypto: SHA-256 (result cache keys)
  libprometheus-cpp-core1.0                        # GET /metrics (registry, text format)
  libhiredis0.14                                   # the Redis job store (SWATCHD_REDIS_URL)
  libstdc++6
)
BUILD=(
  build-essential cmake pkg-config
  libvulkan-dev vulkan-tools                       # Vulkan headers (Vulkan-Hpp), vulkaninfo
  glslang-dev glslang-tools spirv-tools            # runtime GLSL -> SPIR-V (glslang library; its CMake config also needs glslang-tools)
  libtinygltf-dev libstb-dev                       # glTF parsing (header-only use, our own callbacks)
  libopenimageio-dev libdeflate-dev libwebp-dev libheif-dev
  libglm-dev nlohmann-json3-dev
  libcpp-httplib-dev                               # HTTP server (guarded: docs/threats.md, T8-T12)
  libssl-dev                                       # SHA-256 of the result cache's keys
  prometheus-cpp-dev                               # GET /metrics: only its core library is linked
  libhiredis-dev                                   # the Redis job store (server/redis_client.cpp)
  redis-server                                     # tests/server/redis_jobs_test.cpp: a real Redis on loopback
  libgtest-dev libbenchmark-dev
  curl ca-certificates                             # used by README examples and smoke tests
)
# podman/buildah with runc (deploy/containers.conf), netavark (+ iptables) for the published port, and
# debootstrap for the Debian base image.
IMAGE=(podman buildah runc netavark aardvark-dns iptables debootstrap)

PACKAGES=("${BUILD[@]}" "${RUNTIME[@]}")
for flag in "$@"; do
  if [ "$flag" = --runtime ]; then PACKAGES=("${RUNTIME[@]}"); fi
done
node_and_npm() { command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm); }
for flag in "$@"; do
  case "$flag" in
    --runtime) ;;
    --bench) PACKAGES+=(python3-matplotlib wrk) ;;
    --browser) PACKAGES+=(chromium); node_and_npm ;;
    --fuzz) PACKAGES+=(clang-14 libclang-rt-14-dev) ;;
    --lint) PACKAGES+=(clang-format-14 clang-tidy-14) ;;
    --manifests) node_and_npm ;;
    --image) PACKAGES+=("${IMAGE[@]}") ;;
    *) echo "install-deps: unknown flag $flag (known: --runtime, --bench, --browser, --fuzz, --lint, --manifests, --image)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
# Several engineers share a machine: wait for another apt run instead of failing on its lock.
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
  -o DPkg::Lock::Timeout=600 "${missing[@]}"
echo "install-deps: done"
