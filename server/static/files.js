// Which of the files a user chose or dropped make up the upload: the one .gltf or .glb, the
// resources its buffers and images name by uri, and an .hdr/.exr environment map. The request
// is multipart/form-data as server/multipart.hpp reads it: the asset as part "gltf", each
// resource as a part whose name and filename are the uri the glTF uses.

const MODEL = /\.(gltf|glb)$/i;
const ENVIRONMENT = /\.(hdr|exr)$/i;

// Sorts a FileList into { model, environment, others, errors }.
export function classifyFiles(fileList) {
  const files = Array.from(fileList);
  const models = files.filter((f) => MODEL.test(f.name));
  const environments = files.filter((f) => ENVIRONMENT.test(f.name));
  const others = files.filter((f) => !MODEL.test(f.name) && !ENVIRONMENT.test(f.name));
  const errors = [];
  if (models.length > 1) {
    errors.push(`Choose one .gltf or .glb at a time (got ${models.map((f) => f.name).join(', ')}).`);
  }
  if (environments.length > 1) {
    errors.push(`Choose one environment map at a time (got ${environments.map((f) => f.name).join(', ')}).`);
  }
  if (models.length === 0 && others.length > 0) {
    errors.push('The files hold no .gltf or .glb: add the asset itself.');
  }
  return { model: models[0] || null, environment: environments[0] || null, others, errors };
}

// The JSON text of a .gltf, or of a .glb's first chunk; null when there is none to read.
async function gltfJsonText(file) {
  if (/\.gltf$/i.test(file.name)) return file.text();
  const bytes = new DataView(await file.arrayBuffer());
  if (bytes.byteLength < 20 || bytes.getUint32(0, true) !== 0x46546c67) return null;  // "glTF"
  const length = bytes.getUint32(12, true);
  if (bytes.getUint32(16, true) !== 0x4e4f534a || 20 + length > bytes.byteLength) return null;
  return new TextDecoder().decode(new Uint8Array(bytes.buffer, 20, length));
}

// Every external uri of buffers and images (data: URIs are inside the asset already).
function externalUris(json) {
  const uris = [];
  for (const key of ['buffers', 'images']) {
    const list = json && Array.isArray(json[key]) ? json[key] : [];
    for (const item of list) {
      if (item && typeof item.uri === 'string' && !/^data:/i.test(item.uri) && !uris.includes(item.uri)) {
        uris.push(item.uri);
      }
    }
  }
  return uris;
}

function decoded(uri) {
  try {
    return decodeURIComponent(uri);
  } catch {
    return uri;
  }
}

// The chosen file a uri names: by its path inside a chosen folder, else by its file name.
function fileForUri(uri, files) {
  const path = decoded(uri).replace(/^\.\//, '');
  const base = path.split('/').pop();
  return files.find((f) => f.webkitRelativePath && f.webkitRelativePath.endsWith('/' + path))
      || files.find((f) => f.name === path)
      || files.find((f) => f.name === base)
      || null;
}

// { model, resources: [[uri, File]], missing: [uri], unused: [File] } for the chosen model and
// the other files. A glTF that does not parse is still sent: the server says what is wrong.
export async function resolveResources(model, others) {
  let json = null;
  try {
    const text = await gltfJsonText(model);
    json = text === null ? null : JSON.parse(text);
  } catch {
    json = null;
  }
  if (json === null) {
    return { model, resources: others.map((f) => [f.name, f]), missing: [], unused: [] };
  }
  const resources = [];
  const missing = [];
  for (const uri of externalUris(json)) {
    const file = fileForUri(uri, others);
    if (file) resources.push([uri, file]);
    else missing.push(uri);
  }
  const used = new Set(resources.map(([, f]) => f));
  return { model, resources, missing, unused: others.filter((f) => !used.has(f)) };
}

// The multipart body of POST /v1/swatches.
export function uploadBody(upload, environmentFile) {
  const body = new FormData();
  body.append('gltf', upload.model, upload.model.name);
  for (const [uri, file] of upload.resources) body.append(uri, file, uri);
  if (environmentFile) body.append('environment', environmentFile, environmentFile.name);
  return body;
}
