// deploy/k8s: every manifest valid against the Kubernetes schemas, the Kustomize base complete,
// the pieces consistent with each other and with deploy/Containerfile; broken manifests refused.
import assert from "node:assert/strict";
import { execFileSync, spawnSync } from "node:child_process";
import { readdirSync, readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { test } from "node:test";
import { fileURLToPath } from "node:url";
import { parse, parseAllDocuments } from "yaml";
import { loadDocuments, validateEntries, validateFiles } from "./validate.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, "..", "..");
const k8s = join(root, "deploy", "k8s");
const resourceFiles = readdirSync(k8s).filter((f) => /\.ya?ml$/.test(f) && f !== "kustomization.yaml").sort();
const objects = resourceFiles.flatMap((f) => loadDocuments(join(k8s, f))).map((e) => e.object);
const one = (kind) => {
  const found = objects.filter((o) => o?.kind === kind);
  assert.equal(found.length, 1, `exactly one ${kind} in deploy/k8s`);
  return found[0];
};

function assertAllValid(results) {
  assert.ok(results.length > 0, "no documents");
  const failures = results.filter((r) => r.errors.length)
    .map((r) => `${r.file}#${r.index} ${r.kind}/${r.name}: ${r.errors.join("; ")}`);
  assert.deepEqual(failures, []);
}

test("every deploy/k8s resource passes the schema and the typed check", async () => {
  assertAllValid(await validateFiles(resourceFiles.map((f) => join(k8s, f))));
});

test("kustomization.yaml lists exactly the resource files of deploy/k8s", () => {
  const kustomization = parse(readFileSync(join(k8s, "kustomization.yaml"), "utf8"));
  assert.equal(kustomization.kind, "Kustomization");
  assert.deepEqual([...kustomization.resources].sort(), resourceFiles);
});

const kubectl = spawnSync("kubectl", ["version", "--client"], { encoding: "utf8" });
test("kubectl kustomize renders the base into valid objects",
     { skip: kubectl.status === 0 ? false : "kubectl is not installed; the per-file checks cover each resource" },
     async () => {
  const rendered = execFileSync("kubectl", ["kustomize", k8s], { encoding: "utf8" });
  const entries = parseAllDocuments(rendered).map((d, index) => ({
    file: "kubectl kustomize", index, errors: d.errors.map((e) => e.message), object: d.toJS(),
  }));
  assert.equal(entries.length, objects.length);
  assertAllValid(await validateEntries(entries));
});

test("probes: startup and readiness on /readyz, liveness on /healthz, at the container port", () => {
  const c = one("Deployment").spec.template.spec.containers[0];
  const portName = c.ports[0].name;
  for (const [probe, path] of [["startupProbe", "/readyz"], ["readinessProbe", "/readyz"], ["livenessProbe", "/healthz"]]) {
    assert.equal(c[probe]?.httpGet?.path, path, probe);
    assert.equal(c[probe].httpGet.port, portName, `${probe} port`);
  }
  const svc = one("Service");
  assert.equal(svc.spec.ports[0].targetPort, portName);
});

test("the container port and user are the image's (deploy/Containerfile EXPOSE and USER)", () => {
  const containerfile = readFileSync(join(root, "deploy", "Containerfile"), "utf8");
  const exposed = [...containerfile.matchAll(/^EXPOSE\s+(\d+)/gm)].map((m) => Number(m[1]));
  const user = /^USER\s+(\d+)(?::(\d+))?/m.exec(containerfile);
  assert.equal(exposed.length, 1, "one EXPOSE");
  assert.ok(user, "a numeric USER");
  const pod = one("Deployment").spec.template.spec;
  assert.equal(pod.containers[0].ports[0].containerPort, exposed[0]);
  assert.equal(pod.securityContext.runAsNonRoot, true);
  assert.equal(pod.securityContext.runAsUser, Number(user[1]));
  assert.notEqual(pod.securityContext.runAsUser, 0);
  assert.equal(pod.containers[0].securityContext.allowPrivilegeEscalation, false);
});

test("the Prometheus annotations name /metrics at the container port", () => {
  const template = one("Deployment").spec.template;
  const a = template.metadata.annotations ?? {};
  assert.equal(a["prometheus.io/scrape"], "true");
  assert.equal(a["prometheus.io/path"], "/metrics");
  assert.equal(Number(a["prometheus.io/port"]), template.spec.containers[0].ports[0].containerPort);
});

test("terminationGracePeriodSeconds covers preStop, the drain grace and a margin", () => {
  const pod = one("Deployment").spec.template.spec;
  const preStop = pod.containers[0].lifecycle.preStop.exec.command;
  assert.equal(preStop[0], "/bin/sleep");
  const drainMs = Number(one("ConfigMap").data.SWATCHD_DRAIN_GRACE_MS);
  assert.ok(drainMs > 0, "SWATCHD_DRAIN_GRACE_MS set");
  assert.ok(pod.terminationGracePeriodSeconds >= Number(preStop[1]) + drainMs / 1000 + 5,
            `${pod.terminationGracePeriodSeconds} s < preStop ${preStop[1]} s + drain ${drainMs} ms + 5 s`);
});

test("limits come from the ConfigMap as SWATCHD_* variables", () => {
  const cm = one("ConfigMap");
  const c = one("Deployment").spec.template.spec.containers[0];
  assert.deepEqual(c.envFrom.map((e) => e.configMapRef?.name), [cm.metadata.name]);
  for (const [key, value] of Object.entries(cm.data)) {
    assert.match(key, /^SWATCHD_[A-Z_]+$/);
    assert.match(value, /^\d+$/, key);
  }
});

test("Service, PDB and HPA select the Deployment's pods; requests equal limits", () => {
  const d = one("Deployment");
  const labels = d.spec.template.metadata.labels;
  const matches = (selector) => Object.entries(selector).every(([k, v]) => labels[k] === v);
  assert.deepEqual(d.spec.selector.matchLabels, labels);
  assert.ok(matches(one("Service").spec.selector));
  assert.ok(matches(one("PodDisruptionBudget").spec.selector.matchLabels));
  const hpa = one("HorizontalPodAutoscaler");
  assert.deepEqual([hpa.spec.scaleTargetRef.kind, hpa.spec.scaleTargetRef.name], ["Deployment", d.metadata.name]);
  assert.equal(hpa.spec.metrics[0].resource.name, "cpu");
  const r = d.spec.template.spec.containers[0].resources;
  assert.deepEqual(r.requests, r.limits);  // CPU quota = request: LP_NUM_THREADS follows it
});

// ---- the validator refuses broken manifests (tests/manifests/broken/) ------------------------

test("an unknown field fails the typed check though the schema lets it through", async () => {
  const results = await validateFiles([join(here, "broken", "unknown-field.yaml")]);
  assert.equal(results.length, 2);
  for (const [r, field] of [[results[0], "replica"], [results[1], "readinesProbe"]]) {
    assert.ok(r.errors.every((e) => e.startsWith("types:")), r.errors.join("; "));
    assert.ok(r.errors.some((e) => e.includes(`'"${field}"' does not exist`)), r.errors.join("; "));
  }
});

test("a missing required field fails the schema check, naming the field", async () => {
  const [r] = await validateFiles([join(here, "broken", "missing-required.yaml")]);
  assert.ok(r.errors.some((e) => e.startsWith("schema:") && e.includes("required property selector")), r.errors.join("; "));
  assert.ok(r.errors.some((e) => e.startsWith("types:") && e.includes("'name' is missing")), r.errors.join("; "));
});

test("a value of the wrong type fails both checks", async () => {
  const [r] = await validateFiles([join(here, "broken", "wrong-type.yaml")]);
  assert.ok(r.errors.some((e) => e.startsWith("schema:") && e.includes("port must be integer")), r.errors.join("; "));
  assert.ok(r.errors.some((e) => e.startsWith("types:") && e.includes("not assignable to type 'number'")), r.errors.join("; "));
});

test("the command-line validator exits 1 on a broken file and 0 on the base", () => {
  const run = (files) => spawnSync(process.execPath, [join(here, "validate.mjs"), ...files], { encoding: "utf8" });
  const bad = run([join(here, "broken", "wrong-type.yaml")]);
  assert.equal(bad.status, 1, bad.stdout);
  assert.match(bad.stdout, /^FAIL wrong-type\.yaml#0 Service\/broken/m);
  const good = run(resourceFiles.map((f) => join(k8s, f)));
  assert.equal(good.status, 0, good.stdout);
});
