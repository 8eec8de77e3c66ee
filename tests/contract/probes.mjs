// Requests made from the document itself, so a parameter or recipe field is tested once it is
// documented: for each query parameter and each field of a JSON request body, its bounds
// (the bound → 2xx, one past it → 4xx), its enum (each value → 2xx, another → 4xx), its type,
// whether it is required, and its default (left out and given as the default → the same answer).
// What a probe needs besides the operation's base request is written down here, with why.

// A request each operation's probes start from: cheap to answer, and every required parameter.
export function baseRequests(f) {
  const tile = `/v1/tiles/${f.tile}`;
  const small = { width: "8", height: "8" };
  return {
    getTexture: { path: `/v1/textures/${f.tex}`, query: {} },
    getTile: { path: tile, query: {} },
    getTileImage: { path: `${tile}/image`, query: {} },
    getTileSource: { path: `${tile}/source`, query: {} },
    getTileMap: { path: `${tile}/map`, query: small },
    getTileBlend: { path: `${tile}/blend`, query: { a: f.tex, b: f.texRgba, ...small } },
    // Eight layers (the same tile eight times where tiles are listed), so that part=2 and
    // layer=8 are in range.
    getTileSplat: { path: `${tile}/splat`, query: { layers: "8", ...small } },
    getSplat: { path: "/v1/splat", query: { tiles: Array(8).fill(f.tile).join(","), ...small } },
    getBlend: { path: "/v1/blend", query: { tiles: `${f.tile},${f.tile}`, layers: `${f.tex},${f.tile}`, ...small } },
    getTileShade: { path: `${tile}/shade`, query: { fn: "marble", ...small } },
  };
}

// Values (or bounds: "minimum", "maximum") valid only together with another parameter's value.
const kQueryContext = {
  bits: { 16: { format: "png" }, 32: { format: "tiff" } },
  // The largest map side is over the largest png (the format's own limit, probed below).
  width: { maximum: { format: "tiff" } },
  height: { maximum: { format: "tiff" } },
};

// Parameters valid only beside another's value, in every probe of them (left out or given).
const kQueryAlongside = {
  // With arrangement cells, patch and sharpness are refused whatever their value.
  patch: { arrangement: "stochastic" },
  sharpness: { arrangement: "stochastic" },
};

// The same, for one operation's parameters: each shade option applies to some functions only.
const kQueryAlongsideOf = {
  getTileShade: { cover: { fn: "clouds" }, softness: { fn: "clouds" }, convention: { fn: "normal" } },
};

// Recipe bounds whose probe needs more than the base recipe, and the ones left out (with why).
const kBodyContext = {
  levels: { maximum: { skip: "12 levels need sides that are multiples of 4096 (a 4096x4096 tile)" } },
};

// The recipe each JSON body branch starts from: its required fields (a const, the first of an
// enum, or a fixture: `texture` is the RGBA texture), and a Perlin tile small enough to be cheap.
function bodyBase(branch, f) {
  const base = {};
  for (const name of branch.required ?? []) {
    const s = branch.properties[name] ?? {};
    base[name] = s.const ?? s.enum?.[0] ?? f[name === "texture" ? "texRgba" : name];
  }
  if (base.source === "perlin") Object.assign(base, { width: 64, height: 64 });
  return base;
}

const big = (v) => BigInt(v);
const isInt = (s) => s.type === "integer";

// Values one past each bound, the bounds themselves, and values of the wrong type.
function valueProbes(name, s) {
  const out = [];
  const add = (label, value, expect, role = String(value)) =>
    out.push({ label: `${name}=${label}`, value, expect, role });
  if (s.const !== undefined) return out;
  if (s.enum) {
    for (const v of s.enum) add(String(v), v, "2xx");
    add("(not in the enum)", isInt(s) ? Number(s.enum.reduce((a, b) => (a > b ? a : b))) + 1 : "zz", "4xx");
    return out;
  }
  switch (s.type) {
    case "integer": {
      if (s.minimum !== undefined) {
        add(`${s.minimum} (minimum)`, big(s.minimum), "2xx", "minimum");
        add(`${big(s.minimum) - 1n} (minimum − 1)`, big(s.minimum) - 1n, "4xx");
      }
      if (s.maximum !== undefined) {
        add(`${s.maximum} (maximum)`, big(s.maximum), "2xx", "maximum");
        add(`${big(s.maximum) + 1n} (maximum + 1)`, big(s.maximum) + 1n, "4xx");
      }
      if (s.multipleOf !== undefined && s.minimum !== undefined) {
        add(`${big(s.minimum) + 1n} (not a multiple of ${s.multipleOf})`, big(s.minimum) + 1n, "4xx");
      }
      add("1.5", 1.5, "4xx");
      add('"abc"', "abc", "4xx");
      return out;
    }
    case "number": {
      if (s.minimum !== undefined) add(`${s.minimum} (minimum)`, Number(s.minimum), "2xx", "minimum");
      if (s.minimum !== undefined) add(`${Number(s.minimum) - 0.25}`, Number(s.minimum) - 0.25, "4xx");
      if (s.exclusiveMinimum !== undefined) {
        add(`${s.exclusiveMinimum} (exclusive minimum)`, Number(s.exclusiveMinimum), "4xx");
        add(`${Number(s.exclusiveMinimum) + 0.001}`, Number(s.exclusiveMinimum) + 0.001, "2xx");
      }
      if (s.maximum !== undefined) add(`${s.maximum} (maximum)`, Number(s.maximum), "2xx", "maximum");
      if (s.maximum !== undefined) add(`${Number(s.maximum) + 0.25}`, Number(s.maximum) + 0.25, "4xx");
      add('"abc"', "abc", "4xx");
      return out;
    }
    case "boolean":
      add("true", true, "2xx");
      add("false", false, "2xx");
      add('"maybe"', "maybe", "4xx");
      return out;
    case "string":
      if (s.pattern) add('"zz" (not the pattern)', "zz", "4xx");
      return out;
  }
  return null;  // a type no probe knows: the caller reports it
}

