// The served OpenAPI document: the same bytes as api/openapi.yaml, valid for swagger-parser,
// clean for Redocly's recommended-strict rules (no error and no warning), and rendered to one HTML page
// that loads nothing from elsewhere.
//   node validate.mjs SERVER_URL SOURCE_DOCUMENT ARTIFACTS_DIR
import { execFileSync } from "node:child_process";
import { copyFileSync, readFileSync, writeFileSync, mkdirSync, mkdtempSync, statSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { tmpdir } from "node:os";
import SwaggerParser from "@apidevtools/swagger-parser";
import { chromium } from "playwright-core";

const [base, sourcePath, artifacts] = process.argv.slice(2);
const kAttributionLogo = /^https:\/\/cdn\.redoc\.ly\/redoc\/logo-mini(-full)?\.svg$/;
let passed = 0, failed = 0;
function check(ok, what, detail = "") {
  if (ok) passed++;
  else failed++;
  console.log(`${ok ? "ok  " : "FAIL"} ${what}${ok || !detail ? "" : "\n     " + detail}`);
}

const res = await fetch(base + "/openapi.yaml");
const served = await res.text();
check(res.status === 200, "GET /openapi.yaml answers 200", `got ${res.status}`);
check(served === readFileSync(sourcePath, "utf8"), "the served document is api/openapi.yaml");
const work = mkdtempSync(join(tmpdir(), "blendtile-openapi-"));
const docPath = join(work, "openapi.yaml");
writeFileSync(docPath, served);

try {
  const api = await SwaggerParser.validate(docPath);
  check(api.openapi.startsWith("3.1."), "swagger-parser: a valid OpenAPI 3.1 document",
        `openapi: ${api.openapi}`);
} catch (e) {
  check(false, "swagger-parser: a valid OpenAPI 3.1 document", e.message);
}

// Redocly exits non-zero on errors only, so its JSON report is read for warnings too. It sends
// no telemetry and looks for no update.
const redocly = join(dirname(fileURLToPath(import.meta.url)), "node_modules/.bin/redocly");
const quiet = { ...process.env, REDOCLY_TELEMETRY: "off", REDOCLY_SUPPRESS_NOTIFICATIONS: "true" };
function run(args) {
  try {
    const out = execFileSync(redocly, args, { encoding: "utf8", stdio: "pipe", env: quiet });
    return { code: 0, out };
  } catch (e) {
    return { code: e.status, out: String(e.stdout), err: String(e.stderr) };
  }
}
const lint = run(["lint", "--format=json", "--extends=recommended-strict", docPath]);
let report = null;
try {
  report = JSON.parse(lint.out);
} catch {
  check(false, "redocly lint gives a report", lint.err ?? lint.out);
}
if (report) {
  const problems = report.problems.map(
    (p) => `${p.severity} ${p.ruleId} ${p.location?.[0]?.pointer ?? ""}: ${p.message}`);
  check(problems.length === 0, "redocly lint (recommended-strict): no error, no warning",
        problems.join("\n     "));
}

// The rendered reference, kept beside the build's other artifacts.
mkdirSync(artifacts, { recursive: true });
const html = join(artifacts, "api-reference.html");
const built = run(["build-docs", docPath, "--disableGoogleFont", "--output", html]);
// Redocly 1's page takes Redoc's script from its CDN; the same script comes with it in the redoc
// package, so the page is pointed at a copy beside it and opens offline.
const redocScript = /<script src="https:\/\/cdn\.redocly\.com\/redoc\/[^"]*\/redoc\.standalone\.js"><\/script>/;
try {
  const local = join(dirname(fileURLToPath(import.meta.url)), "node_modules/redoc/bundles/redoc.standalone.js");
  copyFileSync(local, join(artifacts, "redoc.standalone.js"));
  writeFileSync(html, readFileSync(html, "utf8").replace(redocScript, '<script src="redoc.standalone.js"></script>'));
} catch {}
let size = 0;
try {
  size = statSync(html).size;
} catch {}
check(built.code === 0 && size > 10000, `redocly build-docs renders ${html}`,
      `exit ${built.code}, ${size} bytes ${built.err ?? ""}`);
if (size > 0) {
  const page = readFileSync(html, "utf8");
  for (const op of ["createTile", "getTileMap", "getTileBlend"]) {
    check(page.includes(op), `the rendered page documents ${op}`);
  }
  const external = page.match(/<(script|link)\b[^>]*\b(src|href)="(https?:)?\/\/[^"]*"/g) ?? [];
  check(external.length === 0, "the rendered page refers to nothing elsewhere", external.join(" "));
  await render(html, join(artifacts, "api-reference.png"));
}

// The page in headless Chromium, offline: it shows the operations and logs no error; the one
// thing it asks for elsewhere is Redoc's attribution logo in the sidebar's foot (always drawn,
// hidden when it does not load: kAttributionLogo). A screenshot is kept.
async function render(html, screenshot) {
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync"],
  });
  try {
    const tab = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const foreign = [], errors = [];
    // Nothing leaves the machine: every request past the page itself is aborted here, unsent.
    await tab.route(/^(https?|wss?):/, (route) => route.abort());
    tab.on("request", (r) => {
      if (!/^(file|data|blob|about):/.test(r.url()) && !kAttributionLogo.test(r.url())) {
        foreign.push(r.url());
      }
    });
    // React's #418 and #423: it finds the page Redocly 1 pre-rendered unlike its own first render
    // and renders it anew on the client (the operations check below sees the result). Any other
    // error counts.
    const rerender = (text) => /Minified React error #(418|423)[;:]/.test(text);
    tab.on("pageerror", (e) => rerender(e.message) || errors.push(e.message));
    tab.on("console", (m) => {
      const logo = kAttributionLogo.test(m.location()?.url ?? "");
      if (m.type() === "error" && !logo && !rerender(m.text())) errors.push(m.text());
    });
    await tab.goto("file://" + html);
    const shown = await tab.getByText("Create a repeatable tile from a recipe").first()
      .waitFor({ timeout: 30000 }).then(() => true, () => false);
    check(shown, "Chromium shows the rendered operations");
    await tab.screenshot({ path: screenshot });
    check(foreign.length === 0, "the rendered page loads nothing else from elsewhere",
          foreign.join(" "));
    check(errors.length === 0, "the rendered page logs no error", errors.join("\n     "));
  } finally {
    await browser.close();
  }
}

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
