// What the browser tests share: a real swatchd on a loopback ephemeral port, Debian's chromium
// through playwright-core with a fresh profile, and the fixtures the tests generate (glTF, PNG,
// Radiance .hdr) with the colours the renderer must produce from them.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { deflateSync } from 'node:zlib';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
export const swatchdBinary = resolve(process.env.SWATCHD_BIN || join(here, '..', '..', 'build', 'swatchd'));

// ---- swatchd ------------------------------------------------------------------------------

// Starts `swatchd serve --port 0` (plus `args`) and resolves once it listens and /readyz answers 200 (it
// answers 503 until a render worker is up). On failure the child is killed, so that a failed
// start cannot keep the test runner alive.
export async function startSwatchd({ timeoutMs = 120000, args = [] } = {}) {
  const child = spawn(swatchdBinary, ['serve', '--host', '127.0.0.1', '--port', '0', ...args], {
    stdio: ['ignore', 'ignore', 'pipe'],
    env: { ...process.env, MESA_SHADER_CACHE_DISABLE: 'true' },
  });
  let log = '';
  const port = await new Promise((resolvePort, reject) => {
    const timer = setTimeout(() => reject(new Error(`swatchd did not listen within ${timeoutMs} ms:\n${log}`)), timeoutMs);
    child.stderr.on('data', (chunk) => {
      log += chunk;
      const m = log.match(/listening on http:\/\/127\.0\.0\.1:(\d+)/);
      if (m) {
        clearTimeout(timer);
        resolvePort(Number(m[1]));
      }
    });
    child.on('error', (e) => {
      clearTimeout(timer);
      reject(new Error(`cannot start ${swatchdBinary}: ${e.message}`));
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`swatchd exited (${code}) before listening:\n${log}`));
    });
  });
  const base = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + timeoutMs;
  let status = 0;
  while ((status = (await fetch(`${base}/readyz`)).status) !== 200 && Date.now() < deadline)
    await new Promise((r) => setTimeout(r, 100));
  if (status !== 200) {
    child.kill('SIGKILL');
    throw new Error(`/readyz still answered ${status} after ${timeoutMs} ms:\n${log}`);
  }
  return {
    base,
    log: () => log,
    async stop() {
      if (child.exitCode !== null) return;
      const exited = new Promise((r) => child.once('exit', r));
      child.kill('SIGTERM');
      const timer = setTimeout(() => child.kill('SIGKILL'), 10000);
      await exited;
      clearTimeout(timer);
    },
  };
}

// ---- chromium -----------------------------------------------------------------------------

export const chromiumArgs = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];

// A persistent context on a fresh --user-data-dir (playwright passes it to chromium), removed by
// close().
export async function launchBrowser() {
  const profile = mkdtempSync(join(tmpdir(), 'swatchd-browser-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.SWATCHD_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: chromiumArgs,
    acceptDownloads: true,
    viewport: { width: 1100, height: 900 },
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

// ---- expected colours ---------------------------------------------------------------------

// Khronos PBR Neutral, the reference constants (the service's default tone map).
export function pbrNeutral(rgb) {
  const startCompression = 0.8 - 0.04;
  const desaturation = 0.15;
  const x = Math.min(...rgb);
  const offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
  let c = rgb.map((v) => v - offset);
  const peak = Math.max(...c);
  if (peak < startCompression) return c;
  const d = 1 - startCompression;
  const newPeak = 1 - (d * d) / (peak + d - startCompression);
  c = c.map((v) => (v * newPeak) / peak);
  const g = 1 - 1 / (desaturation * (peak - newPeak) + 1);
  return c.map((v) => v * (1 - g) + newPeak * g);
}

export const srgbEncode = (x) => (x <= 0.0031308 ? 12.92 * x : 1.055 * x ** (1 / 2.4) - 0.055);
export const srgbDecode = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);

// The 8-bit sRGB pixel of linear radiance `rgb` after the default tone map.
export function displayed(rgb) {
  return pbrNeutral(rgb).map((v) => Math.round(Math.min(Math.max(srgbEncode(v), 0), 1) * 255));
}

// ---- fixtures -----------------------------------------------------------------------------

// A glTF whose materials are KHR_materials_unlit: the sphere shows exactly the base colour.
export function unlitGltf(materials) {
  return {
    asset: { version: '2.0' },
    extensionsUsed: ['KHR_materials_unlit'],
    materials: materials.map(({ name, color, texture }) => ({
      name,
      pbrMetallicRoughness: {
        baseColorFactor: [...(color || [1, 1, 1]), 1],
        ...(texture === undefined ? {} : { baseColorTexture: { index: texture } }),
      },
      extensions: { KHR_materials_unlit: {} },
    })),
  };
}

// A GLB of a glTF document with no binary chunk (JSON padded with spaces to 4 bytes).
export function glb(doc) {
  let json = Buffer.from(JSON.stringify(doc));
  if (json.length % 4) json = Buffer.concat([json, Buffer.alloc(4 - (json.length % 4), 0x20)]);
  const header = Buffer.alloc(20);
  header.writeUInt32LE(0x46546c67, 0);  // "glTF"
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(20 + json.length, 8);
  header.writeUInt32LE(json.length, 12);
  header.writeUInt32LE(0x4e4f534a, 16);  // "JSON"
  return Buffer.concat([header, json]);
}

const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
function pngChunk(type, data) {
  const out = Buffer.alloc(12 + data.length);
  out.writeUInt32BE(data.length, 0);
  out.write(type, 4, 'ascii');
  data.copy(out, 8);
  out.writeUInt32BE(crc32(out.subarray(4, 8 + data.length)), 8 + data.length);
  return out;
}

// An RGB PNG of one colour (8-bit sRGB bytes).
export function solidPng(width, height, [r, g, b]) {
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr.set([8, 2, 0, 0, 0], 8);  // 8 bits, truecolour, deflate, no filter set, no interlace
  const row = Buffer.from([0, ...Array.from({ length: width }, () => [r, g, b]).flat()]);
  const raw = Buffer.concat(Array.from({ length: height }, () => row));
  return Buffer.concat([
    Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
    pngChunk('IHDR', ihdr), pngChunk('IDAT', deflateSync(raw)), pngChunk('IEND', Buffer.alloc(0)),
  ]);
}

// Width and height from a PNG's IHDR; throws when the bytes are not a PNG.
export function pngSize(bytes) {
  const b = Buffer.from(bytes);
  if (b.length < 24 || b.readUInt32BE(0) !== 0x89504e47 || b.toString('ascii', 12, 16) !== 'IHDR') {
    throw new Error('not a PNG');
  }
  return { width: b.readUInt32BE(16), height: b.readUInt32BE(20) };
}

// A Radiance .hdr of one linear colour; r, g, b must share one power-of-two exponent range so
// that RGBE holds them exactly (0.5, 0.25, 0.125 do).
export function uniformHdr(width, height, [r, g, b]) {
  const peak = Math.max(r, g, b);
  const e = Math.ceil(Math.log2(peak)) + (peak === 2 ** Math.ceil(Math.log2(peak)) ? 1 : 0);
  const scale = 256 / 2 ** e;
  const texel = [Math.round(r * scale), Math.round(g * scale), Math.round(b * scale), e + 128];
  const header = Buffer.from(`#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y ${height} +X ${width}\n`, 'ascii');
  const pixels = Buffer.from(Array.from({ length: width * height }, () => texel).flat());
  return Buffer.concat([header, pixels]);
}
