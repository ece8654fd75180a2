// Offline validation of Kubernetes manifests against the API schemas, no cluster needed:
//   1. kubernetes-models: each object through its kind's JSON schema (types, required fields);
//   2. kubernetes-types + `tsc --noEmit --strict`: each object as a typed object literal, so a
//      field the API does not have (a typo) fails too, which the schemas of 1 let through.
// Usage as a program: node validate.mjs FILE.yaml... (exit 1 when any document fails).
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { basename, dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { parseAllDocuments } from "yaml";

const here = dirname(fileURLToPath(import.meta.url));

// "apps/v1" -> { group: "apps", version: "v1" }; "v1" -> core.
function splitApiVersion(apiVersion) {
  const i = apiVersion.lastIndexOf("/");
  return i < 0 ? { group: "", version: apiVersion }
               : { group: apiVersion.slice(0, i), version: apiVersion.slice(i + 1) };
}

// The documents of a YAML file, as plain objects; a YAML syntax error is an error entry.
export function loadDocuments(file) {
  const docs = parseAllDocuments(readFileSync(file, "utf8"));
  return docs.filter((d) => d.contents !== null).map((d, index) => ({
    file, index,
    errors: d.errors.map((e) => `YAML: ${e.message}`),
    object: d.errors.length ? null : d.toJS(),
  }));
}

async function modelErrors(object) {
  if (!object || typeof object.apiVersion !== "string" || typeof object.kind !== "string")
    return ["apiVersion and kind must be strings"];
  const { group, version } = splitApiVersion(object.apiVersion);
  const path = group ? `kubernetes-models/${group}/${version}` : `kubernetes-models/${version}`;
  let Model;
  try {
    Model = (await import(path))[object.kind];
  } catch {
    Model = undefined;
  }
  if (!Model) return [`kubernetes-models has no ${object.apiVersion} ${object.kind}`];
  try {
    new Model(object).validate();
    return [];
  } catch (e) {
    return [`schema: ${e.message}`];
  }
}

// kubernetes-types names groups without ".k8s.io" and the core group "core".
function typesModule(apiVersion) {
  const { group, version } = splitApiVersion(apiVersion);
  return `kubernetes-types/${group ? group.replace(/\.k8s\.io$/, "") : "core"}/${version}`;
}

// Type-checks every object in one tsc run; returns one list of errors per entry.
function typeErrors(entries) {
  const out = entries.map(() => []);
  const dir = mkdtempSync(join(tmpdir(), "swatchd-manifests-"));
  try {
    const files = [];
    entries.forEach((e, i) => {
      if (!e.object || typeof e.object.kind !== "string") return;
      const name = `doc${i}.ts`;
      writeFileSync(join(dir, name),
        `import type { ${e.object.kind} } from "${typesModule(e.object.apiVersion)}";\n` +
        `export const doc: ${e.object.kind} = ${JSON.stringify(e.object, null, 2)};\n`);
      files.push(name);
    });
    if (!files.length) return out;
    writeFileSync(join(dir, "tsconfig.json"), JSON.stringify({
      compilerOptions: {
        strict: true, noEmit: true, module: "es2022", moduleResolution: "bundler",
        target: "es2022", skipLibCheck: true, types: [],
        baseUrl: ".", paths: { "kubernetes-types/*": [join(here, "node_modules/kubernetes-types/*")] },
      },
      files,
    }));
    let text = "";
    try {
      execFileSync(process.execPath, [join(here, "node_modules/typescript/bin/tsc"), "-p", dir,
                                      "--pretty", "false"], { encoding: "utf8" });
    } catch (e) {
      text = `${e.stdout ?? ""}${e.stderr ?? ""}`;
      if (!text.trim()) throw e;
    }
    for (const line of text.split("\n")) {
      const m = /doc(\d+)\.ts\((\d+),\d+\): error (TS\d+: .*)/.exec(line);
      if (m) out[Number(m[1])].push(`types: ${m[3]}`);
      else if (/error TS/.test(line)) throw new Error(`tsc: ${line}`);
    }
    return out;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

// Validates the documents of the given YAML files: [{file, index, kind, name, errors}].
export async function validateEntries(entries) {
  const types = typeErrors(entries);
  return Promise.all(entries.map(async (e, i) => ({
    file: e.file, index: e.index,
    kind: e.object?.kind, name: e.object?.metadata?.name,
    errors: e.errors.length ? e.errors : [...(await modelErrors(e.object)), ...types[i]],
  })));
}

export async function validateFiles(files) {
  return validateEntries(files.flatMap(loadDocuments));
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const results = await validateFiles(process.argv.slice(2));
  let bad = 0;
  for (const r of results) {
    const what = `${basename(r.file)}#${r.index} ${r.kind ?? "?"}/${r.name ?? "?"}`;
    if (r.errors.length) {
      ++bad;
      for (const e of r.errors) console.log(`FAIL ${what}: ${e}`);
    } else {
      console.log(`ok   ${what}`);
    }
  }
  process.exit(bad ? 1 : 0);
}
