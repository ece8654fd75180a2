#!/usr/bin/env bash
# Runs the swatchd image (deploy/image.sh builds it) as a cluster would: read-only root, a CPU
# quota, no capabilities, no new privileges. Then checks it from outside the container:
# /readyz answers 200, a posted glTF comes back as a PNG, the image's HEALTHCHECK
# (`swatchd health`) passes, the process is not root, LP_NUM_THREADS followed the quota, and
# SIGTERM ends it with exit 0. Prints "ready after S s" (from `podman run` to the first 200).
# Usage: deploy/image-test.sh [--tag NAME] [--cpus N]   (N whole, default 1)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
export CONTAINERS_CONF="$root/deploy/containers.conf"
tag=localhost/swatchd:latest
cpus=1
while [ $# -gt 0 ]; do
  case "$1" in
    --tag) tag="$2"; shift ;;
    --cpus) cpus="$2"; shift ;;
    *) echo "image-test: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
name="swatchd-image-test-$$"
work=$(mktemp -d)
trap 'podman rm -f "$name" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
fail() {
  echo "image-test: FAIL: $*" >&2
  podman logs "$name" 2>&1 | tail -n 20 | sed 's/^/  container: /' >&2 || true
  exit 1
}
now() { date +%s.%N; }

# Podman schedules periodic health checks with systemd timers, which our machines lack: it logs
# "unable to get systemd connection" and goes on; `podman healthcheck run` below runs the image's
# HEALTHCHECK once all the same.
start=$(now)
podman run -d --name "$name" --read-only --tmpfs /tmp --cap-drop ALL \
  --security-opt no-new-privileges --cpus "$cpus" -p 127.0.0.1::8080 "$tag" >/dev/null
addr=$(podman port "$name" 8080/tcp)
[ -n "$addr" ] || fail "no published port"
ready=""
for _ in $(seq 1 1200); do
  if curl -fsS -o /dev/null --max-time 1 "http://$addr/readyz" 2>/dev/null; then ready=$(now); break; fi
  [ "$(podman inspect -f '{{.State.Running}}' "$name")" = true ] || fail "the container exited"
  sleep 0.1
done
[ -n "$ready" ] || fail "/readyz not 200 within 120 s"
ready_s=$(awk -v a="$start" -v b="$ready" 'BEGIN { printf "%.1f", b - a }')

# A first request: two materials, two IORs, 64 px.
status=$(curl -sS -o "$work/sheet.png" -w '%{http_code} %{content_type}' --max-time 120 \
  -H 'Content-Type: model/gltf+json' \
  --data '{"asset":{"version":"2.0"},"materials":[
    {"name":"gold","pbrMetallicRoughness":{"baseColorFactor":[1,0.77,0.34,1],"metallicFactor":1,"roughnessFactor":0.3}},
    {"name":"red","pbrMetallicRoughness":{"baseColorFactor":[0.8,0.05,0.05,1],"metallicFactor":0,"roughnessFactor":0.5}}]}' \
  "http://$addr/v1/swatches?ior=1.0,1.5&size=64")
[ "$status" = "200 image/png" ] || fail "POST /v1/swatches answered $status"
[ "$(head -c 8 "$work/sheet.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
  fail "the answer is not a PNG"
# Not a blank 200: the centre of the gold swatch (top left) is yellow, of the red one (below) red.
python3 - "$work/sheet.png" <<'PY' || fail "the swatches are not gold and red"
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
pos, idat, ihdr = 8, b"", None
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR": ihdr = struct.unpack(">IIBBBBB", body)
    if kind == b"IDAT": idat += body
    pos += 12 + n
w, h, depth, colour, _, _, interlace = ihdr
assert depth == 8 and colour in (2, 6) and interlace == 0, ihdr
bpp = 4 if colour == 6 else 3
raw, rows, prev = zlib.decompress(idat), [], bytearray(w * bpp)
for y in range(h):
    f, line = raw[y * (w * bpp + 1)], bytearray(raw[y * (w * bpp + 1) + 1:(y + 1) * (w * bpp + 1)])
    for i in range(len(line)):
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        p = a + b - c
        pred = [0, a, b, (a + b) // 2, a if abs(p - a) <= min(abs(p - b), abs(p - c)) else b if abs(p - b) <= abs(p - c) else c][f]
        line[i] = (line[i] + pred) & 255
    rows.append(line)
    prev = line
px = lambda x, y: tuple(rows[y][x * bpp:x * bpp + 3])
gold, red = px(w // 4, h // 4), px(w // 4, 3 * h // 4)
print(f"image-test: {w}x{h} sheet, gold centre {gold}, red centre {red}")
assert gold[0] > 80 and gold[1] > 0.6 * gold[0] and gold[2] < 0.7 * gold[0], gold
assert red[0] > 100 and max(red[1], red[2]) < red[0] / 3, red
PY
echo "image-test: POST /v1/swatches -> 200 image/png, $(stat -c %s "$work/sheet.png") bytes"

curl -fsS "http://$addr/readyz" | grep -q '"ready"' || fail "/readyz body"
podman healthcheck run "$name" >/dev/null || fail "HEALTHCHECK (swatchd health) failed"
echo "image-test: /readyz 200, HEALTHCHECK healthy"

pid=$(podman inspect -f '{{.State.Pid}}' "$name")
uid=$(awk '/^Uid:/ { print $2 }' "/proc/$pid/status")
[ -n "$uid" ] && [ "$uid" != 0 ] || fail "the server runs as uid '$uid'"
echo "image-test: server process uid $uid"

quota_line=$(podman logs "$name" 2>&1 | grep 'CPU quota' || true)
echo "image-test: ${quota_line#swatchd: }"
case "$quota_line" in
  *"LP_NUM_THREADS=$cpus,"*) ;;
  *) fail "LP_NUM_THREADS did not follow --cpus $cpus" ;;
esac

podman stop -t 30 "$name" >/dev/null
code=$(podman inspect -f '{{.State.ExitCode}}' "$name")
[ "$code" = 0 ] || fail "exit code $code after SIGTERM"
echo "image-test: SIGTERM -> exit 0"
echo "image-test: ready after $ready_s s"
echo "image-test: all checks passed"
