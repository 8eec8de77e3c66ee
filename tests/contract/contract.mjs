// The server against its OpenAPI document: every request below reaches a documented operation
// (or is refused as the document says: 404 off the documented paths, 405 with the documented
// methods as Allow), and gets a status, content type, body and headers the operation documents.
//   node contract.mjs SERVER_URL TESTDATA_DIR REQUEST_LOG
import { readFileSync, writeFileSync } from "node:fs";
import { send, rgbaPng, pngSize } from "./http.mjs";
import { loadDocument, conformance, mediaType } from "./document.mjs";
import { goodCases, badCases } from "./cases.mjs";
import { baseRequests, queryProbes, bodyProbes, targetOf } from "./probes.mjs";

const [base, testdata, requestLog] = process.argv.slice(2);
const api = await loadDocument(base);
const log = [];
let passed = 0, failed = 0;
function check(ok, what, detail = "") {
  if (ok) passed++;
  else {
    failed++;
    console.log(`FAIL ${what}${detail ? "\n     " + detail : ""}`);
  }
  return ok;
}
const statusIs = (expect, status) =>
  expect === undefined || (typeof expect === "number" ? status === expect : String(status)[0] === expect[0]);
const problemSchema = api.doc.components.schemas.Problem;

// Sends one request and checks the answer against the document; returns the answer.
async function request(c) {
  const res = await send(base, c);
  const media = mediaType(res.headers["content-type"]);
  log.push(`${c.method} ${c.target.slice(0, 300)}${c.target.length > 300 ? "…" : ""}` +
           `${c.body !== undefined ? ` [${Buffer.byteLength(c.body)} bytes${c.chunked ? ", chunked" : ""}]` : ""}` +
           ` → ${res.status} ${media}  (${c.name})`);
  const ops = api.matching(c.target);
  const op = ops.find((o) => o.method === c.method || (c.method === "HEAD" && o.method === "GET"));
  let failures = [];
  if (!statusIs(c.expect, res.status)) failures.push(`expected ${c.expect}, got ${res.status}`);
  if (op) {
    failures.push(...conformance(api, op, c.method, res));
  } else {
    // Off the documented operations: 404 off the paths, 405 (or 204 for OPTIONS) on them.
    const documented = ops.map((o) => o.method);
    if (documented.includes("GET")) documented.push("HEAD");
    const wanted = ops.length === 0 ? 404 : c.method === "OPTIONS" ? 204 : 405;
    if (res.status !== wanted) failures.push(`expected ${wanted} off the documented operations, got ${res.status}`);
    if (ops.length) {
      const allow = (res.headers.allow ?? "").split(",").map((m) => m.trim())
                        .filter((m) => m && m !== "OPTIONS").sort();
      if (allow.join() !== documented.sort().join()) {
        failures.push(`Allow '${res.headers.allow}' is not the documented methods ${documented.join(", ")}`);
      }
    }
    if (res.status !== 204) {
      if (media !== "application/problem+json") failures.push(`content type '${media}', not a problem`);
      else if (!api.validator(problemSchema)(JSON.parse(res.body))) failures.push("not a Problem: " + res.body);
    }
  }
  check(failures.length === 0, `${c.name}: ${c.method} ${c.target.slice(0, 100)} → ${res.status}`, failures.join("\n     "));
  return { ...res, op };
}
const bodyJson = (res) => JSON.parse(res.body.toString("utf8"));

// Fixtures, made through the API and checked like every other request.
const f = {
  brick: readFileSync(`${testdata}/brick.png`),
  jpeg: readFileSync(`${testdata}/rocket.jpg`),
  rgba: rgbaPng(64, 64),
  perlinRecipe: '{"source":"perlin","width":64,"height":64,"variants":2}',
};
const upload = (name, body, type = "image/png") =>
  request({ name, method: "POST", target: "/v1/textures", headers: { "Content-Type": type }, body, expect: 201 });
f.tex = bodyJson(await upload("upload a PNG", f.brick)).id;
f.texJpeg = bodyJson(await upload("upload a JPEG", f.jpeg, "image/jpeg")).id;
f.texRgba = bodyJson(await upload("upload an RGBA PNG", f.rgba)).id;
f.tile = bodyJson(await request({ name: "a Perlin tile", method: "POST", target: "/v1/tiles",
                                  headers: { "Content-Type": "application/json" },
                                  body: f.perlinRecipe, expect: 201 })).id;
