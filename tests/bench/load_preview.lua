-- wrk script for tests/bench/bench_load.py: POSTs generated one-material glTF previews, mixed in
-- size, IOR and colour, and tallies what came back (200, 503 with or without Retry-After, other).
-- SWATCHD_WRK_REQUESTS (per thread, optional) stops each thread after that many responses.
local threads = {}

function setup(thread)
  table.insert(threads, thread)
end

local function gltf(r, g, b, rough)
  return string.format('{"asset":{"version":"2.0"},"materials":[{"name":"m","pbrMetallicRoughness":'
    .. '{"baseColorFactor":[%.3f,%.3f,%.3f,1],"metallicFactor":0,"roughnessFactor":%.2f}}]}',
    r, g, b, rough)
end

local queries = {"size=128", "size=256", "size=128&ior=1.5", "size=256&ior=1.33", "size=64"}
local requests_made, limit = 0, tonumber(os.getenv("SWATCHD_WRK_REQUESTS") or "0")

function init(args)
  ok, busy, busy_no_retry, other = 0, 0, 0, 0
  math.randomseed(os.time() + (tonumber(tostring({}):sub(8), 16) or 0))
end

function request()
  requests_made = requests_made + 1
  local q = queries[math.random(#queries)]
  local body = gltf(math.random(), math.random(), math.random(), 0.1 + 0.8 * math.random())
  return wrk.format("POST", "/v1/swatches?" .. q, {["Content-Type"] = "model/gltf+json"}, body)
end

function response(status, headers, body)
  if status == 200 then
    ok = ok + 1
  elseif status == 503 then
    if headers["Retry-After"] then busy = busy + 1 else busy_no_retry = busy_no_retry + 1 end
  else
    other = other + 1
  end
  if limit > 0 and ok + busy + busy_no_retry + other >= limit then
    -- wrk's main thread sleeps for the whole -d even when every thread has stopped; this line
    -- tells bench_load.py to end it early with SIGINT.
    io.write("THREAD_DONE\n")
    io.flush()
    wrk.thread:stop()
  end
end

function done(summary, latency, requests)
  local t = {ok = 0, busy = 0, busy_no_retry = 0, other = 0}
  for _, th in ipairs(threads) do
    for k, _ in pairs(t) do t[k] = t[k] + th:get(k) end
  end
  local e = summary.errors
  io.write(string.format("RESULT requests=%d 200=%d 503_retry_after=%d 503_no_retry_after=%d "
    .. "other=%d connect_errors=%d read_errors=%d write_errors=%d timeouts=%d "
    .. "p50_ms=%.1f p99_ms=%.1f seconds=%.1f\n",
    summary.requests, t.ok, t.busy, t.busy_no_retry, t.other, e.connect, e.read, e.write,
    e.timeout, latency:percentile(50) / 1000, latency:percentile(99) / 1000,
    summary.duration / 1e6))
end
