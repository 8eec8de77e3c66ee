// The playground in headless Chromium: the page loads from the server alone and opens with its
// default tile and map shown, a Perlin tile and a texture tile are made, every image renders at
// its size, the 2×2 views repeat the tile, the map and a blend appear, the arrangement toggle
// asks for stochastic maps and blends (and cells ones exactly as before), a problem is shown as
// such; a screenshot is kept.
//   node playground.mjs BASE_URL SCREENSHOT.png TEXTURE.png
import assert from "node:assert/strict";
import { chromium } from "playwright-core";

const [base, screenshot, texture] = process.argv.slice(2);
// Whether the server renders arrangement=stochastic on /map and /blend. While false, only the
// URLs the page asks for are checked, and the server must still refuse them: a server that takes
// them fails here until this is true, which checks the images the page shows too.
const serverTakesArrangement = true;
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
  const requests = [];  // [method, URL relative to base], in the order the page sent them
  page.on("request", (request) => {
    const url = request.url();
    if (!url.startsWith(base) && !url.startsWith("blob:") && !url.startsWith("data:")) foreign.push(url);
    if (url.startsWith(base)) requests.push([request.method(), url.slice(base.length)]);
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
                               "blend-img", "shade-img"].map((id) => [id, size(id)]));
  });
  const statusText = () => page.locator("#status").textContent();
  const loaded = (id) => page.waitForFunction((id) => document.getElementById(id).complete &&
                                              document.getElementById(id).naturalWidth > 0, id);
  const mapRequests = () => requests.filter(([m, u]) => m === "GET" && /^\/v1\/tiles\/[0-9a-f]+\/map\?/.test(u))
                                    .map(([, u]) => u);

  // Without a click: the form's default tile (Perlin, 256², 4 variants) and its 1024×512 map.
  await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("tile "));
  await loaded("tile-img");
  await loaded("map-img");
  let s = await sizes();
  assert.deepEqual(s["tile-img"], [256, 256]);
  assert.deepEqual(s["tile-2x2"], [512, 512]);
  assert.deepEqual(s["map-img"], [1024, 512]);
  const defaultId = await page.locator("#tile-id").textContent();
  assert.deepEqual(requests.filter(([m, u]) => m === "POST" && u === "/v1/tiles").length, 1);
  const defaultInfo = await (await fetch(`${base}/v1/tiles/${defaultId}`)).json();
  assert.equal(defaultInfo.recipe.source, "perlin");
  assert.equal(defaultInfo.recipe.variants, 4);
  // A cells map asks exactly what it asked before the arrangement toggle existed.
  assert.deepEqual(mapRequests(),
                   [`/v1/tiles/${defaultId}/map?width=1024&height=512&seed=0&compression=1`]);
  assert.ok(await page.locator("#stochastic-fields").isHidden());

  // A Perlin tile, 128², 3 variants.
  await page.selectOption("#size", "128");
  await page.fill("#variants", "3");
  await page.fill("#seed", "5");
  await page.click("#make-tile");
  await page.waitForFunction((old) => {
    const status = document.getElementById("status").textContent;
    return status.startsWith("tile ") && !status.startsWith("tile " + old);
  }, defaultId);
  await page.waitForFunction(() => document.getElementById("map-img").complete &&
                                   document.getElementById("map-img").naturalWidth > 0 &&
                                   document.getElementById("map-img").src.includes(
                                       document.getElementById("tile-id").textContent));
  s = await sizes();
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
  assert.ok(!blendHref.includes("arrangement"), blendHref);

  // The toggle: stochastic shows its fields and asks for the map again with its parameters.
  const params = (url) => Object.fromEntries(new URL(url, base).searchParams);
  const cellsMap = { width: "512", height: "256", seed: "0", compression: "1" };
  let mapAsked = page.waitForRequest((r) => r.url().includes(`/v1/tiles/${id}/map?`));
  await page.check("input[name=arrangement][value=stochastic]");
  assert.ok(await page.locator("#stochastic-fields").isVisible());
  let asked = (await mapAsked).url();
  assert.deepEqual(params(asked), { ...cellsMap, arrangement: "stochastic", sharpness: "1" });
  // What the server answers to the URL the page asked for.
  const stochasticAnswer = async (url, width, height, imageId) => {
    const response = await fetch(url);
    if (!serverTakesArrangement) {
      assert.equal(response.status, 400, "the server takes arrangement= now: set serverTakesArrangement");
      assert.equal((await response.json()).field, "arrangement");
      // The page says so, naming the image it could not load.
      await page.waitForFunction((path) => {
        const status = document.getElementById("status");
        return status.classList.contains("error") && status.textContent.endsWith(path);
      }, url.slice(base.length));
      return;
    }
    assert.equal(response.status, 200, url);
    assert.equal(response.headers.get("content-type"), "image/png", url);
    await page.waitForFunction(([id, url]) => {
      const img = document.getElementById(id);
      return img.complete && img.naturalWidth > 0 && img.src === url;
    }, [imageId, url]);
    assert.deepEqual((await sizes())[imageId], [width, height]);
  };
  await stochasticAnswer(asked, 512, 256, "map-img");

  // Patch and sharpness given, through the map form's button.
  await page.fill("#map-patch", "32");
  await page.fill("#map-sharpness", "2.5");
  mapAsked = page.waitForRequest((r) => r.url().includes(`/v1/tiles/${id}/map?`));
  await page.click("#map-form button[type=submit]");
  asked = (await mapAsked).url();
  assert.deepEqual(params(asked),
                   { ...cellsMap, arrangement: "stochastic", patch: "32", sharpness: "2.5" });
  await stochasticAnswer(asked, 512, 256, "map-img");

  // A blend takes the same arrangement.
  const blendAsked = page.waitForRequest((r) => r.url().includes(`/v1/tiles/${id}/blend?`));
  await page.click("#blend-form button[type=submit]");
  asked = (await blendAsked).url();
  const blendParams = params(asked);
  assert.deepEqual([blendParams.arrangement, blendParams.patch, blendParams.sharpness],
                   ["stochastic", "32", "2.5"]);
  await stochasticAnswer(asked, 512, 256, "blend-img");

  // Back to cells: the fields hide, and the map's URL is the cells one again, answered.
  mapAsked = page.waitForRequest((r) => r.url().includes(`/v1/tiles/${id}/map?`));
  await page.check("input[name=arrangement][value=cells]");
  assert.ok(await page.locator("#stochastic-fields").isHidden());
  asked = (await mapAsked).url();
  assert.equal(asked, `${base}/v1/tiles/${id}/map?width=512&height=256&seed=0&compression=1`);
  await page.waitForFunction((url) => {
    const img = document.getElementById("map-img");
    return img.complete && img.naturalWidth > 0 && img.src === url;
  }, asked);
  assert.deepEqual((await sizes())["map-img"], [512, 256]);

  // The function picker: each function asked for with the map's parameters, shown at its size.
  for (const fn of ["wood", "normal"]) {
    const shadeAsked = page.waitForRequest((r) => r.url().includes(`/v1/tiles/${id}/shade?`));
    await page.selectOption("#shade-fn", fn);
    asked = (await shadeAsked).url();
    assert.deepEqual(params(asked), { fn, ...cellsMap });
    const response = await fetch(asked);
    assert.equal(response.status, 200, asked);
    assert.equal(response.headers.get("content-type"), "image/png", asked);
    await page.waitForFunction((url) => {
      const img = document.getElementById("shade-img");
      return img.complete && img.naturalWidth > 0 && img.src === url;
    }, asked);
    assert.deepEqual((await sizes())["shade-img"], [512, 256]);
  }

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
  // A refused stochastic image is logged by the browser as a failed resource (400).
  const expected = (e) => e.includes("422") || (!serverTakesArrangement && e.includes("400"));
  assert.deepEqual(errors.filter((e) => !expected(e)), [], "errors in the page");
  console.log(`playground test: default tile ${defaultId} and map on load, Perlin tile ${id}, ` +
              `texture tile, map, blend, function picker, arrangement toggle (stochastic ` +
              `${serverTakesArrangement ? "rendered" : "URLs only; the server refuses them"}), ` +
              `problem shown; screenshot ${screenshot}`);
} catch (error) {
  failed = true;
  console.error(error);
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
