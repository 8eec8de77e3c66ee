// The playground: every image is a URL of the HTTP API, so the page only composes requests.
"use strict";

const $ = (id) => document.getElementById(id);
let tile = null;  // the tile made last: {id, width, height, metrics, recipe}
let tileRequests = 0;  // a tile answered after a newer request was sent is dropped
let splatRequests = 0;  // likewise for a splat

// Rejects an image load that a newer one on the same element replaced; callers ignore it.
class Superseded extends Error {}

function setStatus(text, isError) {
  $("status").textContent = text;
  $("status").classList.toggle("error", Boolean(isError));
}

// Throws an Error carrying the problem's detail when the answer is not 2xx.
async function expectOk(response) {
  if (response.ok) return response.json();
  let detail = response.status + " " + response.statusText;
  try {
    const problem = await response.json();
    if (problem.detail) {
      detail = problem.status + ": " + (problem.field ? problem.field + " " : "") + problem.detail;
    }
  } catch (_) { /* not JSON */ }
  throw new Error(detail);
}

async function uploadTexture(blob) {
  const type = blob.type && blob.type.startsWith("image/") ? blob.type : "application/octet-stream";
  const response = await fetch("/v1/textures", {
    method: "POST", headers: {"Content-Type": type}, body: blob,
  });
  return expectOk(response);
}

function loadImage(img, url) {
  if (img.cancelLoad) img.cancelLoad();
  return new Promise((resolve, reject) => {
    img.cancelLoad = () => reject(new Superseded(url));
    img.onload = () => { img.cancelLoad = null; resolve(img); };
    img.onerror = () => { img.cancelLoad = null; reject(new Error("could not load " + url)); };
    img.src = url;
  });
}

// Draws an image 2×2 so the wrap-around edges meet in the middle, where a seam would show.
function drawTiled(canvas, img) {
  canvas.width = img.naturalWidth * 2;
  canvas.height = img.naturalHeight * 2;
  const context = canvas.getContext("2d");
  for (let y = 0; y < 2; ++y) {
    for (let x = 0; x < 2; ++x) context.drawImage(img, x * img.naturalWidth, y * img.naturalHeight);
  }
}

function recipeFromForm() {
  const size = Number($("size").value);
  const recipe = {
    width: size, height: size,
    variants: Number($("variants").value),
    levels: Number($("levels").value),
    basis: $("basis").value,
    normalize: $("normalize").value,
  };
  if (document.querySelector("input[name=source]:checked").value === "perlin") {
    Object.assign(recipe, {
      source: "perlin",
      seed: Number($("seed").value),
      frequency: Number($("frequency").value),
      octaves: Number($("octaves").value),
      gain: Number($("gain").value),
    });
  } else if ($("channel").value !== "luma") {
    recipe.channel = $("channel").value;  // luma is the default and stays out of the recipe
  }
  return recipe;
}

async function makeTile(event) {
  if (event) event.preventDefault();
  const request = ++tileRequests;
  const recipe = recipeFromForm();
  setStatus("making the tile…");
  try {
    let response;
    if (recipe.source === "perlin") {
      response = await fetch("/v1/tiles", {
        method: "POST", headers: {"Content-Type": "application/json"},
        body: JSON.stringify(recipe),
      });
    } else {
      const file = $("texture-file").files[0];
      if (!file) throw new Error("pick a texture file first");
      const form = new FormData();
      form.append("image", file);
      form.append("recipe", JSON.stringify(recipe));
      response = await fetch("/v1/tiles", {method: "POST", body: form});
    }
    const made = await expectOk(response);
    if (request !== tileRequests) return;
    tile = made;
    await showTile();
    setStatus("tile " + tile.id + ": " + tile.width + "×" + tile.height + ", " +
              tile.recipe.variants + " variant(s)");
    await showMap();
  } catch (error) {
    if (!(error instanceof Superseded) && request === tileRequests) setStatus(error.message, true);
  }
}