// Validators as the server gives them (an ETag is opaque: it hashes the output contract too).
const etagOf = async (name, target) => (await request({ name, method: "GET", target, expect: 200 })).headers.etag;
f.texEtag = await etagOf("a texture's validator", `/v1/textures/${f.tex}`);
f.tileEtag = await etagOf("a tile's validator", `/v1/tiles/${f.tile}`);

// Which operations got a 2xx, and the statuses each got.
const seen = new Map(api.operations.map((o) => [o.id, new Set()]));
const note = (res) => res.op && seen.get(res.op.id).add(res.status);

for (const c of [...goodCases(f), ...badCases(f)]) note(await request(c));

// HEAD where GET is documented, and every other method on every documented path.
const bases = baseRequests(f);
const concrete = new Map();
for (const op of api.operations) {
  if (bases[op.id]) concrete.set(op.path, bases[op.id]);
  else if (!concrete.has(op.path)) concrete.set(op.path, { path: op.path, query: {} });
}
for (const path of api.pathsOf()) {
  const base = concrete.get(path);
  if (base.path.includes("{")) {
    check(false, `${path}: no concrete path to try its methods on; add a base request`);
    continue;
  }
  const documented = api.operations.filter((o) => o.path === path).map((o) => o.method);
  if (documented.includes("GET")) {
    const res = await request({ name: "HEAD", method: "HEAD", target: targetOf(base), expect: "2xx" });
    check(res.body.length === 0, `HEAD ${path} has no body`);
  }
  const target = base.path;
  for (const method of ["GET", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"]) {
    if (!documented.includes(method)) await request({ name: `${method} (undocumented)`, method, target });
  }
}

// Probes made from the documented parameters and request bodies.
const answers = new Map();
for (const op of api.operations) {
  const generated = [];
  if (op.parameters.length) {
    if (!bases[op.id]) {
      check(false, `${op.id} has parameters but no base request in probes.mjs: add one`);
    } else {
      const { probes, problems } = queryProbes(op, bases[op.id]);
      for (const p of problems) check(false, p);
      generated.push(...probes);
    }
  }
  if (op.requestBody) {
    const types = Object.keys(op.requestBody.content);
    if (!types.includes("application/json") && !types.some((t) => t.startsWith("image/") || t.startsWith("multipart/"))) {
      check(false, `${op.id}: no probes for a ${types.join(", ")} body`);
    }
    const { probes, problems } = bodyProbes(op, f);
    for (const p of problems) check(false, p);
    generated.push(...probes);
  }
  for (const probe of generated) {
    const res = await request(probe);
    note(res);
    answers.set(probe.target, res);
    if (probe.sameAs) {
      const other = answers.get(probe.sameAs);
      check(other && other.status === res.status && other.body.equals(res.body),
            `${probe.name}: the same answer as leaving it out`,
            other ? `${other.status} ${other.body.length} bytes vs ${res.status} ${res.body.length} bytes` : "");
    }
    if (probe.recipe && String(res.status)[0] === "2") {
      const [name, value] = probe.recipe;
      const text = res.body.toString("utf8");
      // Integers past 2^53 are compared as written; JSON.parse would round them.
      const exact = typeof value === "bigint" && !Number.isSafeInteger(Number(value));
      const echoed = exact ? text.includes(`"${name}":${value}`)
                           : bodyJson(res).recipe?.[name] === (typeof value === "bigint" ? Number(value) : value);
      check(echoed, `${probe.name}: the tile's recipe has ${name} ${value}`, text.slice(0, 300));
    }
  }
}

// A default read back from the bytes: a map left at its default size is that size.
const width = api.operations.find((o) => o.id === "getTileMap").parameters.find((p) => p.name === "width");
const defaultMap = await request({ name: "a map at the default width", method: "GET",
                                   target: `/v1/tiles/${f.tile}/map?height=8`, expect: 200 });
check(pngSize(defaultMap.body)?.width === Number(width.schema.default),
      `a map left at the default width is ${width.schema.default} wide`, JSON.stringify(pngSize(defaultMap.body)));

// Still up after all of it (a JPEG too wide once ended the process).
const health = await send(base, { target: "/healthz" }).catch((e) => ({ status: String(e) }));
check(health.status === 200, "the server is healthy after every request", String(health.status));

// Every documented operation answered with a 2xx at least once.
for (const [id, statuses] of seen) {
  check([...statuses].some((s) => s < 300), `${id} answered 2xx`, `statuses: ${[...statuses].join(", ") || "none"}`);
  console.log(`${id}: ${[...statuses].sort().join(", ")}`);
}

writeFileSync(requestLog, log.join("\n") + "\n");
console.log(`${log.length} requests (listed in ${requestLog})`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
