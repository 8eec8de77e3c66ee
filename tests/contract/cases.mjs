// The contract test's written requests: good ones for every operation, and the catalogue of bad
// ones (tests/server/bad_requests_test.cc's, sent the same way). `expect` is the status class or
// status each must get; whatever it gets must also be one its operation documents.
import { multipart, rgbaPng } from "./http.mjs";

const json = { "Content-Type": "application/json" };
const png = { "Content-Type": "image/png" };
const form = { "Content-Type": "multipart/form-data; boundary=XyZ" };

export function goodCases(f) {
  const tile = `/v1/tiles/${f.tile}`;
  const blend = `${tile}/blend?a=${f.tex}&b=${f.texRgba}&width=16&height=16`;
  return [
    { name: "upload a PNG again", method: "POST", target: "/v1/textures", headers: png, body: f.brick, expect: 200 },
    { name: "upload a JPEG", method: "POST", target: "/v1/textures", headers: { "Content-Type": "image/jpeg" }, body: f.jpeg, expect: "2xx" },
    { name: "a texture's bytes", method: "GET", target: `/v1/textures/${f.tex}`, expect: 200 },
    { name: "a JPEG texture's bytes", method: "GET", target: `/v1/textures/${f.texJpeg}`, expect: 200 },
    { name: "a texture, not modified", method: "GET", target: `/v1/textures/${f.tex}`, headers: { "If-None-Match": f.texEtag }, expect: 304 },
    { name: "a Perlin tile again", method: "POST", target: "/v1/tiles", headers: json, body: f.perlinRecipe, expect: 200 },
    { name: "a tile of a texture", method: "POST", target: "/v1/tiles", headers: json, body: JSON.stringify({ source: "texture", texture: f.texRgba }), expect: "2xx" },
    { name: "a tile of a multipart image", method: "POST", target: "/v1/tiles", headers: form, body: multipart([["image", f.rgba]]), expect: "2xx" },
    { name: "a multipart image and recipe", method: "POST", target: "/v1/tiles", headers: form, body: multipart([["image", f.rgba], ["recipe", '{"levels":2}']]), expect: "2xx" },
    { name: "a tile's metadata", method: "GET", target: tile, expect: 200 },
    { name: "a tile's metadata, not modified", method: "GET", target: tile, headers: { "If-None-Match": f.tileEtag }, expect: 304 },
    { name: "the tile", method: "GET", target: `${tile}/image`, expect: 200 },
    { name: "the tile, from the cache", method: "GET", target: `${tile}/image`, expect: 200 },
    { name: "the tile's second variant", method: "GET", target: `${tile}/image?variant=1`, expect: 200 },
    { name: "the tile's source", method: "GET", target: `${tile}/source`, expect: 200 },
    { name: "a map", method: "GET", target: `${tile}/map?width=100&height=60&x=-7&y=3`, expect: 200 },
    { name: "a blend", method: "GET", target: blend, expect: 200 },
    { name: "a stochastic map", method: "GET", target: `${tile}/map?width=100&height=60&x=-7&arrangement=stochastic&patch=12&sharpness=2`, expect: 200 },
    { name: "a stochastic blend", method: "GET", target: `${blend}&arrangement=stochastic`, expect: 200 },
    ...["ramp", "marble", "wood", "clouds", "normal"].map((fn) =>
      ({ name: `a ${fn} shade`, method: "GET", target: `${tile}/shade?fn=${fn}&width=70&height=40&x=-9`, expect: 200 })),
    { name: "a shade with stops", method: "GET", target: `${tile}/shade?fn=ramp&stops=0:102030,0.5:ff0000,1:ffffff&width=16&height=16`, expect: 200 },
    { name: "a bad shade function", method: "GET", target: `${tile}/shade?fn=granite`, expect: 422 },
    { name: "bad shade stops", method: "GET", target: `${tile}/shade?fn=ramp&stops=0.5:000000,0.2:ffffff`, expect: 422 },
    { name: "a shade option of another function", method: "GET", target: `${tile}/shade?fn=marble&cover=0.5`, expect: 422 },
    { name: "the widest jpeg", method: "GET", target: `${tile}/map?format=jpeg&width=65500&height=8`, expect: 200 },
    { name: "the tallest png", method: "GET", target: `${tile}/map?width=8&height=1000000`, expect: 200 },
    { name: "a splat map", method: "GET", target: `${tile}/splat?width=16&height=16&layers=6&part=2&bits=16`, expect: 200 },
    { name: "a blend of N layers, one a tile", method: "GET", target: `${tile}/blend?layers=${f.tex},${f.tile},${f.texRgba}&thresholds=0.3,0.6&width=16&height=16`, expect: 200 },
    { name: "a height splat", method: "GET", target: `/v1/splat?tiles=${f.tile},${f.tile}&width=16&height=16&layer=2`, expect: 200 },
    { name: "a height blend", method: "GET", target: `/v1/blend?tiles=${f.tile},${f.tile}&layers=${f.tex},${f.texRgba}&width=16&height=16`, expect: 200 },
    { name: "a blend, not modified", method: "GET", target: blend, headers: { "If-None-Match": "*" }, expect: 304 },
    { name: "health", method: "GET", target: "/healthz", expect: 200 },
    { name: "readiness", method: "GET", target: "/readyz", expect: 200 },
    { name: "metrics", method: "GET", target: "/metrics", expect: 200 },
    { name: "this document", method: "GET", target: "/openapi.yaml", expect: 200 },
    { name: "the playground", method: "GET", target: "/", expect: 200 },
    { name: "the playground's script", method: "GET", target: "/playground.js", expect: 200 },
    { name: "the playground's style", method: "GET", target: "/playground.css", expect: 200 },
  ];
}

