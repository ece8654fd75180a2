#!/usr/bin/env python3
"""Load, soak and SIGTERM-under-load runs of `swatchd serve` with wrk, on loopback only.
A benchmark, not a test: every phase is bounded in time and prints one line of figures.

  load     wrk for --seconds (60) at 4 x workers connections, mixed previews
           (tests/bench/load_preview.lua): 0 crashes, 0 socket errors, every response 200 or
           503 with Retry-After; p50 / p99
  soak     --requests (10000) previews, sampling the resident memory of the HTTP process and of
           the workers every second: flat within 10% after warm-up (the first 20%); the
           result cache is 4 MiB, so it is full by then
  sigterm  wrk as in `load`; SIGTERM after a third of it: every request the server accepted
           is answered (no read errors or resets on accepted connections), and exit 0
Usage: nice -n 10 tests/bench/bench_load.py [--binary build/swatchd] [--workers 2]
       [--seconds 60] [--requests 10000] [load|soak|sigterm ...]
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
LUA = os.path.join(HERE, "load_preview.lua")


def start(binary, workers, extra=()):
    proc = subprocess.Popen([binary, "serve", "--port", "0", "--workers", str(workers), *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _started.append(proc)
    log = []
    port = None
    for line in proc.stderr:
        log.append(line)
        m = re.search(r"listening on http://[^:]+:(\d+)", line)
        if m:
            port = int(m.group(1))
            break
    threading.Thread(target=lambda: [log.append(l) for l in proc.stderr], daemon=True).start()
    end = time.time() + 180
    while time.time() < end:
        try:
            if urllib.request.urlopen(f"http://127.0.0.1:{port}/readyz", timeout=5).status == 200:
                return proc, port, log
        except OSError:
            time.sleep(0.2)
    raise SystemExit("not ready: " + "".join(log))


def children(pid):
    """Every child of pid, whichever of its threads forked it."""
    kids = []
    for task in os.listdir(f"/proc/{pid}/task") if os.path.isdir(f"/proc/{pid}/task") else []:
        try:
            with open(f"/proc/{pid}/task/{task}/children") as f:
                kids += [int(p) for p in f.read().split()]
        except OSError:
            pass
    return kids


def rss_mib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def wrk(port, connections, seconds, requests_per_thread=0, threads=2):
    env = dict(os.environ)
    if requests_per_thread:
        env["SWATCHD_WRK_REQUESTS"] = str(requests_per_thread)
    proc = subprocess.Popen(["wrk", "-t", str(threads), "-c", str(connections), "-d",
                             f"{int(seconds)}s", "--timeout", "60s", "-s", LUA,
                             f"http://127.0.0.1:{port}"],
                            stdout=subprocess.PIPE, text=True, env=env)
    out, done = [], 0
    for line in proc.stdout:
        out.append(line)
        if line.strip() == "THREAD_DONE":
            done += 1
            if done == threads:  # every thread reached its count: end wrk's -d sleep now
                proc.send_signal(signal.SIGINT)
    proc.wait()
    m = re.search(r"^RESULT (.*)$", "".join(out), re.M)
    if not m:
        raise SystemExit("wrk printed no RESULT:\n" + "".join(out))
    return dict(kv.split("=") for kv in m.group(1).split())


def verdict(r):
    socket_errors = sum(int(r[k]) for k in ("connect_errors", "read_errors", "write_errors",
                                            "timeouts"))
    bad = int(r["503_no_retry_after"]) + int(r["other"])
    return socket_errors, bad


def crashes(log):
    return sum("failed while rendering" in l or "could not start" in l for l in log)


def load(a):
    proc, port, log = start(a.binary, a.workers)
    r = wrk(port, 4 * a.workers, a.seconds)
    alive = proc.poll() is None
    proc.terminate()
    code = proc.wait(120)
    sock, bad = verdict(r)
    print(f"load: {a.seconds:.0f} s, {4 * a.workers} connections, {a.workers} workers: "
          f"{r['requests']} responses ({r['200']} x 200, {r['503_retry_after']} x 503+Retry-After, "
          f"{bad} other), p50 {r['p50_ms']} ms p99 {r['p99_ms']} ms, socket errors {sock}, "
          f"server alive {alive}, worker crashes {crashes(log)}, exit {code}")


def soak(a):
    # A 4 MiB result cache fills within the warm-up (every request is a new material), so what
    # is measured after it is the steady state, its evictions included; at the default 64 MiB
    # the cache's own fill would read as growth.
    proc, port, log = start(a.binary, a.workers, ["--result-cache-bytes", str(4 << 20)])
    samples, stop = [], threading.Event()

    def sample():
        while not stop.is_set():
            kids = children(proc.pid)
            samples.append((time.time(), rss_mib(proc.pid), sum(rss_mib(k) for k in kids)))
            time.sleep(1)

    t = threading.Thread(target=sample)
    t.start()
    threads = 2
    r = wrk(port, 4 * a.workers, 3600, requests_per_thread=a.requests // threads,
            threads=threads)
    stop.set()
    t.join()
    proc.terminate()
    code = proc.wait(120)
    warm = samples[len(samples) // 5:]
    def spread(i):
        v = [s[i] for s in warm]
        return min(v), max(v), (max(v) - min(v)) / min(v) * 100 if min(v) else 0
    h, w = spread(1), spread(2)
    sock, bad = verdict(r)
    print(f"soak: {r['requests']} responses in {r['seconds']} s ({r['200']} x 200, "
          f"{r['503_retry_after']} x 503+Retry-After, {bad} other, socket errors {sock}); "
          f"RSS after warm-up: HTTP process {h[0]:.0f}..{h[1]:.0f} MiB ({h[2]:.1f}%), "
          f"workers {w[0]:.0f}..{w[1]:.0f} MiB ({w[2]:.1f}%); first/last HTTP "
          f"{warm[0][1]:.0f}/{warm[-1][1]:.0f} MiB, workers {warm[0][2]:.0f}/{warm[-1][2]:.0f} MiB;"
          f" exit {code}")


def sigterm(a):
    proc, port, log = start(a.binary, a.workers)
    result = {}
    t = threading.Thread(target=lambda: result.update(wrk(port, 4 * a.workers, a.seconds)))
    t.start()
    time.sleep(a.seconds / 3)
    proc.terminate()
    t0 = time.time()
    code = proc.wait(120)
    exit_s = time.time() - t0
    t.join()
    r = result
    print(f"sigterm: after {a.seconds / 3:.0f} s of load, exit {code} after {exit_s:.1f} s; "
          f"{r['requests']} responses ({r['200']} x 200, {r['503_retry_after']} x "
          f"503+Retry-After, {int(r['503_no_retry_after']) + int(r['other'])} other); read "
          f"errors {r['read_errors']} (accepted, not answered), write errors {r['write_errors']}, "
          f"timeouts {r['timeouts']}, connect errors {r['connect_errors']} (refused after the "
          f"listener closed)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default="build/swatchd")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--requests", type=int, default=10000)
    ap.add_argument("what", nargs="*", default=["load", "soak", "sigterm"])
    a = ap.parse_args()
    for w in a.what:
        {"load": load, "soak": soak, "sigterm": sigterm}[w](a)
        sys.stdout.flush()


_started = []


if __name__ == "__main__":
    try:
        main()
    finally:
        for p in _started:  # a phase that failed leaves no server behind
            if p.poll() is None:
                p.kill()
