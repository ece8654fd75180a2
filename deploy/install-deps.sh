#!/usr/bin/env bash
# The one place that installs what swatchd needs on Debian 12 (bookworm).
# Used by the README commands, by .ci/run and (later) by the container image.
# Idempotent: packages already present are left alone; apt-get update runs only when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-tools    # Vulkan loader + headers (Vulkan-Hpp), lavapipe, vulkaninfo
  glslang-dev glslang-tools spirv-tools            # runtime GLSL -> SPIR-V (glslang library; its CMake config also needs glslang-tools)
  libtinygltf-dev libstb-dev                       # glTF parsing (header-only use, our own callbacks)
  libopenimageio-dev                               # PNG / EXR / HDR encode and decode
  libglm-dev nlohmann-json3-dev
  libcpp-httplib-dev                               # HTTP server (guarded: docs/threats.md, T8-T12)
  libgtest-dev libbenchmark-dev
  curl ca-certificates                             # used by README examples and smoke tests
)
# `--bench`: also what the benchmark reports need (the quality plot).
# `--browser`: also what tests/browser/run.sh needs: Debian's chromium (playwright-core drives it),
# and Node.js with npm unless the machine has them already.
# `--fuzz`: also clang-14 and its libFuzzer/sanitizer runtimes (tests/fuzz/).
for flag in "$@"; do
  case "$flag" in
    --bench) PACKAGES+=(python3-matplotlib) ;;
    --browser)
      PACKAGES+=(chromium)
      command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)
      ;;
    --fuzz) PACKAGES+=(clang-14 libclang-rt-14-dev) ;;
    *) echo "install-deps: unknown flag $flag (known: --bench, --browser, --fuzz)" >&2; exit 2 ;;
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
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
