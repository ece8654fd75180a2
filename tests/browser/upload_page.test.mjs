// The upload page (GET /) in Debian's chromium against a real swatchd on loopback: files chosen
// as a user would choose them render with the current options, the image has the asked size and
// the colour the renderer must give an unlit material, options re-render, downloads are the
// server's PNGs, an uploaded environment lights the sheet, and a broken file shows the server's
// problem as text. Run by tests/browser/run.sh.
import assert from 'node:assert/strict';
import { mkdtemp, readFile, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import {
  displayed, glb, launchBrowser, pngSize, solidPng, srgbDecode, startSwatchd, uniformHdr, unlitGltf,
} from './support.mjs';

let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
  server = await startSwatchd();
  browser = await launchBrowser();
  page = await browser.context.newPage();
  page.on('pageerror', (e) => pageErrors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') pageErrors.push(`console: ${m.text()}`);
  });
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

const file = (name, content, mimeType = 'application/octet-stream') => ({
  name, mimeType, buffer: Buffer.isBuffer(content) ? content : Buffer.from(content),
});

async function openPage() {
  const res = await page.goto(`${server.base}/`);
  await page.waitForSelector('body[data-ready]');
  return res;
}

// Sets a field as a user does (type, then leave it), which fires its change event.
async function setField(id, value) {
  await page.fill(`#${id}`, String(value));
  await page.dispatchEvent(`#${id}`, 'change');
}

// Waits until the sheet on the page is `count` swatches of `name` rendered with a query that
// holds every `key=value` of `expect` (so an older sheet still on screen does not count).
async function waitForSheet(name, count, expect = {}) {
  await page.waitForFunction(
    ([n, c, e]) => {
      const sheet = document.querySelector('#sheet');
      if (!document.querySelector('#status').textContent.startsWith(`Rendered ${n}`)) return false;
      if (sheet.querySelectorAll('canvas[data-swatch]').length !== c || !sheet.dataset.query) return false;
      const q = new URLSearchParams(sheet.dataset.query);
      return Object.entries(e).every(([k, v]) => q.get(k) === v);
    },
    [name, count, expect], { timeout: 120000 });
}

// The RGBA at (x, y) of the page's swatch canvas `index`.
function canvasPixel(index, x, y) {
  return page.evaluate(([i, px, py]) => {
    const canvas = document.querySelector(`canvas[data-swatch="${i}"]`);
    return Array.from(canvas.getContext('2d').getImageData(px, py, 1, 1).data);
  }, [index, x, y]);
}

// Decodes PNG bytes in the page through a fresh canvas: { width, height, pixel(x, y) at (x, y) }.
function decodeInPage(bytes, x, y) {
  return page.evaluate(async ([b64, px, py]) => {
    const raw = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const bitmap = await createImageBitmap(new Blob([raw], { type: 'image/png' }), { colorSpaceConversion: 'none' });
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const ctx = canvas.getContext('2d');
    ctx.drawImage(bitmap, 0, 0);
    return { width: bitmap.width, height: bitmap.height, pixel: Array.from(ctx.getImageData(px, py, 1, 1).data) };
  }, [Buffer.from(bytes).toString('base64'), x, y]);
}

function assertColour(actual, expected, what) {
  const off = expected.map((v, k) => Math.abs(v - actual[k]));
  assert.ok(Math.max(...off) <= 1, `${what}: got rgb(${actual.slice(0, 3)}), expected rgb(${expected}) within 1`);
  assert.equal(actual[3], 255, `${what}: alpha`);
}

async function downloadBytes(selector) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return { name: download.suggestedFilename(), bytes: await readFile(await download.path()) };
}

// Linear radiance of the unlit material: the sphere's centre shows exactly this.
const ORANGE = [0.5, 0.25, 0.125];

