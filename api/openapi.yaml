openapi: 3.1.0
info:
  title: blendtile
  version: 0.1.0
  summary: Seamless, repeatable blend tiles, tiled blend maps and blends over HTTP.
  description: |
    Upload a texture or describe Perlin noise in a recipe, get back a tile that repeats with no
    seam, and fetch it tiled into maps of any size (in pieces that join exactly) or used to blend
    two textures. Every output is content-addressed: the same recipe and parameters always give
    the same bytes, with a strong ETag and an immutable Cache-Control.

    Errors are `application/problem+json` (RFC 9457) with `type`, `title`, `status`, `detail`
    and, when one field or parameter is at fault, `field`. Every path also answers OPTIONS
    (204 with `Allow`) and HEAD where it answers GET; any other method gets 405 with `Allow`.
    Before any operation runs, the HTTP layer refuses a request target over 8 KiB (414) and a
    header line over 8 KiB (431). Paths are percent-decoded before they are matched, so an
    encoded slash (`%2F`) separates segments like a plain one.

    There is no authentication: put the service behind a proxy that adds it where one is needed.
  license:
    name: MIT
    identifier: MIT
security: []
servers:
  - url: http://127.0.0.1:8080
paths:
  /v1/textures:
    post:
      summary: Upload a texture (raw PNG, JPEG, TIFF or OpenEXR bytes; other formats get 415)
      operationId: uploadTexture
      requestBody:
        required: true
        content:
          image/*:
            schema: {type: string, format: binary}
      responses:
        "201":
          description: Stored. The id is the SHA-256 of the bytes.
          headers:
            Location: {schema: {type: string}, description: "/v1/textures/{id}"}
          content:
            application/json: {schema: {$ref: "#/components/schemas/Texture"}}
        "200":
          description: The same bytes were stored before; same id.
          headers:
            Location: {schema: {type: string}, description: "/v1/textures/{id}"}
          content:
            application/json: {schema: {$ref: "#/components/schemas/Texture"}}
        "400": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
        "507": {$ref: "#/components/responses/StoreFull"}
  /v1/textures/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string, pattern: "^[0-9a-f]{64}$"}}
    get:
      summary: The original bytes of an uploaded texture
      operationId: getTexture
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/tiles:
    post:
      summary: Create a repeatable tile from a recipe
      operationId: createTile
      description: |
        A JSON recipe (Perlin, or a texture by id), or `multipart/form-data` with an `image` part
        and an optional `recipe` part (JSON; `source` and `texture` may be left out), which stores
        the image as a texture and makes the tile in one call.
      requestBody:
        required: true
        content:
          application/json: {schema: {$ref: "#/components/schemas/Recipe"}}
          multipart/form-data:
            schema:
              type: object
              additionalProperties: false
              required: [image]
              properties:
                image: {type: string, format: binary}
                recipe: {type: string, description: "JSON recipe; source and texture may be left out"}
      responses:
        "201":
          description: Created
          headers:
            Location: {schema: {type: string}, description: "/v1/tiles/{id}"}
          content:
            application/json: {schema: {$ref: "#/components/schemas/Tile"}}
        "200":
          description: The same recipe was created before; same id.
          headers:
            Location: {schema: {type: string}, description: "/v1/tiles/{id}"}
          content:
            application/json: {schema: {$ref: "#/components/schemas/Tile"}}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
        "507": {$ref: "#/components/responses/StoreFull"}
  /v1/tiles/{id}:
    parameters: [{$ref: "#/components/parameters/TileId"}]
    get:
      summary: A tile's metadata
      operationId: getTile
      responses:
        "200":
          description: OK
          headers:
            ETag: {schema: {type: string}}
            Cache-Control: {schema: {type: string}, description: "public, max-age=31536000, immutable"}
          content:
            application/json: {schema: {$ref: "#/components/schemas/Tile"}}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /v1/tiles/{id}/image:
    parameters:
      - {$ref: "#/components/parameters/TileId"}
      - {$ref: "#/components/parameters/Format"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
      - name: variant
        in: query
        description: which variant; from 0 to the recipe's variants − 1
        schema: {type: integer, minimum: 0, default: 0}
    get:
      summary: The repeatable tile (or one of its variants)
      operationId: getTileImage
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/Problem"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/tiles/{id}/source:
    parameters:
      - {$ref: "#/components/parameters/TileId"}
      - {$ref: "#/components/parameters/Format"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: The unprocessed source tile, for side-by-side views
      operationId: getTileSource
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/Problem"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/tiles/{id}/map:
    parameters:
      - {$ref: "#/components/parameters/TileId"}
      - {$ref: "#/components/parameters/Width"}
      - {$ref: "#/components/parameters/Height"}
      - {$ref: "#/components/parameters/X"}
      - {$ref: "#/components/parameters/Y"}
      - {$ref: "#/components/parameters/Seed"}
      - {$ref: "#/components/parameters/Arrangement"}
      - {$ref: "#/components/parameters/Patch"}
      - {$ref: "#/components/parameters/Sharpness"}
      - {$ref: "#/components/parameters/Format"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: A window of the infinite plane made of the tile's variants, in cells or stochastic
      operationId: getTileMap
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/InvalidMapParameter"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/tiles/{id}/blend:
    parameters:
      - {$ref: "#/components/parameters/TileId"}
      - name: a
        in: query
        description: |
          The two-layer form (required unless layers= is given): the layer where the map is low,
          a texture id (64 hex digits, sampled as it is) or a tile id (32: that tile's own map
          with this request's map parameters, a seamless layer). Unknown ids get 404.
        schema: {type: string, pattern: "^([0-9a-f]{32}|[0-9a-f]{64})$"}
      - name: b
        in: query
        description: the two-layer form's layer where the map is high, an id as for a
        schema: {type: string, pattern: "^([0-9a-f]{32}|[0-9a-f]{64})$"}
      - {name: threshold, in: query, description: the two-layer form's threshold, schema: {type: number, minimum: 0, maximum: 1, default: 0.5}}
      - name: layers
        in: query
        description: |
          The N-layer form instead of a and b: 2 to 8 comma-separated texture or tile ids, from
          the map's lowest values to its highest. Layer i covers the map values between
          thresholds t(i) and t(i+1) with smooth transitions of width softness; the blend is the
          weight-sum of its layers, with the weights of the splat route. With two layers the
          bytes are those of a, b and threshold.
        schema: {type: string, pattern: "^([0-9a-f]{32}|[0-9a-f]{64})(,([0-9a-f]{32}|[0-9a-f]{64})){1,7}$"}
      - {$ref: "#/components/parameters/Thresholds"}
      - {$ref: "#/components/parameters/Softness"}
      - {$ref: "#/components/parameters/Width"}
      - {$ref: "#/components/parameters/Height"}
      - {$ref: "#/components/parameters/X"}
      - {$ref: "#/components/parameters/Y"}
      - {$ref: "#/components/parameters/Seed"}
      - {$ref: "#/components/parameters/Arrangement"}
      - {$ref: "#/components/parameters/Patch"}
      - {$ref: "#/components/parameters/Sharpness"}
      - {$ref: "#/components/parameters/Format"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: Two layers (a, b) or N layers (layers=) blended through the tiled map (of a colour tile, its luma)
      operationId: getTileBlend
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/InvalidMapParameter"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/tiles/{id}/shade:
    parameters:
      - {$ref: "#/components/parameters/TileId"}
      - name: fn
        in: query
        required: true
        description: |
          The function of the map M (at plane x, y; the tile is W × H). Each keeps the tile's
          period exactly, so a shaded map of cells repeats where the map does and its seams stay
          as good as the tile's. ramp: M through `stops`. marble: v = ½ + ½ sin(2π (f·x/W + k·M))
          through `stops`. wood: v = frac(f·r + k·M) through `stops`, with the periodic radius
          r = √((sin²(πx/W) + sin²(πy/H))/2) (rings round the tile's corners, continuous across
          its edges). clouds: v = smoothstep(1 − cover − softness/2, 1 − cover + softness/2, M)
          (M clamped to [0, 1]) from sky to white through `stops`. normal: M as a height field, a tangent-space normal
          n ∝ (−s ∂M/∂x, ±s ∂M/∂y, 1) from central differences on the plane (a window's edge
          pixels use their real neighbours, so pieces join exactly), RGB = (n + 1)/2. An option
          that does not apply to fn gets 422 naming it. An 8-bit PNG (compression 1–9) of ramp,
          marble, wood or clouds is indexed-colour where the ramp's colours fit a palette of 256,
          each pixel within two levels of the RGB PNG's colour (a ramp steeper than that allows,
          as a hard edge or stops closer than about 1/257, stays RGB): a third of the bytes;
          decoders give RGB, and bits=16 is RGB.
        schema: {type: string, enum: [ramp, marble, wood, clouds, normal]}
      - name: stops
        in: query
        description: |
          ramp, marble, wood and clouds (else 422): the colour ramp, comma-separated pos:rrggbb
          stops, 1 to 32, positions non-decreasing in [0, 1] (two at one position make a hard
          edge), linear between stops and the end colours beyond them; a bad stop gets 422.
          Defaults: ramp 0:000000,1:ffffff (the map itself, in grey); marble
          0:2a2a33,0.15:7a7680,0.4:dcd8d0,1:f7f5f0; wood 0:d9a86c,0.7:a8733f,1:6b3d17; clouds
          0:3d78d8,1:ffffff.
        schema: {type: string, pattern: "^[0-9.eE+-]+:[0-9a-fA-F]{6}(,[0-9.eE+-]+:[0-9a-fA-F]{6})*$"}
      - name: frequency
        in: query
        description: marble (veins across the tile, default 4) and wood (rings from a tile corner to its centre, default 8) only, else 422; an integer, so the shading tiles
        schema: {type: integer, minimum: 1, maximum: 256}
      - name: strength
        in: query
        description: marble and wood, the turbulence k (veins or rings of phase at M = 1; default 1 and 0.5); normal, the height of M = 1 in pixels (default 4); else 422
        schema: {type: number, minimum: 0, maximum: 1000}
      - {name: cover, in: query, description: "clouds only (else 422): 0 clear sky … 1 overcast; the threshold is 1 − cover", schema: {type: number, minimum: 0, maximum: 1, default: 0.5}}
      - {name: softness, in: query, description: "clouds only (else 422): the width of the soft threshold, 0 a hard edge", schema: {type: number, minimum: 0, maximum: 1, default: 0.5}}
      - {name: convention, in: query, description: "normal only (else 422): opengl, green is +Y up the image; directx flips green", schema: {type: string, enum: [opengl, directx], default: opengl}}
      - {$ref: "#/components/parameters/Width"}
      - {$ref: "#/components/parameters/Height"}
      - {$ref: "#/components/parameters/X"}
      - {$ref: "#/components/parameters/Y"}
      - {$ref: "#/components/parameters/Seed"}
      - {$ref: "#/components/parameters/Arrangement"}
      - {$ref: "#/components/parameters/Patch"}
      - {$ref: "#/components/parameters/Sharpness"}
      - {$ref: "#/components/parameters/Format"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: A colour image computed from the tiled map, per pixel (marble, wood, clouds, a colour ramp or a normal map)
      operationId: getTileShade
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/InvalidMapParameter"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/tiles/{id}/splat:
    parameters:
      - {$ref: "#/components/parameters/TileId"}
      - {name: layers, in: query, description: how many layers the map's values are split into, schema: {type: integer, minimum: 2, maximum: 8, default: 4}}
      - {$ref: "#/components/parameters/Thresholds"}
      - {$ref: "#/components/parameters/Softness"}
      - {$ref: "#/components/parameters/Part"}
      - {$ref: "#/components/parameters/Layer"}
      - {$ref: "#/components/parameters/Width"}
      - {$ref: "#/components/parameters/Height"}
      - {$ref: "#/components/parameters/X"}
      - {$ref: "#/components/parameters/Y"}
      - {$ref: "#/components/parameters/Seed"}
      - {$ref: "#/components/parameters/Arrangement"}
      - {$ref: "#/components/parameters/Patch"}
      - {$ref: "#/components/parameters/Sharpness"}
      - {$ref: "#/components/parameters/SplatFormat"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: The splat (control) map of N layers by thresholds on the tiled map
      description: |
        Layer i's weight covers the map values between thresholds t(i) and t(i+1), with smooth
        transitions of width softness (the weights of getTileBlend's layers=). Layers 1-4 in R,
        G, B, A (part=1, unused channels 0), layers 5-8 in part=2, or one layer as a grayscale
        map (layer=i, Unreal's form). At 8 and 16 bits the channels of every pixel, over all
        parts, sum exactly to 255 or 65535 (largest-remainder rounding over all N layers, ties
        to the lower layer); float outputs (exr, tiff 32, raw) sum to 1 within 1e-6. A splat's
        exr is 32-bit float by default, and bits=16 is refused (422 naming bits): half precision
        cannot keep the sum within 1e-6.
      operationId: getTileSplat
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/InvalidMapParameter"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/splat:
    parameters:
      - {$ref: "#/components/parameters/Tiles"}
      - {$ref: "#/components/parameters/Depth"}
      - {$ref: "#/components/parameters/Part"}
      - {$ref: "#/components/parameters/Layer"}
      - {$ref: "#/components/parameters/Width"}
      - {$ref: "#/components/parameters/Height"}
      - {$ref: "#/components/parameters/X"}
      - {$ref: "#/components/parameters/Y"}
      - {$ref: "#/components/parameters/Seed"}
      - {$ref: "#/components/parameters/Arrangement"}
      - {$ref: "#/components/parameters/Patch"}
      - {$ref: "#/components/parameters/Sharpness"}
      - {$ref: "#/components/parameters/SplatFormat"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: The height-blended splat map of several tiles, one per layer
      description: |
        Each tile's map (the same map parameters for all) is its layer's height h(i); the
        weights are b(i) = max(h(i) - max_j h(j) + depth, 0), normalized. Parts, layers and
        exact sums as getTileSplat.
      operationId: getSplat
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/InvalidMapParameter"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /v1/blend:
    parameters:
      - {$ref: "#/components/parameters/Tiles"}
      - name: layers
        in: query
        required: true
        description: |
          One layer per tile, comma-separated: texture ids (sampled as they are) or tile ids
          (that tile's map with this request's map parameters). Weighed as getSplat weighs.
        schema: {type: string, pattern: "^([0-9a-f]{32}|[0-9a-f]{64})(,([0-9a-f]{32}|[0-9a-f]{64})){1,7}$"}
      - {$ref: "#/components/parameters/Depth"}
      - {$ref: "#/components/parameters/Width"}
      - {$ref: "#/components/parameters/Height"}
      - {$ref: "#/components/parameters/X"}
      - {$ref: "#/components/parameters/Y"}
      - {$ref: "#/components/parameters/Seed"}
      - {$ref: "#/components/parameters/Arrangement"}
      - {$ref: "#/components/parameters/Patch"}
      - {$ref: "#/components/parameters/Sharpness"}
      - {$ref: "#/components/parameters/Format"}
      - {$ref: "#/components/parameters/Bits"}
      - {$ref: "#/components/parameters/Compression"}
    get:
      summary: Layers blended with the height-blend weights of several tiles
      operationId: getBlend
      responses:
        "200": {$ref: "#/components/responses/Image"}
        "304": {$ref: "#/components/responses/NotModified"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "422": {$ref: "#/components/responses/InvalidMapParameter"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Busy"}
  /healthz:
    get:
      summary: Alive
      operationId: getHealth
      responses:
        "200": {description: OK, content: {text/plain: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /readyz:
    get:
      summary: Ready (the store is readable and writable)
      operationId: getReadiness
      responses:
        "200": {description: OK, content: {text/plain: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
        "503": {$ref: "#/components/responses/Problem"}
  /metrics:
    get:
      summary: Prometheus text format
      operationId: getMetrics
      responses:
        "200": {description: OK, content: {text/plain: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /openapi.yaml:
    get:
      summary: This document
      operationId: getOpenApi
      responses:
        "200": {description: OK, content: {application/yaml: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /:
    get:
      summary: The playground, a page that makes tiles, maps and blends with this API
      operationId: getPlayground
      responses:
        "200": {description: OK, content: {text/html: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /playground.js:
    get:
      summary: The playground's script
      operationId: getPlaygroundScript
      responses:
        "200": {description: OK, content: {text/javascript: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
  /playground.css:
    get:
      summary: The playground's style sheet
      operationId: getPlaygroundStyle
      responses:
        "200": {description: OK, content: {text/css: {schema: {type: string}}}}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "431": {$ref: "#/components/responses/HeadersTooLarge"}
components:
  parameters:
    TileId: {name: id, in: path, required: true, schema: {type: string, pattern: "^[0-9a-f]{32}$"}}
    SplatFormat:
      name: format
      in: query
      schema: {type: string, enum: [png, tiff, exr, raw], default: png}
      description: as format elsewhere, without jpeg (422), which is lossy; raw holds 4 floats a pixel (1 with layer=)
    Thresholds:
      name: thresholds
      in: query
      description: |
        N-1 comma-separated map values strictly ascending in (0, 1), where layer i gives way to
        layer i+1; left out, evenly spaced (i/N). A wrong count, an order that does not ascend
        or a value outside (0, 1) gets 422; a value that is not a number 400.
      schema: {type: string, pattern: "^[-+0-9.eE]+(,[-+0-9.eE]+){0,6}$"}
    Softness:
      name: softness
      in: query
      description: the width of each transition, 0 a hard edge, 1 near linear
      schema: {type: number, minimum: 0, maximum: 1, default: 0.2}
    Part:
      name: part
      in: query
      description: 1 for layers 1-4 in R, G, B, A; 2 for layers 5-8 (422 with at most 4 layers)
      schema: {type: integer, minimum: 1, maximum: 2, default: 1}
    Layer:
      name: layer
      in: query
      description: one layer's weights alone, as a grayscale map (1 to the number of layers, else 422; not with part)
      schema: {type: integer, minimum: 1, maximum: 8}
    Tiles:
      name: tiles
      in: query
      required: true
      description: |
        2 to 8 comma-separated tile ids (an id may repeat), one per layer. The planes of the
        distinct tiles a request names (here and as tile layers) must fit in the server's
        processed cache together, else 422 naming tiles.
      schema: {type: string, pattern: "^[0-9a-f]{32}(,[0-9a-f]{32}){1,7}$"}
    Depth:
      name: depth
      in: query
      description: |
        the height blend's depth, in [1e-6, 1] (the weights take it as a 32-bit float, where a
        smaller depth would be lost); larger blends more of the lower layers
      schema: {type: number, minimum: 0.000001, maximum: 1, default: 0.2}
    Format:
      name: format
      in: query
      schema: {type: string, enum: [png, tiff, exr, jpeg, raw], default: png}
      description: |
        raw is little-endian float32, row-major, interleaved channels, no header. A jpeg is at
        most 65500 pixels on a side and a png at most 1000000 (the limits of libjpeg and of
        libpng's readers); a larger image in those formats gets 422.
    Bits:
      name: bits
      in: query
      schema: {type: integer, enum: [8, 16, 32]}
      description: png 8|16, tiff 8|16|32, exr 16|32, jpeg 8, raw 32; default 8 (exr 16, raw 32)
    Compression: {name: compression, in: query, schema: {type: integer, minimum: 0, maximum: 9, default: 6}, description: PNG zlib level}
    Width:
      name: width
      in: query
      description: width × height is at most the service's --max-map-pixels (default 64 Mi), else 413
      schema: {type: integer, minimum: 1, maximum: 1048576, default: 1024}
    Height:
      name: height
      in: query
      description: width × height is at most the service's --max-map-pixels (default 64 Mi), else 413
      schema: {type: integer, minimum: 1, maximum: 1048576, default: 1024}
    X:
      name: x
      in: query
      description: plane x of the top-left pixel
      schema: {type: integer, minimum: -1099511627776, maximum: 1099511627776, default: 0}
    Y:
      name: y
      in: query
      description: plane y of the top-left pixel
      schema: {type: integer, minimum: -1099511627776, maximum: 1099511627776, default: 0}
    Seed:
      name: seed
      in: query
      description: the arrangement seed (cells, the variant of each cell; stochastic, each patch's variant and offset)
      schema: {type: integer, minimum: 0, maximum: 18446744073709551615, default: 0}
    Arrangement:
      name: arrangement
      in: query
      description: |
        cells: the tile's variants on a grid of tile-sized cells, which repeats. stochastic: a
        triangle grid whose corners each show the tile at a hashed offset, blended so that the map
        keeps the tile's histogram and contrast and never repeats. Any other value gets 422, and
        so does stochastic for a tile set of more than 2^24 samples (width x height x variants).
      schema: {type: string, enum: [cells, stochastic], default: cells}
    Patch:
      name: patch
      in: query
      description: |
        arrangement=stochastic only (else 422): the triangles' side in pixels; left out, half the
        tile's shorter side. An integer outside the range gets 422, a value that is not an
        integer 400.
      schema: {type: integer, minimum: 4, maximum: 16384}
    Sharpness:
      name: sharpness
      in: query
      description: |
        arrangement=stochastic only (else 422): the exponent of the blending weights; 1 is plain
        barycentric, larger shows each patch over more of its triangles, for textures with strong
        features. Outside the range 422, not a number 400.
      schema: {type: number, minimum: 0.5, maximum: 16, default: 1}
  responses:
    Image:
      description: Image bytes (immutable, content-addressed)
      headers:
        ETag: {schema: {type: string}}
        Cache-Control: {schema: {type: string}, description: "public, max-age=31536000, immutable"}
        X-Cache: {schema: {type: string, enum: [hit, miss]}, description: tile routes only}
      content:
        image/png: {schema: {type: string, format: binary}}
        image/tiff: {schema: {type: string, format: binary}}
        image/x-exr: {schema: {type: string, format: binary}}
        image/jpeg: {schema: {type: string, format: binary}}
        application/octet-stream: {schema: {type: string, format: binary}}
    NotModified:
      description: Not modified (If-None-Match named the ETag)
      headers:
        ETag: {schema: {type: string}}
    Problem:
      description: A problem (RFC 9457)
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
    InvalidMapParameter:
      description: |
        A parameter out of its range or refused with the others (an unknown arrangement; patch or
        sharpness with arrangement cells; a format that lacks the bits or the size asked for);
        `field` names the parameter
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
    Unsupported:
      description: The format asked for is one this build has no codec for (a PNG-only build, such as the slim container image, has no JPEG, TIFF or OpenEXR)
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
    UriTooLong:
      description: The request target is over 8 KiB
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
    HeadersTooLarge:
      description: A request header line is over 8 KiB, or the headers were cut off
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
    Busy:
      description: Too many generations in flight and queued, or the store is read-only; try again after Retry-After seconds
      headers:
        Retry-After: {schema: {type: integer, minimum: 0}}
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
    StoreFull:
      description: The data directory is full; nothing was stored
      content:
        application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}
  schemas:
    Problem:
      type: object
      additionalProperties: false
      required: [type, title, status, detail]
      properties:
        type: {type: string, pattern: "^tag:blendtile,2026:[a-z-]+$"}
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string, minLength: 1}
        field: {type: string, description: the offending field or parameter}
    Texture:
      type: object
      additionalProperties: false
      required: [id, width, height, channels, bits, format, bytes]
      properties:
        id: {type: string, pattern: "^[0-9a-f]{64}$"}
        width: {type: integer, minimum: 1}
        height: {type: integer, minimum: 1}
        channels: {type: integer, minimum: 1, maximum: 4}
        bits: {type: integer, enum: [8, 16, 32], description: bits per sample of the upload}
        format: {type: string, enum: [png, jpeg, tiff, openexr]}
        bytes: {type: integer, minimum: 1}
    Recipe:
      description: |
        Fields for both sources, and the fields of one source (the other source's fields are
        refused with 422). Sizes are even; with `levels` = L both sides are multiples of 2^L.
        Stored tiles carry the recipe with every default filled in.
      type: object
      required: [source]
      properties:
        version: {type: integer, enum: [5], default: 5, description: "the output contract (the README's Output contract); any other is refused with 422"}
        seed: {type: integer, minimum: 0, maximum: 18446744073709551615, default: 0}
        width:
          type: integer
          minimum: 2
          maximum: 4096
          multipleOf: 2
          description: "Perlin 256, texture its own width; at most the service's --max-tile-side (default 4096), else 413"
        height:
          type: integer
          minimum: 2
          maximum: 4096
          multipleOf: 2
          description: "Perlin 256, texture its own height; at most the service's --max-tile-side (default 4096), else 413"
        periodize: {type: boolean, default: true}
        basis: {type: string, enum: [bspline2, sinc], default: bspline2}
        levels: {type: integer, minimum: 0, maximum: 12, default: 1}
        mode: {type: string, enum: [lowpass, bandpass], default: lowpass}
        normalize: {type: string, enum: [range, histogram, none], default: range}
        variants: {type: integer, minimum: 1, maximum: 64, default: 1}
        border: {type: integer, minimum: 1, maximum: 16384, description: "default min(width, height)/8"}
      oneOf:
        - title: Perlin
          required: [source]
          properties:
            source: {const: perlin}
            frequency: {type: integer, minimum: 1, maximum: 4096, default: 4}
            octaves: {type: integer, minimum: 1, maximum: 16, default: 5}
            lacunarity: {type: integer, minimum: 2, maximum: 8, default: 2}
            gain: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5}
        - title: Texture
          required: [source, texture]
          properties:
            source: {const: texture}
            texture: {type: string, pattern: "^[0-9a-f]{64}$", description: the id of an uploaded texture}
            channel:
              type: string
              enum: [luma, r, g, b, a, rgb, rgba]
              default: luma
              description: >-
                One channel (luma, r, g, b, a), or a colour tile (rgb, rgba; rgba needs a texture
                with alpha, else 422): every channel through the same pipeline, one range map for
                all of them, histogram matched per channel, metrics of the worst channel. Its
                image, source and map have 3 or 4 channels (jpeg drops alpha); its blend goes by
                the luma of the colour tile. Perlin noise is one channel: channel is a texture field.
            fit: {type: string, enum: [crop, resize], default: crop}
      unevaluatedProperties: false
    Tile:
      type: object
      additionalProperties: false
      required: [id, recipe, width, height, metrics, links]
      properties:
        id: {type: string, pattern: "^[0-9a-f]{32}$"}
        recipe: {$ref: "#/components/schemas/Recipe"}
        width: {type: integer}
        height: {type: integer}
        metrics:
          type: object
          additionalProperties: false
          required: [seam_score_source, seam_score, source_correlation]
          properties:
            seam_score_source: {type: number}
            seam_score: {type: number}
            source_correlation: {type: number}
        links:
          type: object
          additionalProperties: false
          required: [self, image, source, map, blend]
          properties:
            self: {type: string}
            image: {type: string}
            source: {type: string}
            map: {type: string}
            blend: {type: string}