async function showTile() {
  const base = "/v1/tiles/" + tile.id;
  const [source, repeatable] = await Promise.all([
    loadImage($("source-img"), base + "/source"),
    loadImage($("tile-img"), base + "/image"),
  ]);
  drawTiled($("source-2x2"), source);
  drawTiled($("tile-2x2"), repeatable);
  $("source-score").textContent = tile.metrics.seam_score_source.toFixed(2);
  $("tile-score").textContent = tile.metrics.seam_score.toFixed(2);
  $("source-download").href = base + "/source";
  $("tile-download").href = base + "/image";
  $("tile-id").textContent = tile.id;
  // A blend shown so far belongs to the previous tile.
  $("blend-img").removeAttribute("src");
  $("blend-download").removeAttribute("href");
  $("shade-img").removeAttribute("src");
  $("shade-download").removeAttribute("href");
  $("splat-download").removeAttribute("href");
  $("splat-layer-maps").replaceChildren();
  $("splat-rgb").width = $("splat-rgb").height = 0;
  for (const id of ["tiles", "map", "blend", "shade", "splat"]) $(id).hidden = false;
}

function arrangement() {
  return document.querySelector("input[name=arrangement]:checked").value;
}

// The cells arrangement is the server's default and sends no arrangement parameters; an empty
// patch or sharpness is left to the server's default too.
function mapQuery() {
  let query = "width=" + Number($("map-width").value) + "&height=" + Number($("map-height").value) +
              "&seed=" + Number($("map-seed").value);
  if (arrangement() === "stochastic") {
    query += "&arrangement=stochastic";
    if ($("map-patch").value !== "") query += "&patch=" + Number($("map-patch").value);
    if ($("map-sharpness").value !== "") query += "&sharpness=" + Number($("map-sharpness").value);
  }
  return query;
}

function toggleArrangement() {
  $("stochastic-fields").hidden = arrangement() !== "stochastic";
  showMap();
}

async function showMap(event) {
  if (event) event.preventDefault();
  if (!tile) return;
  const url = "/v1/tiles/" + tile.id + "/map?" + mapQuery() + "&compression=1";
  try {
    await loadImage($("map-img"), url);
    $("map-download").href = url;
  } catch (error) {
    if (!(error instanceof Superseded)) setStatus(error.message, true);
  }
}

