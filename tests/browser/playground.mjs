// The playground in headless Chromium: the page loads from the server alone, a Perlin tile and a
// texture tile are made, every image renders at its size, the 2×2 views repeat the tile, the map
// and a blend appear, a problem is shown as such; a screenshot is kept.
//   node playground.mjs BASE_URL SCREENSHOT.png TEXTURE.png
import assert from "node:assert/strict";
import { chromium } from "playwright-core";

const [base, screenshot, texture] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const foreign = [];
  const errors = [];
  page.on("request", (request) => {
    const url = request.url();
    if (!url.startsWith(base) && !url.startsWith("blob:") && !url.startsWith("data:")) foreign.push(url);
  });
  page.on("pageerror", (error) => errors.push(error.message));
  page.on("console", (message) => { if (message.type() === "error") errors.push(message.text()); });

  await page.goto(base + "/");
  await page.waitForSelector("html[data-ready=true]");

  // Sizes of what the page shows, read in the page.
  const sizes = () => page.evaluate(() => {
    const size = (id) => {
      const e = document.getElementById(id);
      return e instanceof HTMLImageElement ? [e.naturalWidth, e.naturalHeight] : [e.width, e.height];
    };
    return Object.fromEntries(["source-img", "tile-img", "source-2x2", "tile-2x2", "map-img",
                               "blend-img"].map((id) => [id, size(id)]));
  });
  const statusText = () => page.locator("#status").textContent();

  // A Perlin tile, 128², 3 variants.
  await page.selectOption("#size", "128");
  await page.fill("#variants", "3");
  await page.fill("#seed", "5");
  await page.click("#make-tile");
  await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("tile "));
  await page.waitForFunction(() => document.getElementById("map-img").complete &&
                                   document.getElementById("map-img").naturalWidth > 0);
  let s = await sizes();
  assert.deepEqual(s["source-img"], [128, 128]);
  assert.deepEqual(s["tile-img"], [128, 128]);
  assert.deepEqual(s["source-2x2"], [256, 256]);
  assert.deepEqual(s["tile-2x2"], [256, 256]);
  assert.deepEqual(s["map-img"], [1024, 512]);

  // The page's numbers are the API's, and the 2×2 view is the tile four times.
  const id = await page.locator("#tile-id").textContent();
  const info = await (await fetch(`${base}/v1/tiles/${id}`)).json();
  assert.equal(info.recipe.variants, 3);
  assert.equal(await page.locator("#tile-score").textContent(), info.metrics.seam_score.toFixed(2));
  const repeats = await page.evaluate(() => {
    const img = document.getElementById("tile-img");
    const plain = document.createElement("canvas");
    plain.width = img.naturalWidth;
    plain.height = img.naturalHeight;
    plain.getContext("2d").drawImage(img, 0, 0);
    const one = plain.getContext("2d").getImageData(0, 0, plain.width, plain.height).data;
    const tiled = document.getElementById("tile-2x2").getContext("2d");
    for (const [x, y] of [[0, 0], [plain.width, 0], [0, plain.height], [plain.width, plain.height]]) {
      const quarter = tiled.getImageData(x, y, plain.width, plain.height).data;
      for (let i = 0; i < one.length; ++i) if (one[i] !== quarter[i]) return false;
    }
    return true;
  });
  assert.ok(repeats, "the 2x2 view is not the tile repeated");

  // Every download link answers with an image.
  for (const link of ["#source-download", "#tile-download", "#map-download"]) {
    const href = await page.locator(link).getAttribute("href");
    const response = await fetch(new URL(href, base));
    assert.equal(response.status, 200, link);
    assert.equal(response.headers.get("content-type"), "image/png", link);
  }

  // A blend of the two sample textures through a 512×256 map.
  await page.fill("#map-width", "512");
  await page.fill("#map-height", "256");
  await page.click("#blend-form button[type=submit]");
  await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("blend of"));
  await page.waitForFunction(() => document.getElementById("blend-img").naturalWidth > 0);
  s = await sizes();
  assert.deepEqual(s["blend-img"], [512, 256]);
  const blendHref = await page.locator("#blend-download").getAttribute("href");
  assert.equal((await fetch(new URL(blendHref, base))).status, 200);

  // A tile from an uploaded texture (multipart), 128², its source a crop of the photograph.
  await page.check("input[name=source][value=texture]");
  await page.setInputFiles("#texture-file", texture);
  await page.click("#make-tile");
  await page.waitForFunction((old) => {
    const status = document.getElementById("status").textContent;
    return status.startsWith("tile ") && !status.startsWith("tile " + old);
  }, id);
  await page.waitForFunction(() => document.getElementById("tile-img").naturalWidth > 0);
  s = await sizes();
  assert.deepEqual(s["tile-img"], [128, 128]);
  assert.deepEqual(s["tile-2x2"], [256, 256]);
  await page.screenshot({ path: screenshot, fullPage: true });

  // A recipe the server refuses: its problem detail is shown, marked as an error.
  await page.check("input[name=source][value=perlin]");
  await page.evaluate(() => { document.getElementById("tile-form").noValidate = true; });
  await page.fill("#frequency", "0");
  await page.click("#make-tile");
  await page.waitForFunction(() => document.getElementById("status").classList.contains("error"));
  const problem = await statusText();
  assert.match(problem, /^422: .*frequency/);

  assert.deepEqual(foreign, [], "the page asked for addresses outside the server");
  assert.deepEqual(errors.filter((e) => !e.includes("422")), [], "errors in the page");
  console.log(`playground test: Perlin tile ${id}, texture tile, map, blend, problem shown; ` +
              `screenshot ${screenshot}`);
} catch (error) {
  failed = true;
  console.error(error);
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
