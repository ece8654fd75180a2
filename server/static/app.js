// The upload page: choosing or dropping files renders at once with the current options, and
// every change of an option renders again (the newest request wins; older ones are aborted).
// The sheet is drawn from the JSON manifest (layout=json): each swatch's PNG arrives as base64,
// is decoded into a canvas (no data: or blob: image URLs, so the page's Content-Security-Policy
// stays 'self' only) and can be downloaded byte for byte; the whole sheet is composited on a
// canvas from the same images.
import { classifyFiles, resolveResources, uploadBody } from './files.js';

const $ = (id) => document.getElementById(id);

// The query options the page sets, one entry per control. A new option is one entry here and
// one field in index.html.
const OPTIONS = [
  { param: 'ior', value: () => $('ior').value.replace(/\s+/g, '') || 'material' },
  { param: 'quality', value: () => $('quality').value },
  { param: 'environment', value: () => $('environment').value },
  { param: 'environment_rotation', value: () => $('environment-rotation').value.trim() || '0' },
  {
    param: 'background',
    value: () => ($('background').value === 'color' ? $('background-color').value : $('background').value),
  },
  { param: 'size', value: () => $('size').value.trim() },
];

// The bearer token (services run with --auth-tokens-file): kept for this tab only.
const TOKEN_KEY = 'swatchd-token';

function authHeaders() {
  const token = $('token').value.trim();
  return token ? { Authorization: `Bearer ${token}` } : {};
}

const state = {
  upload: null,          // { model, resources, missing, unused } from files.js
  environmentFile: null, // an .hdr/.exr for environment=upload
  generation: 0,         // the newest render; answers to older ones are dropped
  controller: null,      // aborts the render in flight
  swatches: [],          // [{ meta, bytes, bitmap }] of the sheet on screen
  grid: null,            // the manifest's grid of the sheet on screen
};

// ---- status, problems, warnings -----------------------------------------------------------

function setStatus(text) {
  $('status').textContent = text;
}

function element(tag, props = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'class') e.className = v;
    else if (k in e) e[k] = v;
    else e.setAttribute(k, v);
  }
  for (const c of [].concat(children)) e.append(c);
  return e;
}

// A problem+json (or a message of the page's own) as readable text: title, detail, where.
function showProblem(problem) {
  const box = $('problem');
  box.replaceChildren();
  if (!problem) {
    box.hidden = true;
    return;
  }
  const heading = problem.status ? `${problem.title} (HTTP ${problem.status})` : problem.title;
  box.append(element('p', { class: 'problem-title' }, element('strong', {}, heading)));
  if (problem.detail) box.append(element('p', { class: 'problem-detail' }, problem.detail));
  const where = [];
  if (problem.field) where.push(`field: ${problem.field}`);
  if (problem.pointer) where.push(`in the asset at ${problem.pointer}`);
  if (problem.code) where.push(`code: ${problem.code}`);
  if (where.length) box.append(element('p', { class: 'problem-where' }, where.join(' · ')));
  box.hidden = false;
}

function warningItems(warnings) {
  return (warnings || []).map((w) => element('li', {}, [
    element('code', {}, w.code), ': ', w.detail, w.pointer ? ` (at ${w.pointer})` : '',
  ]));
}

// ---- options ------------------------------------------------------------------------------

function syncControls() {
  $('background-color-field').hidden = $('background').value !== 'color';
}

// Fills the lists GET /v1/info knows (quality presets, environments, size limits).
async function loadInfo() {
  let info;
  try {
    const res = await fetch('/v1/info', { headers: authHeaders() });
    if (!res.ok) return;
    info = await res.json();
  } catch {
    return;  // the static defaults of index.html stay
  }
  const quality = $('quality');
  const presets = info.quality && Array.isArray(info.quality.presets) ? info.quality.presets : [];
  if (presets.length) {
    const chosen = quality.value || info.quality.default;
    quality.replaceChildren(...presets.map((p) => element('option', { value: p.name }, p.name)));
    quality.value = presets.some((p) => p.name === chosen) ? chosen : info.quality.default;
  }
  const env = $('environment');
  if (Array.isArray(info.environments) && info.environments.length) {
    const chosen = env.value;
    const upload = element('option', { value: 'upload' }, 'your own map (.hdr, .exr)');
    env.replaceChildren(...info.environments.map((n) => element('option', { value: n }, n)), upload);
    env.value = [...info.environments, 'upload'].includes(chosen) ? chosen : info.environments[0];
  }
  const size = info.limits && info.limits.size;
  if (size) {
    $('size').min = size.min;
    $('size').max = size.max;
  }
}

// ---- the sheet ----------------------------------------------------------------------------

function base64Bytes(text) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; ++i) bytes[i] = raw.charCodeAt(i);
  return bytes;
}