test('the page is served with its policy and every control has a label', async () => {
  const res = await openPage();
  assert.equal(res.status(), 200);
  assert.match(res.headers()['content-type'], /^text\/html/);
  assert.match(res.headers()['content-security-policy'], /default-src 'self'/);
  const unlabelled = await page.evaluate(() => Array.from(document.querySelectorAll('input, select, button'))
    .filter((e) => e.labels.length === 0 && !e.getAttribute('aria-label') && !e.textContent.trim())
    .map((e) => e.id || e.outerHTML));
  assert.deepEqual(unlabelled, []);
  const qualities = await page.$$eval('#quality option', (os) => os.map((o) => o.value));
  const info = await (await fetch(`${server.base}/v1/info`)).json();
  assert.deepEqual(qualities, info.quality.presets.map((p) => p.name), 'quality presets come from /v1/info');
});

test('every control is reached with the Tab key', async () => {
  await openPage();
  const reached = new Set();
  for (let i = 0; i < 30; ++i) {
    await page.keyboard.press('Tab');
    reached.add(await page.evaluate(() => document.activeElement && document.activeElement.id));
  }
  for (const id of ['files', 'ior', 'quality', 'environment', 'environment-rotation', 'environment-file', 'background', 'size', 'render']) {
    assert.ok(reached.has(id), `Tab never reached #${id} (reached: ${[...reached].join(', ')})`);
  }
});

test('choosing a generated glTF renders it at the chosen size with the predicted colour', async () => {
  await openPage();
  await setField('size', 48);
  await setField('ior', '1.5');
  const gltf = JSON.stringify(unlitGltf([{ name: 'orange unlit', color: ORANGE }]));
  await page.setInputFiles('#files', file('orange.gltf', gltf, 'model/gltf+json'));
  await waitForSheet('orange.gltf', 1, { size: '48', ior: '1.5' });

  const size = await page.$eval('canvas[data-swatch="0"]', (c) => [c.width, c.height]);
  assert.deepEqual(size, [48, 48]);
  assertColour(await canvasPixel(0, 24, 24), displayed(ORANGE), 'centre of the sphere on the page');
  const caption = await page.textContent('figure.swatch figcaption');
  assert.match(caption, /orange unlit/);
  assert.match(caption, /IOR 1\.5/);

  // The download is the server's PNG: its size and centre pixel, read back through a canvas.
  const png = await downloadBytes('figure.swatch button.download');
  assert.match(png.name, /\.png$/);
  assert.deepEqual(pngSize(png.bytes), { width: 48, height: 48 });
  const decoded = await decodeInPage(png.bytes, 24, 24);
  assertColour(decoded.pixel, displayed(ORANGE), 'centre of the downloaded PNG');
});

test('changing an option renders again, and the sheet downloads whole', async () => {
  // Continues with the file chosen above.
  await setField('ior', '1.0,1.5,2.42');
  await waitForSheet('orange.gltf', 3, { ior: '1.0,1.5,2.42' });
  const iors = await page.$$eval('figure.swatch .ior', (es) => es.map((e) => e.textContent));
  assert.deepEqual(iors, ['IOR 1', 'IOR 1.5', 'IOR 2.42']);

  const sheet = await downloadBytes('#download-sheet');
  assert.deepEqual(pngSize(sheet.bytes), { width: 3 * 48, height: 48 });
  const third = await decodeInPage(sheet.bytes, 2 * 48 + 24, 24);
  assertColour(third.pixel, displayed(ORANGE), 'centre of the third cell of the sheet');

  await page.selectOption('#background', 'color');
  await setField('background-color', '#00ff00');
  await waitForSheet('orange.gltf', 3, { background: '#00ff00' });
  assert.deepEqual((await canvasPixel(0, 1, 1)).slice(0, 3), [0, 255, 0], 'the corner shows the matte colour');
});

