#!/usr/bin/env bash
# Builds the swatchd container image (deploy/Containerfile) with podman, here, without a registry:
# the Debian 12 base is made by debootstrap from the machine's own apt mirror and podman-imported
# once (kept as localhost/swatchd-base:bookworm; --new-base makes it again).
# Usage: nice -n 10 deploy/image.sh [--new-base] [--tag NAME] [extra `podman build` options]
# Needs: deploy/install-deps.sh --image (podman, buildah, runc, debootstrap).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
export CONTAINERS_CONF="$root/deploy/containers.conf"
base=localhost/swatchd-base:bookworm
tag=localhost/swatchd:latest
new_base=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --new-base) new_base=1 ;;
    --tag) tag="$2"; shift ;;
    *) extra+=("$1") ;;
  esac
  shift
done

# The first bookworm archive in the machine's apt sources (deb822 or one-line format).
apt_mirror() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk 'BEGIN{RS=""} /Suites:[^\n]*bookworm([ \n]|$)/ && !/debian-security/ {
           if (match($0, /URIs: *[^ \n]+/)) { u=substr($0, RSTART, RLENGTH); sub(/URIs: */, "", u); print u; exit } }' "$f"
  done
  { cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null || true; } |
    awk '$1 == "deb" && $0 ~ / bookworm / && $0 !~ /security/ { for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) { print $i; exit } }'
}

make_base() {
  local mirror f
  mirror=$(apt_mirror | sed -n 1p)
  [ -n "$mirror" ] || { echo "image: no bookworm mirror in /etc/apt/sources*" >&2; exit 1; }
  rootfs=$(mktemp -d /var/tmp/swatchd-rootfs.XXXXXX)
  trap 'rm -rf "$rootfs"' EXIT
  echo "image: debootstrap --variant=minbase bookworm from the machine's mirror"
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >/dev/null
  # The image's apt uses the machine's Debian sources (updates and security included).
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] && grep -q debian-archive-keyring "$f" || continue
    rm -f "$rootfs/etc/apt/sources.list"
    cp "$f" "$rootfs/etc/apt/sources.list.d/"
  done
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
  tar -C "$rootfs" -c . | podman import --change 'CMD ["/bin/bash"]' - "$base" >/dev/null
  rm -rf "$rootfs"
  echo "image: base $base imported"
}

if [ "$new_base" = 1 ] || ! podman image exists "$base"; then make_base; fi

start=$(date +%s)
# --format docker keeps HEALTHCHECK (the OCI format has no field for it); the build's RUN steps
# fetch packages, so they share the machine's network.
podman build --format docker --network host --build-arg BASE="$base" \
  -f "$root/deploy/Containerfile" -t "$tag" "${extra[@]}" "$root"
end=$(date +%s)
size=$(podman image inspect --format '{{.Size}}' "$tag")
echo "image: $tag built in $((end - start)) s, $((size / 1000000)) MB"
