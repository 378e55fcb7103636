-- wrk script for bench/serve_load.sh: walks the tiles of one zoom level of the
-- city's default view (the central block, where the city is), each thread from
-- its own offset (BW_THREADS threads spaced evenly over the tiles), so that
-- concurrent requests do not share a tile until the whole set is walked.
local z = tonumber(os.getenv("BW_ZOOM") or "5")
local lo, hi = tonumber(os.getenv("BW_LO") or "8"), tonumber(os.getenv("BW_HI") or "24")
local threads = 0
local counter = 0

function setup(thread)
  thread:set("id", threads)
  threads = threads + 1
end

function init(args)
  local side = hi - lo
  counter = (id or 0) * math.floor(side * side / tonumber(os.getenv("BW_THREADS") or "2"))
end

function request()
  counter = counter + 1
  local side = hi - lo
  local i = counter % (side * side)
  local x, y = lo + i % side, lo + math.floor(i / side)
  return wrk.format("GET", string.format("/api/scenes/city/views/default/tiles/%d/%d/%d.png", z, x, y))
end
