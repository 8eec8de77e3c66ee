// The playground in headless Chromium: the page loads from the server alone and opens with its
// default tile and map shown, a Perlin tile and a texture tile are made, every image renders at
// its size, the 2×2 views repeat the tile, the map and a blend appear, the arrangement toggle
// asks for stochastic maps and blends (and cells ones exactly as before), a problem is shown as
// such; a colour tile (channel rgb) of the texture has three channels that differ; the splat
// panel shows as many layer maps as layers asked, each the server's answer to its URL, and the
// RGB of the splat's first part; a screenshot is kept.
//   node playground.mjs BASE_URL SCREENSHOT.png TEXTURE.png
import assert from "node:assert/strict";
import http from "node:http";
import { inflateSync } from "node:zlib";
import { chromium } from "playwright-core";

// A plain PNG decoder (8 bits, not interlaced) for the server's bytes, independent of the browser.
function decodePng(bytes) {
  const png = Buffer.from(bytes);
  assert.equal(png.readUInt32BE(0), 0x89504e47, "not a PNG");
  let offset = 8, width = 0, height = 0, depth = 0, type = 0;
  const idat = [];
  while (offset < png.length) {
    const length = png.readUInt32BE(offset);
    const kind = png.toString("latin1", offset + 4, offset + 8);
    const data = png.subarray(offset + 8, offset + 8 + length);
    if (kind === "IHDR") {
      [width, height, depth, type] = [data.readUInt32BE(0), data.readUInt32BE(4), data[8], data[9]];
      assert.equal(data[12], 0, "interlaced PNG");
    } else if (kind === "IDAT") {
      idat.push(data);
    } else if (kind === "IEND") {
      break;
    }
    offset += 12 + length;
  }
  assert.equal(depth, 8);
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[type];
  const stride = width * channels;
  const raw = inflateSync(Buffer.concat(idat));
  const pixels = new Uint8Array(stride * height);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1);
    for (let x = 0; x < stride; ++x) {
      const left = x >= channels ? pixels[y * stride + x - channels] : 0;
      const up = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const corner = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      const pa = Math.abs(up - corner), pb = Math.abs(left - corner);
      const pc = Math.abs(left + up - 2 * corner);
      const paeth = pa <= pb && pa <= pc ? left : pb <= pc ? up : corner;
      const predictor = [0, left, up, (left + up) >> 1, paeth][filter];
      assert.notEqual(predictor, undefined, "PNG filter " + filter);
      pixels[y * stride + x] = (line[x] + predictor) & 255;
    }
  }
  return { width, height, channels, pixels };
}
// On a connection of its own: the page's pixel reads between requests outlast the server's
// keep-alive, and a reused connection closed meanwhile fails the request.
const fetchPng = (url) => new Promise((resolve, reject) => {
  http.get(url, { agent: false }, (response) => {
    const chunks = [];
    response.on("data", (chunk) => chunks.push(chunk));
    response.on("end", () => {
      try {
        assert.equal(response.statusCode, 200, url);
        assert.equal(response.headers["content-type"], "image/png", url);
        resolve(decodePng(Buffer.concat(chunks)));
      } catch (error) {
        reject(error);
      }
    });
  }).on("error", reject);
});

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

  // The splat panel: as many layer maps as layers, each what the server gives for its URL (the
  // page's pixels against an independent decoding of the server's bytes), summing to 255, and
  // the RGB preview the first three channels of the splat's RGBA part.
  // Pixels of an image or canvas as the page has them, as RGBA.
  const pagePixels = (selector) => page.evaluate(async (selector) => {
    const e = document.querySelector(selector);
    if (e instanceof HTMLCanvasElement) {
      return Array.from(e.getContext("2d").getImageData(0, 0, e.width, e.height).data);
    }
    const plain = document.createElement("canvas");
    plain.width = e.naturalWidth;
    plain.height = e.naturalHeight;
    plain.getContext("2d").drawImage(e, 0, 0);
    return Array.from(plain.getContext("2d").getImageData(0, 0, plain.width, plain.height).data);
  }, selector);
  const splatCases = [{ layers: "4", thresholds: "" },
                      { layers: "6", thresholds: "0.2, 0.35,0.5,0.65,0.8" }];
  for (const { layers, thresholds } of splatCases) {
    await page.fill("#splat-layers", layers);
    await page.fill("#splat-thresholds", thresholds);
    const splatAsked = page.waitForRequest((r) => r.url().includes(`/v1/tiles/${id}/splat?`));
    await page.click("#splat-form button[type=submit]");
    asked = (await splatAsked).url();
    const expectedParams = { layers, softness: "0.2", ...cellsMap };
    if (thresholds) expectedParams.thresholds = thresholds.replace(/ /g, "");
    assert.deepEqual(params(asked), expectedParams);
    await page.waitForFunction((n) => document.getElementById("status").textContent ===
                                      "splat of " + n + " layers" + (n > 4 ? " (layers 5-8 in part=2)" : ""),
                               Number(layers));
    assert.equal(await page.locator("#splat-download").getAttribute("href"), asked.slice(base.length));
    const sources = await page.$$eval("#splat-layer-maps img", (imgs) => imgs.map((img) => img.src));
    assert.equal(sources.length, Number(layers));
    const part1 = await fetchPng(asked);
    assert.deepEqual([part1.width, part1.height, part1.channels], [512, 256, 4]);
    const pixelCount = 512 * 256;
    const sums = new Uint32Array(pixelCount);
    for (let layer = 1; layer <= sources.length; ++layer) {
      assert.equal(sources[layer - 1], `${asked}&layer=${layer}`);
      const server = await fetchPng(sources[layer - 1]);
      assert.deepEqual([server.width, server.height, server.channels], [512, 256, 1]);
      const shown = await pagePixels(`#splat-layer-maps img:nth-child(${layer})`);
      assert.equal(shown.length, pixelCount * 4);
      for (let i = 0; i < pixelCount; ++i) {
        const v = server.pixels[i];
        if (shown[4 * i] !== v || shown[4 * i + 1] !== v || shown[4 * i + 2] !== v) {
          assert.fail(`layer ${layer} pixel ${i}: page ${shown.slice(4 * i, 4 * i + 3)}, server ${v}`);
        }
        if (layer <= 4) assert.equal(part1.pixels[4 * i + layer - 1], v, `part 1 channel ${layer}`);
        sums[i] += v;
      }
    }
    assert.ok(sums.every((sum) => sum === 255), "layer weights do not sum to 255");
    const rgb = await pagePixels("#splat-rgb");
    assert.equal(rgb.length, pixelCount * 4);
    for (let i = 0; i < pixelCount; ++i) {
      for (let c = 0; c < 3; ++c) assert.equal(rgb[4 * i + c], part1.pixels[4 * i + c], `RGB ${i}.${c}`);
    }
  }
  // Thresholds that do not ascend: the server's problem, naming them, is shown.
  await page.fill("#splat-layers", "3");
  await page.fill("#splat-thresholds", "0.6,0.4");
  await page.click("#splat-form button[type=submit]");
  await page.waitForFunction(() => document.getElementById("status").classList.contains("error"));
  assert.match(await statusText(), /^422: .*thresholds/);

  // A tile from an uploaded texture (multipart), 128², its source a crop of the photograph.
  assert.ok(await page.locator("#channel-field").isHidden());
  await page.check("input[name=source][value=texture]");
  assert.ok(await page.locator("#channel-field").isVisible());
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
  const lumaId = await page.locator("#tile-id").textContent();
  const lumaInfo = await (await fetch(`${base}/v1/tiles/${lumaId}`)).json();
  assert.ok([undefined, "luma"].includes(lumaInfo.recipe.channel), lumaInfo.recipe.channel);
  assert.equal((await fetchPng(`${base}/v1/tiles/${lumaId}/image`)).channels, 1);

  // The same texture as a colour tile: the request says channel rgb, and its image has three
  // channels that differ, in the server's bytes and as the page shows it.
  await page.selectOption("#channel", "rgb");
  // The browser does not hand a multipart body with a file to the test: the page's fetch keeps
  // the recipe part it sends.
  await page.evaluate(() => {
    const plainFetch = window.fetch;
    window.fetch = (url, init) => {
      if (init && init.body instanceof FormData) window.sentRecipe = init.body.get("recipe");
      return plainFetch(url, init);
    };
  });
  const colourAsked = page.waitForRequest((r) => r.method() === "POST" && r.url() === `${base}/v1/tiles`);
  await page.click("#make-tile");
  await colourAsked;
  const sentRecipe = JSON.parse(await page.evaluate(() => window.sentRecipe));
  assert.equal(sentRecipe.channel, "rgb");
  await page.waitForFunction((old) => {
    const status = document.getElementById("status").textContent;
    return status.startsWith("tile ") && !status.startsWith("tile " + old);
  }, lumaId);
  await page.waitForFunction(() => document.getElementById("tile-img").naturalWidth > 0 &&
                                   document.getElementById("tile-img").src.includes(
                                       document.getElementById("tile-id").textContent));
  const colourId = await page.locator("#tile-id").textContent();
  assert.equal((await (await fetch(`${base}/v1/tiles/${colourId}`)).json()).recipe.channel, "rgb");
  const colour = await fetchPng(`${base}/v1/tiles/${colourId}/image`);
  assert.deepEqual([colour.width, colour.height, colour.channels], [128, 128, 3]);
  const shownColour = await pagePixels("#tile-img");
  const differing = [0, 0];  // pixels where R differs from G, G from B
  for (let i = 0; i < 128 * 128; ++i) {
    for (let c = 0; c < 3; ++c) assert.equal(shownColour[4 * i + c], colour.pixels[3 * i + c], `tile ${i}.${c}`);
    if (colour.pixels[3 * i] !== colour.pixels[3 * i + 1]) ++differing[0];
    if (colour.pixels[3 * i + 1] !== colour.pixels[3 * i + 2]) ++differing[1];
  }
  assert.ok(differing.every((n) => n > 128 * 128 / 2), `channels hardly differ: ${differing}`);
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
              `luma and colour texture tiles, map, blend, function picker, splat panel, arrangement toggle (stochastic ` +
              `${serverTakesArrangement ? "rendered" : "URLs only; the server refuses them"}), ` +
              `problem shown; screenshot ${screenshot}`);
} catch (error) {
  failed = true;
  console.error(error);
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