const queryText = (query) =>
  Object.entries(query).map(([k, v]) => `${k}=${encodeURIComponent(String(v))}`).join("&");
const target = (path, query) => (Object.keys(query).length ? `${path}?${queryText(query)}` : path);
export const targetOf = (base) => target(base.path, base.query);

// The probes of one operation's parameters: [{name, method, target, headers, body, expect,
// sameAs}] where sameAs names a request whose answer must be the same bytes.
export function queryProbes(op, base) {
  const probes = [];
  const problems = [];
  const add = (name, query, expect, extra = {}) =>
    probes.push({ name: `${op.id}: ${name}`, target: target(base.path, query), expect, ...extra });
  for (const p of op.parameters) {
    if (p.in === "path") {
      if (p.schema?.pattern) {
        const path = base.path.split("/").map((seg, i) =>
          op.path.split("/")[i] === `{${p.name}}` ? "zz" : seg).join("/");
        probes.push({ name: `${op.id}: ${p.name} "zz" (not the pattern)`,
                      target: target(path, base.query), expect: "4xx" });
      }
      continue;
    }
    if (p.in !== "query") continue;
    const alongside = kQueryAlongsideOf[op.id]?.[p.name] ?? kQueryAlongside[p.name];
    const without = { ...base.query, ...alongside };
    delete without[p.name];
    if (p.required) {
      add(`${p.name} left out (required)`, without, "4xx");
    }
    const values = valueProbes(p.name, p.schema);
    if (values === null) problems.push(`${op.id}: no probe for ${p.name} of type ${p.schema.type}`);
    for (const v of values ?? []) {
      const context = kQueryContext[p.name]?.[v.role] ?? {};
      add(v.label, { ...without, ...context, [p.name]: v.value }, v.expect);
    }
    if (p.schema.default !== undefined) {
      add(`${p.name} left out`, without, "2xx");
      add(`${p.name}=${p.schema.default} (the default)`, { ...without, [p.name]: p.schema.default },
          "2xx", { sameAs: target(base.path, without) });
    }
  }
  add("an undocumented parameter", { ...base.query, nope: 1 }, "4xx");
  for (const probe of probes) probe.method = op.method;
  return { probes, problems };
}

// JSON with BigInt values written out whole (a seed's 2^64 − 1).
export function jsonText(value) {
  return JSON.stringify(value, (_, v) => (typeof v === "bigint" ? `__big:${v}` : v))
    .replace(/"__big:(-?\d+)"/g, "$1");
}

// The probes of a JSON request body whose schema is an object, or oneOf objects (one per
// source): each field with the base of the branch it belongs to, and the other branch's fields
// refused. `recipe` says which value the answer must echo back (the default, or the one sent).
export function bodyProbes(op, f) {
  const probes = [];
  const problems = [];
  const schema = op.requestBody?.content?.["application/json"]?.schema;
  if (!schema) return { probes, problems };
  const branches = schema.oneOf ?? [{}];
  const headers = { "Content-Type": "application/json" };
  const add = (name, body, expect, extra = {}) =>
    probes.push({ name: `${op.id}: ${name}`, method: op.method, target: op.path, headers,
                  body: jsonText(body), expect, ...extra });
  branches.forEach((branch, i) => {
    const required = [...(schema.required ?? []), ...(branch.required ?? [])];
    const base = bodyBase({ properties: { ...schema.properties, ...branch.properties }, required }, f);
    const own = i === 0 ? { ...schema.properties, ...branch.properties } : { ...branch.properties };
    const label = `${base.source} recipe`;
    for (const name of required) {
      const without = { ...base };
      delete without[name];
      add(`${label} without ${name} (required)`, without, "4xx");
    }
    for (const [name, s] of Object.entries(own)) {
      const values = valueProbes(name, s);
      if (values === null) problems.push(`${op.id}: no probe for the ${name} field of type ${s.type}`);
      for (const v of values ?? []) {
        const context = kBodyContext[name]?.[v.role];
        if (context?.skip) {
          console.log(`skip ${op.id}: ${label} ${v.label}: ${context.skip}`);
          continue;
        }
        add(`${label} ${v.label}`, { ...base, [name]: v.value }, v.expect,
            v.expect === "2xx" ? { recipe: [name, v.value] } : {});
      }
      if (s.default !== undefined && !(name in base)) {
        add(`${label} without ${name}`, base, "2xx", { recipe: [name, s.default] });
      }
    }
    add(`${label} with an undocumented field`, { ...base, nope: 1 }, "4xx");
    branches.forEach((other, j) => {
      if (j === i) return;
      for (const [name, s] of Object.entries(other.properties ?? {})) {
        if (name === "source") continue;
        const value = s.enum?.[0] ?? s.default ?? (name === "texture" ? f.texRgba : 1);
        add(`${label} with the ${other.title ?? j} field ${name}`, { ...base, [name]: value }, "4xx");
      }
    });
  });
  return { probes, problems };
}