export function badCases(f) {
  const tile = `/v1/tiles/${f.tile}`;
  const unknownTile = "/v1/tiles/" + "0".repeat(32);
  const unknownTex = "0".repeat(64);
  const deep = '{"source":"perlin","x":' + "[".repeat(5000) + "]".repeat(5000) + "}";
  const jpegHalf = f.jpeg.subarray(0, Math.floor(f.jpeg.length / 3));
  const bomb = rgbaPng(8, 8, { width: 60000, height: 60000 });
  const r = (name, method, target, expect, headers, body, chunked) =>
    ({ name, method, target, expect, headers, body, chunked });
  const post = (name, body, expect, type = "application/json") =>
    r(name, "POST", "/v1/tiles", expect, type ? { "Content-Type": type } : {}, body);
  const upload = (name, body, expect, type = "image/png") =>
    r(name, "POST", "/v1/textures", expect, { "Content-Type": type }, body);
  const formPost = (name, parts, expect) => r(name, "POST", "/v1/tiles", expect, form, typeof parts === "string" ? parts : multipart(parts));
  const get = (name, target, expect, headers) => r(name, "GET", target, expect, headers);
  return [
    // Recipes.
    post("malformed JSON", '{"source":', 400),
    post("deeply nested JSON", deep, 400),
    post("JSON array", "[1,2]", 400),
    post("empty recipe body", "", 400),
    post("wrong type", '{"source":"perlin","octaves":"5"}', 422),
    post("unknown field", '{"source":"perlin","colour":1}', 422),
    post("odd size", '{"source":"perlin","width":255}', 422),
    post("absurd size", '{"source":"perlin","width":100000000}', 422),
    post("tile over the side limit", '{"source":"perlin","width":8192,"height":8192}', 413),
    post("unknown source", '{"source":"voronoi"}', 422),
    post("missing source", '{"seed":1}', 422),
    post("unknown texture id", `{"source":"texture","texture":"${unknownTex}"}`, 404),
    post("path traversal in texture id", '{"source":"texture","texture":"../../../etc/passwd"}', 422),
    post("zero gain", '{"source":"perlin","gain":0}', 422),
    post("too many levels", '{"source":"perlin","levels":13}', 422),
    post("too many variants", '{"source":"perlin","variants":100}', 422),
    post("negative seed", '{"source":"perlin","seed":-1}', 422),
    post("texture field on perlin", '{"source":"perlin","channel":"r"}', 422),
    post("recipe as text/plain", '{"source":"perlin"}', 415, "text/plain"),
    post("recipe with no content type", '{"source":"perlin"}', 415, null),
    post("recipe over 64 KiB", '{"source":"perlin","pad":"' + "x".repeat(70000) + '"}', 413),
    // Uploads.
    upload("garbage image", "definitely not an image", 415),
    upload("GIF", Buffer.from("GIF89a\x01\x00\x01\x00\x00\x00\x00;", "latin1"), 415, "image/gif"),
    upload("truncated PNG", f.brick.subarray(0, f.brick.length / 2), 422),
    upload("PNG declaring 60000x60000", bomb, 413),
    upload("truncated JPEG", jpegHalf, 422, "image/jpeg"),
    upload("empty upload", "", 400),
    upload("upload as JSON", f.brick, 415, "application/json"),
    upload("upload as a form", f.brick, 415, "application/x-www-form-urlencoded"),
    upload("declared body over the limit", "x".repeat(1500000), 413),
    { ...upload("chunked body over the limit", "x".repeat(3000000), 413), chunked: true },
    // Multipart.
    formPost("multipart without image", [["recipe", "{}"]], 400),
    formPost("multipart unknown part", [["image", f.brick], ["extra", "1"]], 400),
    formPost("multipart perlin recipe", [["image", f.brick], ["recipe", '{"source":"perlin"}']], 422),
    formPost("multipart garbage image", [["image", "garbage"]], 415),
    formPost("multipart bad recipe JSON", [["image", f.brick], ["recipe", "{"]], 400),
    formPost("multipart over the limit", [["image", "x".repeat(1500000)]], 413),
    formPost("broken multipart", "--XyZ\r\nnot a part header", 400),
    // Reads.
    get("unknown tile", unknownTile, 404),
    get("unknown tile image", unknownTile + "/image", 404),
    get("malformed tile id", "/v1/tiles/ZZZ/image", 404),
    get("path traversal in tile id", "/v1/tiles/..%2F..%2Fetc%2Fpasswd/image", 404),
    get("dot-dot path", "/v1/tiles/../../etc/passwd", 404),
    get("malformed texture id", "/v1/textures/abc", 404),
    get("unknown texture", "/v1/textures/" + unknownTex, 404),
    get("a parameter on a texture", `/v1/textures/${f.tex}?x=1`, 400),
    get("a parameter on a tile", `${tile}?x=1`, 400),
    get("zero map width", tile + "/map?width=0", 422),
    get("non-numeric width", tile + "/map?width=abc", 400),
    get("float width", tile + "/map?width=12.5", 400),
    get("huge offset", tile + "/map?x=1e99", 400),
    get("map over the pixel limit", tile + "/map?width=100000&height=100000", 413),
    get("unknown parameter", tile + "/map?colour=red", 400),
    get("repeated parameter", tile + "/map?width=1&width=2", 400),
    get("unknown format", tile + "/image?format=gif", 422),
    get("bits the format lacks", tile + "/image?bits=12", 422),
    get("32-bit PNG", tile + "/image?bits=32", 422),
    get("variant out of range", tile + "/image?variant=5", 422),
    get("compression 10", tile + "/map?compression=10", 422),
    get("an unknown arrangement", tile + "/map?arrangement=hex", 422),
    get("a patch with arrangement cells", tile + "/map?patch=16", 422),
    get("a sharpness with arrangement cells", `${tile}/blend?a=${f.tex}&b=${f.tex}&sharpness=1`, 422),
    get("a patch of 3", tile + "/map?arrangement=stochastic&patch=3", 422),
    get("a patch that is not an integer", tile + "/map?arrangement=stochastic&patch=8.5", 400),
    get("a sharpness of 20", `${tile}/blend?a=${f.tex}&b=${f.tex}&arrangement=stochastic&sharpness=20`, 422),
    get("a jpeg over 65500 pixels wide", tile + "/map?format=jpeg&width=65501&height=8", 422),
    get("a jpeg blend over 65500 pixels tall", `${tile}/blend?a=${f.tex}&b=${f.tex}&format=jpeg&width=8&height=65501`, 422),
    get("a png over 1000000 pixels tall", tile + "/map?width=8&height=1000001", 422),
    get("a png blend over 1000000 pixels wide", `${tile}/blend?a=${f.tex}&b=${f.tex}&width=1000001&height=8`, 422),
    get("blend without a", `${tile}/blend?b=${f.tex}`, 400),
    get("blend with an unknown texture", `${tile}/blend?a=${unknownTex}&b=${f.tex}`, 404),
    get("blend with a malformed texture id", `${tile}/blend?a=../x&b=${f.tex}`, 422),
    get("blend threshold 2", `${tile}/blend?a=${f.tex}&b=${f.tex}&threshold=2`, 422),
    get("nine layers", `${tile}/blend?layers=${Array(9).fill(f.tex).join(",")}`, 422),
    get("descending thresholds", `${tile}/splat?layers=3&thresholds=0.6,0.3`, 422),
    get("too few thresholds", `${tile}/splat?layers=4&thresholds=0.3`, 422),
    get("a splat's part 2 of four layers", `${tile}/splat?layers=4&part=2`, 422),
    get("an unknown tile as a layer", `${tile}/blend?a=${f.tex}&b=${"0".repeat(32)}`, 404),
    get("a depth that is 0 as a float", `/v1/splat?tiles=${f.tile},${f.tile}&depth=1e-300`, 422),
    get("a splat exr at half precision", `${tile}/splat?format=exr&bits=16`, 422),
    get("an unknown tile in a height splat", `/v1/splat?tiles=${f.tile},${"0".repeat(32)}`, 404),
    get("a layer id that is neither", `${tile}/blend?layers=${f.tex},xyz`, 422),
    get("a height blend with too few layers", `/v1/blend?tiles=${f.tile},${f.tile}&layers=${f.tex}`, 422),
    get("source takes no variant", tile + "/source?variant=1", 400),
    // Routes and methods.
    get("unknown route", "/nope", 404),
    get("unknown version", "/v2/tiles", 404),
    get("below a texture", `/v1/textures/${f.tex}/image`, 404),
    get("the API root", "/v1", 404),
    r("DELETE a collection", "DELETE", "/v1/tiles", 405),
    r("PUT a texture", "PUT", "/v1/textures/" + f.tex, 405, png, "x"),
    r("POST to healthz", "POST", "/healthz", 405),
    get("GET the upload route", "/v1/textures", 405),
    r("PATCH a tile", "PATCH", tile, 405, json, "{}"),
    get("URI too long", tile + "/map?x=" + "1".repeat(20000), 414),
    get("header line over 8 KiB", tile, 431, { "X-Padding": "a".repeat(20000) }),
  ];
}