test('dropping a .glb on the drop zone renders it with no further click', async () => {
  await openPage();
  await setField('size', 40);
  const red = [0.6, 0.1, 0.1];
  const bytes = glb(unlitGltf([{ name: 'dropped', color: red }]));
  // A drop as the browser delivers it: a DataTransfer holding the file, on the drop zone.
  await page.evaluate((b64) => {
    const raw = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const transfer = new DataTransfer();
    transfer.items.add(new File([raw], 'dropped.glb', { type: 'model/gltf-binary' }));
    const zone = document.querySelector('#drop-zone');
    for (const type of ['dragenter', 'dragover', 'drop']) {
      zone.dispatchEvent(new DragEvent(type, { dataTransfer: transfer, bubbles: true, cancelable: true }));
    }
  }, bytes.toString('base64'));
  await waitForSheet('dropped.glb', 1, { size: '40' });
  assertColour(await canvasPixel(0, 20, 20), displayed(red), 'centre of the dropped sphere');
});

test('at a phone width nothing scrolls sideways', async () => {
  // Continues with the sheet above.
  await setField('ior', '1.0,1.33,1.5,2.42');
  await waitForSheet('dropped.glb', 4, { ior: '1.0,1.33,1.5,2.42' });
  await page.setViewportSize({ width: 360, height: 740 });
  try {
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(overflow <= 0, `the page is ${overflow} px wider than a 360 px screen`);
    const widest = await page.$$eval('canvas[data-swatch]', (cs) => Math.max(...cs.map((c) => c.getBoundingClientRect().right)));
    assert.ok(widest <= 360, `a swatch ends at ${widest} px`);
  } finally {
    await page.setViewportSize({ width: 1100, height: 900 });
  }
});

test('a .gltf chosen with its files renders its external texture', async () => {
  await openPage();
  await setField('size', 32);
  const srgb = [200, 100, 50];
  const doc = unlitGltf([{ name: 'textured', texture: 0 }]);
  doc.buffers = [{ uri: 'scene.bin', byteLength: 4 }];
  doc.images = [{ uri: 'textures/base%20tile.png' }];  // the file chosen is "base tile.png"
  doc.textures = [{ source: 0 }];
  await page.setInputFiles('#files', [
    file('scene.gltf', JSON.stringify(doc), 'model/gltf+json'),
    file('scene.bin', Buffer.alloc(4)),
    file('base tile.png', solidPng(4, 4, srgb), 'image/png'),
    file('notes.txt', 'not part of the asset', 'text/plain'),
  ]);
  await waitForSheet('scene.gltf', 1, { size: '32' });
  const summary = await page.textContent('#file-summary');
  assert.match(summary, /textures\/base%20tile\.png/);
  assert.match(summary, /Not used by the asset: notes\.txt/);
  const warnings = await page.$$eval('.warnings li', (ls) => ls.map((l) => l.textContent));
  assert.deepEqual(warnings, [], 'every resource arrived');
  const linear = srgb.map((c) => srgbDecode(c / 255));
  assertColour(await canvasPixel(0, 16, 16), displayed(linear), 'centre of the textured sphere');
});

test("a swatch shows the server's warnings, and a missing file is named", async () => {
  await openPage();
  await setField('size', 32);
  const doc = unlitGltf([{ name: 'missing texture', texture: 0 }]);
  doc.images = [{ uri: 'missing.png' }];
  doc.textures = [{ source: 0 }];
  const text = JSON.stringify(doc);
  // What the server warns about this asset, asked directly.
  const form = new FormData();
  form.append('gltf', new Blob([text]), 'lonely.gltf');
  const direct = await fetch(`${server.base}/v1/swatches?layout=json&size=32`, { method: 'POST', body: form });
  assert.equal(direct.status, 200);
  const manifest = await direct.json();
  const expected = [...manifest.warnings, ...manifest.swatches[0].warnings];
  assert.ok(expected.length > 0, 'the server gave no warning to look for');

  await page.setInputFiles('#files', file('lonely.gltf', text, 'model/gltf+json'));
  await waitForSheet('lonely.gltf', 1, { size: '32' });
  assert.match(await page.textContent('#file-summary'), /Not among the chosen files.*missing\.png/);
  const shown = (await page.$$eval('.warnings li', (ls) => ls.map((l) => l.textContent))).join('\n');
  for (const w of expected) {
    assert.ok(shown.includes(w.code) && shown.includes(w.detail), `warning ${w.code} not shown: ${shown}`);
  }
});

