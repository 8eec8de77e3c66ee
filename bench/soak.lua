-- Mixed load for bench/soak.sh: cached maps, new maps, new tiles, uploads, blends, metadata and
-- bad requests, in fixed proportions, seeded per thread. Prints "status CODE COUNT" lines,
-- socket errors and latency percentiles when done.
local tiles, textures = {}, {}
for id in string.gmatch(os.getenv("SOAK_TILES"), "[^,]+") do tiles[#tiles + 1] = id end
for id in string.gmatch(os.getenv("SOAK_TEXTURES"), "[^,]+") do textures[#textures + 1] = id end
local file = io.open(os.getenv("SOAK_PNG"), "rb")
local png = file:read("*a")
file:close()

local threads = {}
function setup(thread)
  thread:set("thread_id", #threads)
  threads[#threads + 1] = thread
end

function init(args)
  statuses = {}
  sent = 0
  math.randomseed(1000 + thread_id)
end

local json = { ["Content-Type"] = "application/json" }
local image = { ["Content-Type"] = "image/png" }

function request()
  sent = sent + 1
  local unique = thread_id * 100000000 + sent
  local tile = "/v1/tiles/" .. tiles[math.random(#tiles)]
  local r = math.random(100)
  if r <= 45 then -- a cached map: 4 arrangements of each tile
    return wrk.format("GET", tile .. "/map?width=512&height=512&seed=" .. math.random(0, 3))
  elseif r <= 55 then -- a new map: a generation, shed with 503 when the queue is full
    return wrk.format("GET", tile .. "/map?width=256&height=256&seed=" .. unique)
  elseif r <= 62 then -- a new tile, stored
    return wrk.format("POST", "/v1/tiles", json,
      '{"source":"perlin","width":64,"height":64,"seed":' .. unique .. '}')
  elseif r <= 68 then -- an upload of bytes seen before (200)
    return wrk.format("POST", "/v1/textures", image, png)
  elseif r <= 78 then -- a blend
    return wrk.format("GET", tile .. "/blend?a=" .. textures[1] .. "&b=" .. textures[2] ..
      "&width=256&height=256&seed=" .. math.random(0, 3))
  elseif r <= 85 then
    return wrk.format("GET", tile)
  end
  local bad = math.random(4) -- 422, 400, 400, 405
  if bad == 1 then return wrk.format("GET", tile .. "/map?width=-5") end
  if bad == 2 then return wrk.format("POST", "/v1/tiles", json, '{"source":') end
  if bad == 3 then return wrk.format("GET", "/v1/tiles/not-hex/image") end
  return wrk.format("DELETE", "/v1/tiles")
end

function response(status, headers, body)
  statuses[status] = (statuses[status] or 0) + 1
end

function done(summary, latency, requests)
  local total = {}
  for _, t in ipairs(threads) do
    for code, n in pairs(t:get("statuses")) do total[code] = (total[code] or 0) + n end
  end
  for code, n in pairs(total) do io.write(string.format("status %d %d\n", code, n)) end
  local e = summary.errors
  io.write(string.format("requests %d\nsocket_errors %d\n", summary.requests,
    e.connect + e.read + e.write + e.timeout))
  io.write(string.format("latency_p50_ms %.2f\nlatency_p99_ms %.2f\n",
    latency:percentile(50) / 1000, latency:percentile(99) / 1000))
end
