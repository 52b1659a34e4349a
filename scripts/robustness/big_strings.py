#!/usr/bin/env python3
"""Attack 5: huge strings in parameters. With ten WebSocket connections open that never read
(raw sockets: the handshake, then nothing), twenty PATCH /api/params whose one mapping has the
source "lfo:" + 10 MB of 'x' (param, min and max from GET /api/scenes for the active scene);
then a PATCH with an override named by 1 MB of 'y', and one named by 60 kB (under a 64 kB
body limit, so it reaches the validation).

Target: every big PATCH 413 or 422; RSS within +--rss-growth-mb (100) of the level before them;
GET /api/params stays under 64 kB; both long-name PATCHes answer 4xx with a body under 4 kB.
(Old server: RSS 1.2 -> 3.6 GB, GET /api/params 10 MB, the name echoed three times.)

    python3 scripts/robustness/big_strings.py [--bin target/debug/raybeat]
"""
import json
import socket
import time

import requests

from common import MainStream, ProcMonitor, Report, Server, arg_parser, http_raw, log, raw_ws_open, run_main


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--patches", type=int, default=20)
    ap.add_argument("--mb", type=float, default=10, help="size of the source string in MB (default 10)")
    ap.add_argument("--sockets", type=int, default=10, help="WebSocket connections that never read (default 10)")
    ap.add_argument("--rss-growth-mb", type=float, default=100)
    ap.add_argument("--rss-cap-mb", type=float, default=6144, help="kill the server above this RSS (default 6144)")
    a = ap.parse_args()
    rep = Report("big_strings")
    srv = Server(a.bin, a.web).start()
    mon = ProcMonitor(srv, rss_limit_mb=a.rss_cap_mb)
    stream = MainStream(srv).start()
    active = requests.get(srv.url + "/api/params", timeout=5).json()["scene"]
    scene = next(s for s in requests.get(srv.url + "/api/scenes", timeout=5).json()["scenes"] if s["name"] == active)
    p = scene["params"][0]
    socks = []
    for _ in range(a.sockets):
        s = socket.socket()
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # a small window: the server's writes back up sooner
        s.close()
        s, status = raw_ws_open(srv.port, origin=srv.origin)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        socks.append((s, status))
    opened = sum(1 for _, st in socks if st == 101)
    time.sleep(1.0)
    rss0 = mon.rss_mb()
    mon.reset_hwm()
    big = "lfo:" + "x" * int(a.mb * 1e6)
    body = json.dumps({"mappings": [{"param": p["name"], "source": big, "gain": 1, "offset": 0, "min": p["min"], "max": p["max"], "smoothing_s": 0}]}).encode()
    codes = []
    t0 = time.monotonic()
    for i in range(a.patches):
        r = http_raw(srv.port, "PATCH", "/api/params", {"Content-Type": "application/json"}, body, timeout=60)
        codes.append(r.status if r.status else (r.error or "none"))
        log(f"# PATCH {i + 1}: {r!r} rss {mon.rss_mb() or 0:.0f} MB")
        if not srv.alive():
            break
    stream.hold(t0, 3)  # a window of a few seconds even when the answers are instant
    t1 = time.monotonic()
    mon.sample()
    peak = max(mon.peak_mb(since=t0), (mon.now() or (0, 0, 0))[1] / 1024)
    growth = peak - (rss0 or 0)
    st = stream.stats(since=t0, until=t1)
    rep.check("big_patch_413_or_422", all(c in (413, 422) for c in codes) and len(codes) == a.patches, f"codes {codes}")
    rep.check("rss_growth", growth <= a.rss_growth_mb and not mon.limit_hit,
              f"RSS {rss0 or 0:.0f} MB before, peak {peak:.0f} MB (+{growth:.0f} MB; target <= +{a.rss_growth_mb:.0f})"
              + (f"; killed at the {a.rss_cap_mb:.0f} MB cap" if mon.limit_hit else ""))
    params_size = None
    if srv.alive():
        g = requests.get(srv.url + "/api/params", timeout=30)
        params_size = len(g.content)
    rep.check("params_small", params_size is not None and params_size < 65536, f"GET /api/params is {params_size} bytes")
    # an override named by 1 MB: the error must not echo it
    name_body = json.dumps({"overrides": {"y" * 1_000_000: 0.5}}).encode()
    r = http_raw(srv.port, "PATCH", "/api/params", {"Content-Type": "application/json"}, name_body, timeout=30) if srv.alive() else None
    err_size = len(r.body) if r else None
    rep.check("long_name_error_small[1MB]", r is not None and r.status is not None and 400 <= r.status < 500 and err_size < 4096,
              f"{r.status if r else None}, error body {err_size} bytes: {r.body[:120] if r else b''!r}")
    # a name that fits a small body limit (60 kB) reaches the validation: it must not be echoed either
    name_body = json.dumps({"overrides": {"y" * 60_000: 0.5}}).encode()
    r60 = http_raw(srv.port, "PATCH", "/api/params", {"Content-Type": "application/json"}, name_body, timeout=30) if srv.alive() else None
    err60 = len(r60.body) if r60 else None
    rep.check("long_name_error_small[60kB]", r60 is not None and r60.status is not None and 400 <= r60.status < 500 and err60 < 4096,
              f"{r60.status if r60 else None}, error body {err60} bytes: {r60.body[:120] if r60 else b''!r}")
    stream.stop()
    survived = srv.alive() and srv.health(timeout=10)[0]
    for s, _ in socks:
        s.close()
    mon.stop()
    srv.stop()
    rep.set(sockets_open=opened, rss_before_mb=rss0, rss_growth_mb=growth, params_bytes=params_size, name_error_bytes=err_size,
            name60k_status=r60.status if r60 else None, name60k_error_bytes=err60,
            patch_codes="/".join(sorted(set(map(str, codes)))))
    return rep.finish(survived, f"PATCH {'/'.join(sorted(set(map(str, codes))))}; +{growth:.0f} MB; GET /api/params {params_size} B; "
                      f"1 MB / 60 kB-name errors {err_size} / {err60} B", peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