test('an uploaded .hdr lights the sheet and shows behind the sphere', async () => {
  await openPage();
  await setField('size', 32);
  await page.selectOption('#background', 'environment');
  const sky = [0.5, 0.25, 0.125];
  const gltf = JSON.stringify(unlitGltf([{ name: 'white unlit', color: [0.2, 0.2, 0.2] }]));
  await page.setInputFiles('#files', file('white.gltf', gltf, 'model/gltf+json'));
  await waitForSheet('white.gltf', 1, { background: 'environment' });
  await page.setInputFiles('#environment-file', file('orange.hdr', uniformHdr(32, 16, sky)));
  assert.equal(await page.$eval('#environment', (s) => s.value), 'upload');
  await waitForSheet('white.gltf', 1, { environment: 'upload', background: 'environment' });
  assertColour(await canvasPixel(0, 0, 0), displayed(sky), 'the uploaded map behind the sphere');
  assertColour(await canvasPixel(0, 16, 16), displayed([0.2, 0.2, 0.2]), 'the unlit sphere');
});

test("a broken file shows the server's problem as text", async () => {
  await openPage();
  const broken = '{"asset": {"version": "2.0"}, "materials": [';
  // What the server says about these bytes, asked directly.
  const form = new FormData();
  form.append('gltf', new Blob([broken]), 'broken.gltf');
  const direct = await fetch(`${server.base}/v1/swatches?layout=json`, { method: 'POST', body: form });
  assert.ok(direct.status >= 400 && direct.status < 500, `status ${direct.status}`);
  const problem = await direct.json();

  await page.setInputFiles('#files', file('broken.gltf', broken, 'model/gltf+json'));
  await page.waitForSelector('#problem:not([hidden])', { timeout: 60000 });
  const shown = await page.textContent('#problem');
  assert.ok(shown.includes(problem.title), `"${shown}" lacks the title "${problem.title}"`);
  assert.ok(shown.includes(problem.detail), `"${shown}" lacks the detail "${problem.detail}"`);
  assert.ok(shown.includes(String(direct.status)), `"${shown}" lacks the status`);
  assert.equal(await page.$$eval('canvas[data-swatch]', (cs) => cs.length), 0);
  assert.match(await page.textContent('#status'), /was not rendered/);
});

test('with tokens on, the page renders once its token field holds one', async () => {
  const dir = await mkdtemp(join(tmpdir(), 'swatchd-token-'));
  const tokens = join(dir, 'tokens');
  await writeFile(tokens, 'page-test-token\n');
  const guarded = await startSwatchd({ args: ['--auth-tokens-file', tokens] });
  try {
    const res = await page.goto(`${guarded.base}/`);
    assert.equal(res.status(), 200, 'the page itself stays open');
    await page.waitForSelector('body[data-ready]');
    await page.evaluate(() => sessionStorage.removeItem('swatchd-token'));
    const gltf = JSON.stringify(unlitGltf([{ name: 'guarded', color: ORANGE }]));
    await page.setInputFiles('#files', file('guarded.gltf', gltf, 'model/gltf+json'));
    await page.waitForFunction(() => /bearer/i.test(document.querySelector('#problem').textContent),
      null, { timeout: 60000 });
    await setField('token', 'page-test-token');
    await waitForSheet('guarded.gltf', 1);
    assert.equal(await page.evaluate(() => sessionStorage.getItem('swatchd-token')), 'page-test-token');
    assert.ok(!page.url().includes('page-test-token'), 'the token never enters the address');
  } finally {
    await guarded.stop();
    await rm(dir, { recursive: true, force: true });
  }
});

test('the page logged no error and broke no Content-Security-Policy rule', () => {
  // The failed render above answers 4xx by design; chromium logs that fetch as an error.
  const unexpected = pageErrors.filter((e) => !/status of 4\d\d/.test(e));
  assert.deepEqual(unexpected, []);
});
