// The served OpenAPI document as the contract test uses it: its operations (path, method,
// parameters, responses), which operation a request reaches, and whether an answer is one the
// operation documents (status, content type, JSON body against the schema, header values).
import SwaggerParser from "@apidevtools/swagger-parser";
import Ajv2020 from "ajv/dist/2020.js";
import addFormats from "ajv-formats";
import YAML from "yaml";

export const kMethods = ["get", "put", "post", "delete", "options", "head", "patch", "trace"];

// Resolves a local "$ref" in the document parsed with exact integers (BigInt), whose bounds
// past 2^53 (a seed's 2^64 − 1) the probes need as written.
function resolver(exact) {
  const at = (ref) =>
    ref.slice(2).split("/").reduce((o, k) => o[k.replaceAll("~1", "/").replaceAll("~0", "~")], exact);
  const deref = (node) => {
    if (Array.isArray(node)) return node.map(deref);
    if (node === null || typeof node !== "object") return node;
    if (typeof node.$ref === "string") return deref(at(node.$ref));
    return Object.fromEntries(Object.entries(node).map(([k, v]) => [k, deref(v)]));
  };
  return deref;
}

export async function loadDocument(base) {
  const text = await (await fetch(base + "/openapi.yaml")).text();
  const doc = await SwaggerParser.dereference(YAML.parse(text));
  const deref = resolver(YAML.parse(text, { intAsBigInt: true }));
  const ajv = new Ajv2020({ allErrors: true, strict: true });
  addFormats(ajv);
  ajv.addFormat("binary", true);
  const operations = [];
  for (const [path, item] of Object.entries(doc.paths)) {
    const exactItem = deref({ $ref: "#/paths/" + path.replaceAll("~", "~0").replaceAll("/", "~1") });
    const pattern = new RegExp("^" + path.replace(/\{[^}]+\}/g, "[^/]*") + "$");
    for (const method of kMethods) {
      if (!item[method]) continue;
      const byName = new Map();
      for (const p of [...(exactItem.parameters ?? []), ...(exactItem[method].parameters ?? [])]) {
        byName.set(`${p.in}:${p.name}`, p);
      }
      operations.push({
        id: item[method].operationId,
        path,
        method: method.toUpperCase(),
        pattern,
        parameters: [...byName.values()],
        responses: item[method].responses,
        requestBody: exactItem[method].requestBody,
      });
    }
  }
  const validators = new Map();
  const validator = (schema) => {
    if (!validators.has(schema)) validators.set(schema, ajv.compile(schema));
    return validators.get(schema);
  };
  const pathsOf = () => Object.keys(doc.paths);
  // The server percent-decodes a path before matching it (the document says so).
  const matching = (target) => {
    let path = target.split("?")[0];
    try {
      path = decodeURIComponent(path);
    } catch {}
    return operations.filter((op) => op.pattern.test(path));
  };
  return { text, doc, operations, matching, validator, pathsOf, ajv };
}

export function mediaType(value) {
  return (value ?? "").split(";")[0].trim().toLowerCase();
}

function listed(content, media) {
  return Object.keys(content).some((k) => {
    const key = k.toLowerCase();
    return key === media || key === "*/*" || (key.endsWith("/*") && media.startsWith(key.slice(0, -1)));
  });
}

// The failures of an answer against what `op` documents; none when it conforms.
export function conformance(api, op, method, res) {
  const failures = [];
  const status = String(res.status);
  const documented = op.responses[status] ?? op.responses[status[0] + "XX"] ?? op.responses.default;
  if (!documented) {
    return [`status ${status} is not documented (documented: ${Object.keys(op.responses).join(", ")})`];
  }
  const media = mediaType(res.headers["content-type"]);
  const content = documented.content;
  if (!content) {
    if (res.body.length) failures.push(`status ${status} documents no body, got ${res.body.length} bytes`);
  } else if (!listed(content, media)) {
    failures.push(`content type '${media}' is not documented for ${status} ` +
                  `(documented: ${Object.keys(content).join(", ")})`);
  } else if (method !== "HEAD" && (media === "application/json" || media.endsWith("+json"))) {
    let body;
    try {
      body = JSON.parse(res.body.toString("utf8"));
    } catch (e) {
      failures.push(`${media} body is not JSON: ${e.message}`);
    }
    const schema = content[media]?.schema;
    if (body !== undefined && schema) {
      const validate = api.validator(schema);
      if (!validate(body)) {
        failures.push(`body does not match the schema: ${api.ajv.errorsText(validate.errors)} ` +
                      res.body.toString("utf8").slice(0, 300));
      }
    }
    if (res.status === 404 && typeof body?.detail === "string" && body.detail.startsWith("no route")) {
      failures.push(`the documented path is not routed: ${body.detail}`);
    }
  }
  for (const [name, header] of Object.entries(documented.headers ?? {})) {
    const value = res.headers[name.toLowerCase()];
    if (value === undefined || !header.schema) continue;
    const typed = ["integer", "number"].includes(header.schema.type) && /^-?\d+(\.\d+)?$/.test(value)
                      ? Number(value)
                      : value;
    const validate = api.validator(header.schema);
    if (!validate(typed)) {
      failures.push(`header ${name}: '${value}' ${api.ajv.errorsText(validate.errors)}`);
    }
  }
  return failures;
}