// A small seeded generator, so the sample textures look the same on every visit.
function random(seed) {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

// Two sample textures: grey pebbles (A) and green moss (B).
function sampleTexture(kind) {
  const canvas = document.createElement("canvas");
  canvas.width = canvas.height = 256;
  const context = canvas.getContext("2d");
  const next = random(kind === "a" ? 11 : 23);
  context.fillStyle = kind === "a" ? "#6b6660" : "#3f5a2a";
  context.fillRect(0, 0, 256, 256);
  for (let i = 0; i < (kind === "a" ? 160 : 900); ++i) {
    const shade = Math.floor(next() * 60);
    context.fillStyle = kind === "a"
        ? "rgb(" + (110 + shade) + "," + (104 + shade) + "," + (96 + shade) + ")"
        : "rgb(" + (40 + shade) + "," + (80 + shade) + "," + (30 + shade / 2) + ")";
    context.beginPath();
    const radius = kind === "a" ? 4 + next() * 12 : 1 + next() * 3;
    context.arc(next() * 256, next() * 256, radius, 0, 2 * Math.PI);
    context.fill();
  }
  return new Promise((resolve) => canvas.toBlob(resolve, "image/png"));
}

async function textureFor(input, kind) {
  const file = input.files[0];
  return uploadTexture(file || await sampleTexture(kind));
}

async function showBlend(event) {
  event.preventDefault();
  if (!tile) return;
  setStatus("blending…");
  try {
    const [a, b] = await Promise.all([textureFor($("blend-a"), "a"), textureFor($("blend-b"), "b")]);
    const url = "/v1/tiles/" + tile.id + "/blend?a=" + a.id + "&b=" + b.id + "&" + mapQuery() +
                "&threshold=" + $("threshold").value + "&softness=" + $("softness").value;
    await loadImage($("blend-img"), url);
    $("blend-download").href = url;
    setStatus("blend of " + a.id.slice(0, 12) + "… and " + b.id.slice(0, 12) + "…");
  } catch (error) {
    if (!(error instanceof Superseded)) setStatus(error.message, true);
  }
}

// The map through the function picked, with the map's own parameters.
async function showShade(event) {
  if (event) event.preventDefault();
  if (!tile) return;
  const url = "/v1/tiles/" + tile.id + "/shade?fn=" + $("shade-fn").value + "&" + mapQuery() +
              "&compression=1";
  try {
    await loadImage($("shade-img"), url);
    $("shade-download").href = url;
  } catch (error) {
    if (!(error instanceof Superseded)) setStatus(error.message, true);
  }
}

// The splat's query: thresholds as typed (spaces dropped, commas kept), else the server's even ones.
function splatQuery() {
  let query = "layers=" + Number($("splat-layers").value);
  const thresholds = $("splat-thresholds").value.replace(/\s+/g, "");
  if (thresholds !== "") query += "&thresholds=" + encodeURIComponent(thresholds).replace(/%2C/g, ",");
  return query + "&softness=" + $("splat-softness").value + "&" + mapQuery() + "&compression=1";
}

// Layers 1-3 as red, green, blue from the grayscale layer maps: drawing the RGBA splat itself
// would lose its colour wherever layer 4 (alpha) is 0, as a browser premultiplies it.
function drawSplatRgb(canvas, layerImages) {
  const width = layerImages[0].naturalWidth, height = layerImages[0].naturalHeight;
  canvas.width = width;
  canvas.height = height;
  const context = canvas.getContext("2d");
  const rgb = context.createImageData(width, height);
  for (let i = 3; i < rgb.data.length; i += 4) rgb.data[i] = 255;
  const plain = document.createElement("canvas");
  plain.width = width;
  plain.height = height;
  const plainContext = plain.getContext("2d");
  layerImages.slice(0, 3).forEach((img, channel) => {
    plainContext.drawImage(img, 0, 0);
    const gray = plainContext.getImageData(0, 0, width, height).data;
    for (let i = 0; i < gray.length; i += 4) rgb.data[i + channel] = gray[i];
  });
  context.putImageData(rgb, 0, 0);
}

// The splat of the map with the map's parameters: its RGBA part first (whose problem, if any, is
// shown), then each layer's grayscale weights.
async function showSplat(event) {
  if (event) event.preventDefault();
  if (!tile) return;
  const request = ++splatRequests;
  const url = "/v1/tiles/" + tile.id + "/splat?" + splatQuery();
  setStatus("splatting…");
  try {
    const response = await fetch(url);
    if (!response.ok) await expectOk(response);
    const layers = Number($("splat-layers").value);
    const images = [];
    for (let layer = 1; layer <= layers; ++layer) {
      const img = document.createElement("img");
      img.alt = "layer " + layer + " weights";
      img.title = "layer " + layer;
      images.push(img);
    }
    await Promise.all(images.map((img, i) => loadImage(img, url + "&layer=" + (i + 1))));
    if (request !== splatRequests) return;
    $("splat-layer-maps").replaceChildren(...images);
    drawSplatRgb($("splat-rgb"), images);
    $("splat-download").href = url;
    setStatus("splat of " + layers + " layers" + (layers > 4 ? " (layers 5-8 in part=2)" : ""));
  } catch (error) {
    if (!(error instanceof Superseded) && request === splatRequests) setStatus(error.message, true);
  }
}

function toggleSource() {
  const source = document.querySelector("input[name=source]:checked").value;
  $("channel-field").hidden = source !== "texture";
}

$("tile-form").addEventListener("submit", makeTile);
$("splat-form").addEventListener("submit", showSplat);
for (const input of document.querySelectorAll("input[name=source]")) {
  input.addEventListener("change", toggleSource);
}
$("shade-form").addEventListener("submit", showShade);
$("shade-fn").addEventListener("change", showShade);
$("map-form").addEventListener("submit", showMap);
$("blend-form").addEventListener("submit", showBlend);
for (const input of document.querySelectorAll("input[name=arrangement]")) {
  input.addEventListener("change", toggleArrangement);
}
toggleSource();  // a browser may restore the texture choice on reload
document.documentElement.dataset.ready = "true";
// The page opens with the form's default tile and its map shown.
makeTile();
