// Regenerates docs/upload-page.png: the upload page with a rendered sheet (a gold, a black
// glass, a red plastic and a material with a warning, at four IORs), in chromium at 1100 px.
//   node tests/browser/screenshot.mjs docs/upload-page.png
import { launchBrowser, startSwatchd } from './support.mjs';

const out = process.argv[2] || 'upload-page.png';
const gltf = {
  asset: { version: '2.0' },
  extensionsUsed: ['KHR_materials_diffuse_transmission'],
  materials: [
    { name: 'gold', pbrMetallicRoughness: { baseColorFactor: [1, 0.77, 0.34, 1], metallicFactor: 1, roughnessFactor: 0.3 } },
    { name: 'black glass', pbrMetallicRoughness: { baseColorFactor: [0.02, 0.02, 0.02, 1], metallicFactor: 0, roughnessFactor: 0.05 } },
    { name: 'red plastic', pbrMetallicRoughness: { baseColorFactor: [0.8, 0.05, 0.04, 1], metallicFactor: 0, roughnessFactor: 0.4 } },
    {
      name: 'leaf',
      pbrMetallicRoughness: { baseColorFactor: [0.2, 0.5, 0.1, 1], metallicFactor: 0, roughnessFactor: 0.5 },
      extensions: { KHR_materials_diffuse_transmission: { diffuseTransmissionFactor: 0.5 } },
    },
  ],
};

const server = await startSwatchd();
const browser = await launchBrowser();
try {
  const page = await browser.context.newPage();
  await page.goto(`${server.base}/`);
  await page.waitForSelector('body[data-ready]');
  await page.fill('#ior', '1.0,1.33,1.5,2.42');
  await page.fill('#size', '128');
  await page.setInputFiles('#files', { name: 'materials.gltf', mimeType: 'model/gltf+json', buffer: Buffer.from(JSON.stringify(gltf)) });
  await page.waitForFunction(() => document.querySelectorAll('canvas[data-swatch]').length === 16, null, { timeout: 120000 });
  await page.screenshot({ path: out, fullPage: true });
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  await server.stop();
}