async function decodeSwatch(meta) {
  const bytes = base64Bytes(meta.image.base64);
  const blob = new Blob([bytes], { type: meta.image.media_type });
  // No colour conversion: the canvas holds the PNG's own sRGB bytes.
  const bitmap = await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  return { meta, bytes, bitmap };
}

function iorText(meta) {
  return meta.ior_mode === 'infinite' ? 'IOR 0 (Fresnel 1)' : `IOR ${meta.ior}`;
}

function swatchFileName(meta) {
  const name = (meta.material.name || `material-${meta.material.index}`).replace(/[^A-Za-z0-9._-]+/g, '_');
  return `${name}-ior-${meta.ior}.png`;
}

function download(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = element('a', { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

function swatchFigure(swatch, index) {
  const { meta, bitmap } = swatch;
  const label = `${meta.material.name || `material ${meta.material.index}`}, ${iorText(meta)}`;
  const canvas = element('canvas', { width: bitmap.width, height: bitmap.height, role: 'img', 'aria-label': label });
  canvas.dataset.swatch = index;
  canvas.getContext('2d').drawImage(bitmap, 0, 0);
  const caption = element('figcaption', {}, [
    element('span', { class: 'material' }, meta.material.name || `material ${meta.material.index}`),
    element('span', { class: 'ior' }, iorText(meta)),
    element('span', { class: 'f0' }, `f0 ${Number(Number(meta.f0).toPrecision(3))}`),
  ]);
  // A swatch's warnings fold under their codes: a material's warning repeats in every IOR column.
  const warnings = warningItems(meta.warnings);
  if (warnings.length) {
    const codes = [...new Set(meta.warnings.map((w) => w.code))].join(', ');
    caption.append(element('details', { class: 'warnings' }, [
      element('summary', {}, `${warnings.length} warning${warnings.length === 1 ? '' : 's'}: ${codes}`),
      element('ul', { 'aria-label': `Warnings for ${label}` }, warnings),
    ]));
  }
  const button = element('button', { type: 'button', class: 'download' }, 'Download PNG');
  button.setAttribute('aria-label', `Download ${label} as PNG`);
  button.addEventListener('click', () => download(new Blob([swatch.bytes], { type: 'image/png' }), swatchFileName(meta)));
  caption.append(button);
  return element('figure', { class: 'swatch' }, [canvas, caption]);
}

function showSheet(manifest, swatches, params) {
  state.swatches = swatches;
  state.grid = manifest.grid;
  const sheet = $('sheet');
  sheet.style.setProperty('--columns', String(manifest.grid.columns));
  sheet.style.setProperty('--cell', `${manifest.grid.cell_size}px`);
  sheet.replaceChildren(...swatches.map(swatchFigure));
  sheet.dataset.query = params.toString();  // what this sheet shows (read by tests/browser)
  const assetWarnings = $('asset-warnings');
  assetWarnings.replaceChildren(...warningItems(manifest.warnings));
  assetWarnings.hidden = assetWarnings.childElementCount === 0;
  $('sheet-actions').hidden = false;
}

function clearSheet() {
  state.swatches = [];
  state.grid = null;
  $('sheet').replaceChildren();
  delete $('sheet').dataset.query;
  $('asset-warnings').hidden = true;
  $('sheet-actions').hidden = true;
}

// Rows are materials, columns IORs, each cell the swatch's own pixels.
function downloadSheet() {
  const { grid, swatches } = state;
  if (!grid || !swatches.length) return;
  if (swatches.length === 1) {
    download(new Blob([swatches[0].bytes], { type: 'image/png' }), swatchFileName(swatches[0].meta));
    return;
  }
  const cell = grid.cell_size;
  const canvas = element('canvas', { width: grid.columns * cell, height: grid.rows * cell });
  const ctx = canvas.getContext('2d');
  for (const s of swatches) ctx.drawImage(s.bitmap, s.meta.column * cell, s.meta.row * cell);
  const base = state.upload ? state.upload.model.name.replace(/\.(gltf|glb)$/i, '') : 'sheet';
  canvas.toBlob((blob) => blob && download(blob, `${base}-sheet.png`), 'image/png');
}

// ---- rendering ----------------------------------------------------------------------------

function query() {
  const params = new URLSearchParams();
  for (const o of OPTIONS) params.set(o.param, o.value());
  params.set('layout', 'json');
  return params;
}

async function readProblem(res) {
  const text = await res.text();
  try {
    const p = JSON.parse(text);
    if (p && typeof p === 'object' && p.title) return p;
  } catch {
    // not JSON: shown as text below
  }
  return { title: res.statusText || 'The request failed', status: res.status, detail: text.slice(0, 500) };
}

async function render() {
  if (!state.upload) return;
  const generation = ++state.generation;
  if (state.controller) state.controller.abort();
  const environment = $('environment').value;
  if (environment === 'upload' && !state.environmentFile) {
    showProblem({ title: 'No environment map', detail: 'Choose an .hdr or .exr file as the environment, or pick a built-in one.' });
    setStatus('Waiting for an environment map.');
    return;
  }
  const controller = new AbortController();
  state.controller = controller;
  const body = uploadBody(state.upload, environment === 'upload' ? state.environmentFile : null);
  $('result').setAttribute('aria-busy', 'true');
  setStatus(`Rendering ${state.upload.model.name}…`);
  const started = performance.now();
  try {
    const params = query();
    const res = await fetch(`/v1/swatches?${params}`, {
      method: 'POST', body, headers: authHeaders(), signal: controller.signal,
    });
    if (!res.ok) {
      const problem = await readProblem(res);
      if (generation !== state.generation) return;
      clearSheet();
      showProblem(problem);
      setStatus(`${state.upload.model.name} was not rendered.`);
      return;
    }
    const manifest = await res.json();
    const swatches = await Promise.all(manifest.swatches.map(decodeSwatch));
    if (generation !== state.generation) return;
    showProblem(null);
    showSheet(manifest, swatches, params);
    const seconds = ((performance.now() - started) / 1000).toFixed(1);
    const { rows, columns } = manifest.grid;
    setStatus(`Rendered ${state.upload.model.name}: ${rows} material${rows === 1 ? '' : 's'} × ${columns} IOR${columns === 1 ? '' : 's'} in ${seconds} s.`);
  } catch (e) {
    if (e.name === 'AbortError' || generation !== state.generation) return;
    clearSheet();
    showProblem({ title: 'The answer could not be read', detail: String(e.message || e) });
    setStatus('Not rendered.');
  } finally {
    if (generation === state.generation) $('result').removeAttribute('aria-busy');
  }
}

// ---- files --------------------------------------------------------------------------------

function summarise(upload) {
  const parts = [`${upload.model.name}`];
  if (upload.resources.length) parts.push(`with ${upload.resources.map(([uri]) => uri).join(', ')}`);
  let text = parts.join(' ') + '.';
  if (upload.missing.length) text += ` Not among the chosen files (the server will warn): ${upload.missing.join(', ')}.`;
  if (upload.unused.length) text += ` Not used by the asset: ${upload.unused.map((f) => f.name).join(', ')}.`;
  if (state.environmentFile) text += ` Environment: ${state.environmentFile.name}.`;
  return text;
}

async function takeFiles(fileList) {
  const chosen = classifyFiles(fileList);
  if (chosen.errors.length) {
    showProblem({ title: 'These files cannot be sent', detail: chosen.errors.join(' ') });
    return;
  }
  if (chosen.environment) useEnvironmentFile(chosen.environment, false);
  if (!chosen.model) {
    if (!chosen.environment) return;  // nothing chosen (the dialog was cancelled)
    if (state.upload) render();
    else $('file-summary').textContent = `Environment: ${chosen.environment.name}. Now choose a .gltf or .glb.`;
    return;
  }
  state.upload = await resolveResources(chosen.model, chosen.others);
  $('file-summary').textContent = summarise(state.upload);
  render();
}

function useEnvironmentFile(file, rerender = true) {
  state.environmentFile = file;
  $('environment').value = 'upload';
  if (state.upload) $('file-summary').textContent = summarise(state.upload);
  if (rerender) render();
}

function wireDropZone() {
  const zone = $('drop-zone');
  const over = (e) => {
    e.preventDefault();
    zone.classList.add('over');
  };
  zone.addEventListener('dragenter', over);
  zone.addEventListener('dragover', over);
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (e) => {
    e.preventDefault();
    zone.classList.remove('over');
    if (e.dataTransfer && e.dataTransfer.files.length) takeFiles(e.dataTransfer.files);
  });
  // A file dropped next to the zone must not make the browser navigate away from the page.
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => e.preventDefault());
}

function wire() {
  $('files').addEventListener('change', (e) => takeFiles(e.target.files));
  $('environment-file').addEventListener('change', (e) => {
    if (e.target.files.length) useEnvironmentFile(e.target.files[0]);
  });
  const form = $('options-form');
  // Enter in a field fires both change and submit: one render for the two.
  let pending = null;
  const soon = () => {
    clearTimeout(pending);
    pending = setTimeout(render, 50);
  };
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    soon();
  });
  form.addEventListener('change', (e) => {
    if (e.target.id === 'environment-file') return;  // handled above
    if (e.target.id === 'token') {
      sessionStorage.setItem(TOKEN_KEY, $('token').value.trim());
      loadInfo();  // the lists may have been refused without it
    }
    syncControls();
    soon();
  });
  $('download-sheet').addEventListener('click', downloadSheet);
  wireDropZone();
  syncControls();
}

$('token').value = sessionStorage.getItem(TOKEN_KEY) || '';
wire();
loadInfo().finally(() => document.body.setAttribute('data-ready', 'true'));
