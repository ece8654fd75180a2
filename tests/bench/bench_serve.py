#!/usr/bin/env python3
"""Benchmark of `swatchd serve` over loopback (not a test; bounded in time).

Starts build/swatchd serve on an ephemeral port (or uses --port of one already running), then:
  fairness    one-swatch previews, idle, then while 4-swatch reference renders run back to back:
              p50/p95 of each and the ratio of the p95s (target <= 5x, docs/scheduler.md)
  clients     one client, then 8 concurrent clients, each sending one-swatch previews for
              --seconds: throughput ratio (target >= 2.5x), p99 (target <= 50 ms) and every
              status seen (only 200, or 503 with Retry-After, is allowed)
Usage: nice -n 10 tests/bench/bench_serve.py [--binary build/swatchd] [--workers N]
       [--seconds 20] [fairness|clients ...]
"""
import argparse
import http.client
import json
import os
import re
import subprocess
import sys
import threading
import time

PREVIEW = "/v1/swatches?size=256"
REFERENCE = "/v1/swatches?size=256&quality=reference&ior=1.3,1.5,1.7,2.0"
GLTF = json.dumps({"asset": {"version": "2.0"}, "materials": [{
    "name": "gold", "pbrMetallicRoughness": {
        "baseColorFactor": [1, 0.77, 0.34, 1], "metallicFactor": 1, "roughnessFactor": 0.3}}]})


def start(binary, workers, extra):
    args = [binary, "serve", "--port", "0"] + (["--workers", str(workers)] if workers else [])
    proc = subprocess.Popen(args + extra, stderr=subprocess.PIPE, text=True)
    port = None
    for line in proc.stderr:
        sys.stderr.write(line)
        m = re.search(r"listening on http://[^:]+:(\d+)", line)
        if m:
            port = int(m.group(1))
            break
    threading.Thread(target=lambda: [None for _ in proc.stderr], daemon=True).start()
    deadline = time.time() + 180
    while time.time() < deadline:
        try:
            if request(port, "GET", "/readyz")[0] == 200:
                return proc, port
        except OSError:
            pass
        time.sleep(0.1)
    raise SystemExit("swatchd never became ready")


def request(port, method, target, conn=None):
    own = conn is None
    conn = conn or http.client.HTTPConnection("127.0.0.1", port, timeout=600)
    t0 = time.perf_counter()
    body = GLTF if method == "POST" else None
    conn.request(method, target, body=body,
                 headers={"Content-Type": "model/gltf+json"} if body else {})
    r = conn.getresponse()
    r.read()
    ms = (time.perf_counter() - t0) * 1000
    retry = r.getheader("Retry-After")
    if own:
        conn.close()
    return r.status, ms, retry


def pct(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(p / 100 * (len(v) - 1))))] if v else float("nan")


def previews(port, n):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
    out = [request(port, "POST", PREVIEW, conn)[1] for _ in range(n)]
    conn.close()
    return out


def fairness(port, n):
    previews(port, 5)  # warm the variants
    idle = previews(port, n)
    stop = threading.Event()
    refs = []

    def reference_loop():
        while not stop.is_set():
            refs.append(request(port, "POST", REFERENCE)[1])

    t = threading.Thread(target=reference_loop)
    t.start()
    time.sleep(0.5)
    busy = previews(port, n)
    stop.set()
    t.join()
    print(f"fairness: previews idle p50 {pct(idle, 50):.1f} ms p95 {pct(idle, 95):.1f} ms; "
          f"during 4-swatch reference renders ({len(refs)} done, median {pct(refs, 50):.0f} ms) "
          f"p50 {pct(busy, 50):.1f} ms p95 {pct(busy, 95):.1f} ms; "
          f"p95 ratio {pct(busy, 95) / pct(idle, 95):.2f}x (target <= 5x)")


def clients(port, count, seconds):
    lat, statuses, lock = [], {}, threading.Lock()
    end = time.time() + seconds

    def client():
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
        while time.time() < end:
            try:
                status, ms, retry = request(port, "POST", PREVIEW, conn)
            except (OSError, http.client.HTTPException) as e:
                status, ms, retry = type(e).__name__, 0, None
                conn.close()
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
            key = f"{status}" + ("+Retry-After" if status == 503 and retry else "")
            with lock:
                statuses[key] = statuses.get(key, 0) + 1
                if status == 200:
                    lat.append(ms)
        conn.close()

    threads = [threading.Thread(target=client) for _ in range(count)]
    t0 = time.time()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    rate = len(lat) / (time.time() - t0)
    return rate, lat, statuses


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default="build/swatchd")
    ap.add_argument("--port", type=int, default=0, help="use a running server")
    ap.add_argument("--workers", type=int, default=0)
    ap.add_argument("--seconds", type=float, default=20)
    ap.add_argument("--n", type=int, default=40, help="previews per fairness phase")
    ap.add_argument("what", nargs="*", default=["fairness", "clients"])
    a = ap.parse_args()
    proc, port = (None, a.port) if a.port else start(a.binary, a.workers, [])
    try:
        if "fairness" in a.what:
            fairness(port, a.n)
        if "clients" in a.what:
            previews(port, 5)
            r1, l1, s1 = clients(port, 1, a.seconds)
            r8, l8, s8 = clients(port, 8, a.seconds)
            print(f"clients: 1 client {r1:.1f}/s p50 {pct(l1, 50):.1f} p99 {pct(l1, 99):.1f} ms "
                  f"{s1}; 8 clients {r8:.1f}/s p50 {pct(l8, 50):.1f} p99 {pct(l8, 99):.1f} ms "
                  f"{s8}; throughput {r8 / r1:.2f}x (target >= 2.5x, p99 <= 50 ms)")
    finally:
        if proc:
            proc.terminate()
            proc.wait(60)


if __name__ == "__main__":
    main()
