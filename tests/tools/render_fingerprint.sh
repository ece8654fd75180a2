#!/usr/bin/env bash
# Renders a fixed set of requests with one swatchd binary and prints "sha256  name" per image.
# Behaviour-preserving changes (refactors) must print the same list before and after:
#   tests/tools/render_fingerprint.sh OLD/swatchd > old.txt
#   tests/tools/render_fingerprint.sh NEW/swatchd > new.txt && diff old.txt new.txt
# or both at once: tests/tools/render_fingerprint.sh --compare OLD/swatchd NEW/swatchd
set -euo pipefail

if [ "${1:-}" = "--compare" ]; then
  [ $# -eq 3 ] || { echo "usage: $0 --compare OLD_BINARY NEW_BINARY" >&2; exit 2; }
  old=$(mktemp) new=$(mktemp)
  trap 'rm -f "$old" "$new"' EXIT
  "$0" "$2" > "$old"
  "$0" "$3" > "$new"
  if diff "$old" "$new"; then
    echo "bit-identical: $(wc -l < "$new") images"
  else
    echo "DIFFERENT images (above)" >&2
    exit 1
  fi
  exit 0
fi

bin=$(realpath "${1:?usage: $0 SWATCHD_BINARY | --compare OLD NEW}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export MESA_SHADER_CACHE_DISABLE=true

# A 4x4 RGBA checker PNG as a data: uri, for the textured material.
png_b64=$(python3 - <<'PY'
import base64, struct, zlib
w = h = 4
rows = b"".join(b"\0" + b"".join((b"\xff\x20\x20\xff" if (x + y) % 2 else b"\x20\x20\xff\xff") for x in range(w)) for y in range(h))
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")
print(base64.b64encode(png).decode())
PY
)

cat > "$work/panel.gltf" <<JSON
{"asset":{"version":"2.0"},
 "extensionsUsed":["KHR_materials_ior","KHR_materials_specular","KHR_materials_transmission","KHR_materials_volume",
   "KHR_materials_dispersion","KHR_materials_clearcoat","KHR_materials_sheen","KHR_materials_iridescence",
   "KHR_materials_emissive_strength","KHR_texture_transform"],
 "images":[{"uri":"data:image/png;base64,${png_b64}"}],
 "samplers":[{"magFilter":9728,"minFilter":9984,"wrapS":33648,"wrapT":10497}],
 "textures":[{"source":0,"sampler":0}],
 "materials":[
  {"name":"plain","pbrMetallicRoughness":{"baseColorFactor":[0.8,0.8,0.8,1],"metallicFactor":0,"roughnessFactor":0.2}},
  {"name":"gold","pbrMetallicRoughness":{"baseColorFactor":[1,0.77,0.34,1],"metallicFactor":1,"roughnessFactor":0.3}},
  {"name":"mirror","pbrMetallicRoughness":{"baseColorFactor":[0.95,0.95,0.95,1],"metallicFactor":1,"roughnessFactor":0}},
  {"name":"specular","pbrMetallicRoughness":{"baseColorFactor":[0.1,0.3,0.6,1],"metallicFactor":0,"roughnessFactor":0.5},
   "extensions":{"KHR_materials_ior":{"ior":1.8},"KHR_materials_specular":{"specularFactor":0.7,"specularColorFactor":[1,0.5,0.5]}}},
  {"name":"glass","pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0},
   "extensions":{"KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"thicknessFactor":1,"attenuationColor":[0.9,0.7,0.5],"attenuationDistance":2}}},
  {"name":"rough thin glass","pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0.4},
   "extensions":{"KHR_materials_transmission":{"transmissionFactor":0.9}}},
  {"name":"dispersive","pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0},
   "extensions":{"KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"thicknessFactor":1},"KHR_materials_dispersion":{"dispersion":5}}},
  {"name":"coat","pbrMetallicRoughness":{"baseColorFactor":[0.6,0.05,0.05,1],"metallicFactor":0,"roughnessFactor":0.6},
   "extensions":{"KHR_materials_clearcoat":{"clearcoatFactor":1,"clearcoatRoughnessFactor":0.1}}},
  {"name":"sheen","pbrMetallicRoughness":{"baseColorFactor":[0.2,0.2,0.5,1],"metallicFactor":0,"roughnessFactor":0.8},
   "extensions":{"KHR_materials_sheen":{"sheenColorFactor":[1,0.8,0.9],"sheenRoughnessFactor":0.4}}},
  {"name":"film","pbrMetallicRoughness":{"baseColorFactor":[0.1,0.1,0.1,1],"metallicFactor":1,"roughnessFactor":0.15},
   "extensions":{"KHR_materials_iridescence":{"iridescenceFactor":1,"iridescenceIor":1.3,"iridescenceThicknessMaximum":500}}},
  {"name":"emissive","emissiveFactor":[1,0.5,0.1],"pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0.5},
   "extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":2}}},
  {"name":"textured","pbrMetallicRoughness":{"baseColorTexture":{"index":0,
     "extensions":{"KHR_texture_transform":{"scale":[3,2],"rotation":0.3}}},"metallicFactor":0,"roughnessFactor":0.35}}
 ]}
JSON

# sha256 of a file; for EXR the capDate header value (the time of writing, which OIIO adds
# unless the spec sets it) is blanked first, and a PNG is hashed by its header and unfiltered
# pixels (its row filters and deflate level are the encoder's choice, png_compression), so only
# what was rendered is compared.
digest() {
  case "$1" in
    *.png) python3 -c 'import struct,sys,zlib,hashlib
d=open(sys.argv[1],"rb").read(); pos=8; ihdr=b""; idat=b""
while pos < len(d):
    n,t=struct.unpack(">I4s",d[pos:pos+8]); body=d[pos+8:pos+8+n]; pos+=12+n
    if t==b"IHDR": ihdr=body
    elif t==b"IDAT": idat+=body
w,h,depth,ctype=struct.unpack(">IIBB",ihdr[:10])
bpp={6:4,2:3,0:1,4:2}[ctype]*depth//8; stride=w*bpp; raw=zlib.decompress(idat)
prev=bytearray(stride); out=bytearray()
for y in range(h):
    f=raw[y*(stride+1)]; r=bytearray(raw[y*(stride+1)+1:(y+1)*(stride+1)])
    for i in range(stride):
        a=r[i-bpp] if i>=bpp else 0; b=prev[i]; c=prev[i-bpp] if i>=bpp else 0
        if f==1: r[i]=(r[i]+a)&255
        elif f==2: r[i]=(r[i]+b)&255
        elif f==3: r[i]=(r[i]+(a+b)//2)&255
        elif f==4:
            p=a+b-c; pa,pb,pc=abs(p-a),abs(p-b),abs(p-c)
            r[i]=(r[i]+(a if pa<=pb and pa<=pc else b if pb<=pc else c))&255
    out+=r; prev=r
print(hashlib.sha256(ihdr[:10]+bytes(out)).hexdigest())' "$1" ;;
    *.exr) python3 -c 'import re,sys,hashlib
d=open(sys.argv[1],"rb").read()
d=re.sub(rb"(capDate\x00string\x00....)[0-9: ]{19}",lambda m:m.group(1)+b"\x00"*19,d,flags=re.S)
print(hashlib.sha256(d).hexdigest())' "$1" ;;
    *) sha256sum < "$1" | cut -d' ' -f1 ;;
  esac
}

n=0
render() {  # render NAME ARGS...: one CLI render into its own folder
  local name=$1; shift
  local out="$work/out/$name"
  mkdir -p "$out"
  "$bin" render "$work/panel.gltf" --out "$out" "$@" > "$out.log" 2>&1 ||
    { echo "render $name failed:" >&2; cat "$out.log" >&2; exit 1; }
  (cd "$out" && find . -type f | sort | while read -r f; do
     printf '%s  %s/%s\n' "$(digest "$f")" "$name" "${f#./}"; done)
  n=$((n + 1))
}

render preview        --size 64 --ior material,0,1,1.5,2.42
render preview_sky    --size 48 --environment sky --background pattern --ior 1.33
render preview_gltf   --size 48 --model gltf --background environment --tonemap aces
render draft          --size 64 --quality draft --background transparent
render white_exr      --size 32 --environment white --format exr --tonemap none --ior 1,1.5
render final          --size 24 --quality final --samples 64 --ior 1.5
render final_gltf     --size 24 --quality final --samples 64 --model gltf --background pattern
render matte          --size 32 --background '#336699' --material plain,glass,textured
