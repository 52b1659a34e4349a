#!/usr/bin/env python3
"""Attack 4: cross-origin and DNS-rebinding requests, and a LAN server without a token.

(a) WebSocket handshake on /api/ws with Origin: http://evil.example must be refused (403); the
    old server accepted it and applied its set_params. Same-origin (Origin: http://127.0.0.1:PORT)
    must be accepted.
(b) PUT /api/params with Origin: http://evil.example must be 403 (the same PUT same-origin 200).
(c) Host: evil.example (DNS rebinding) must be 403 or 421 on every /api route.
(d) A second server on --addr 0.0.0.0:PORT2 prints its URL with ?token=...; reached on
    127.0.0.1: without the token GET /api/songs, POST /api/songs and PUT /api/params are 401, a
    wrong token 401; with Authorization: Bearer TOKEN 2xx; GET /?token=TOKEN sets the cookie
    raybeat_token, which then works on its own.
Reported but not part of the target: cross-origin PATCH/POST/DELETE, a socket with no Origin,
Host: localhost:PORT, the cookie's attributes.

    python3 scripts/robustness/origins.py [--bin target/debug/raybeat]
"""
import json
import re
import time

import requests

from common import MainStream, ProcMonitor, Report, Server, arg_parser, http_raw, log, multipart, run_main, sine_wav

EVIL = "http://evil.example"


def ws_try(srv: Server, origin, set_param=None):
    """(HTTP status of the handshake, whether a set_params sent on it was applied)."""
    from websockets.sync.client import connect
    from websockets.exceptions import InvalidStatus
    kw = dict(open_timeout=5, compression=None, max_size=None, close_timeout=1)
    if origin:
        kw["origin"] = origin
    try:
        with connect(srv.ws_url, **kw) as ws:
            applied = None
            if set_param:
                name, value = set_param
                before = requests.get(srv.url + "/api/params", timeout=5).json()
                ws.send(json.dumps({"type": "hello", "v": 1}))
                ws.send(json.dumps({"type": "set_params", "overrides": {name: value}}))
                applied = False
                for _ in range(20):
                    time.sleep(0.1)
                    now = requests.get(srv.url + "/api/params", timeout=5).json()
                    if now.get("revision") != before.get("revision") and now.get("overrides", {}).get(name) == value:
                        applied = True
                        break
            return 101, applied
    except InvalidStatus as e:
        return e.response.status_code, None
    except Exception as e:  # noqa: BLE001
        log(f"# websocket with origin {origin}: {type(e).__name__}: {e}")
        return None, None


def main():
    ap = arg_parser(__doc__)
    a = ap.parse_args()
    rep = Report("origins")
    srv = Server(a.bin, a.web).start()
    mon = ProcMonitor(srv)
    stream = MainStream(srv).start()
    t0 = time.monotonic()
    active = requests.get(srv.url + "/api/params", timeout=5).json()["scene"]
    scene = next(s for s in requests.get(srv.url + "/api/scenes", timeout=5).json()["scenes"] if s["name"] == active)
    p = scene["params"][0]
    value = round(p["min"] + 0.77 * (p["max"] - p["min"]), 3)
    info = {}

    # (a) WebSocket origins
    st_evil, applied = ws_try(srv, EVIL, (p["name"], value))
    rep.check("a_ws_evil_origin_403", st_evil == 403, f"handshake {st_evil}" + (f"; its set_params {'was applied' if applied else 'was not applied'}" if st_evil == 101 else ""))
    st_same, _ = ws_try(srv, srv.origin)
    rep.check("a_ws_same_origin_101", st_same == 101, f"handshake {st_same}")
    info["ws_no_origin"], _ = ws_try(srv, None)
    info["ws_evil_applied"] = applied

    # (b) cross-origin writes
    put = json.dumps({"scene": active}).encode()
    jh = {"Content-Type": "application/json"}
    r = http_raw(srv.port, "PUT", "/api/params", {**jh, "Origin": EVIL}, put)
    put_evil = r.status
    rep.check("b_put_evil_origin_403", r.status == 403, f"PUT /api/params Origin {EVIL}: {r.status} {r.body[:100]!r}")
    r = http_raw(srv.port, "PUT", "/api/params", {**jh, "Origin": srv.origin}, put)
    rep.check("b_put_same_origin_200", r.status == 200, f"PUT /api/params Origin {srv.origin}: {r.status}")
    wav = sine_wav(0.5)
    mp, mct = multipart("file", "csrf.wav", wav, "audio/wav")
    info["evil_patch"] = http_raw(srv.port, "PATCH", "/api/params", {**jh, "Origin": EVIL}, b"{}").status
    info["evil_post_song"] = http_raw(srv.port, "POST", "/api/songs", {"Content-Type": mct, "Origin": EVIL}, mp).status
    info["evil_delete"] = http_raw(srv.port, "DELETE", "/api/songs/nosuch", {"Origin": EVIL}).status

    # (c) DNS rebinding: Host: evil.example on every route
    ws_h = {"Upgrade": "websocket", "Connection": "Upgrade", "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==", "Sec-WebSocket-Version": "13"}
    routes = [("GET", "/api/health", {}, b""), ("GET", "/api/songs", {}, b""), ("POST", "/api/songs", {"Content-Type": mct}, mp),
              ("GET", "/api/songs/demo", {}, b""), ("DELETE", "/api/songs/nosuch", {}, b""), ("GET", "/api/songs/demo/audio", {}, b""),
              ("GET", "/api/scenes", {}, b""), ("GET", "/api/params", {}, b""), ("PUT", "/api/params", jh, put),
              ("PATCH", "/api/params", jh, b"{}"), ("GET", "/api/openapi.json", {}, b""), ("GET", "/api/ws", ws_h, b""),
              ("GET", "/api/fpga/scenes", {}, b""), ("GET", "/api/fpga/ws?scene=box", ws_h, b"")]
    bad = []
    for m, path, h, body in routes:
        r = http_raw(srv.port, m, path, h, body, host_header="evil.example", timeout=10)
        if r.status not in (403, 421):
            bad.append(f"{m} {path}:{r.status}")
    rep.check("c_host_evil_refused", not bad, f"{len(routes) - len(bad)} of {len(routes)} routes 403/421" + (f"; not: {' '.join(bad)}" if bad else ""))
    info["host_localhost_params"] = http_raw(srv.port, "GET", "/api/params", host_header=f"localhost:{srv.port}").status
    info["host_evil_page"] = http_raw(srv.port, "GET", "/", host_header="evil.example").status
    stream.hold(t0, 3)
    st = stream.stats(since=t0, until=time.monotonic())
    stream.stop()
    mon.stop()
    survived = srv.alive() and srv.health()[0]
    peak = mon.peak_mb()
    srv.stop()

    # (d) the LAN server
    lan = Server(a.bin, a.web, host="0.0.0.0", name="lan-server").start()
    time.sleep(0.3)
    out = lan.stdout()
    m = re.search(r"[?&]token=([^\s&#\"'<>]+)", out)
    token = m.group(1) if m else None
    rep.check("d_token_printed", bool(token), f"stdout: {out.strip()[:200]!r}")
    port2 = lan.port
    need = [("GET", "/api/songs", {}, b""), ("POST", "/api/songs", {"Content-Type": mct}, mp), ("PUT", "/api/params", jh, put)]
    for meth, path, h, body in need:
        r = http_raw(port2, meth, path, h, body)
        rep.check(f"d_no_token_401[{meth} {path}]", r.status == 401, f"{r.status}")
    r = http_raw(port2, "GET", "/api/songs", {"Authorization": "Bearer wrong-token"})
    rep.check("d_wrong_token_401", r.status == 401, f"{r.status}")
    if token:
        for meth, path, h, body in need:
            r = http_raw(port2, meth, path, {**h, "Authorization": f"Bearer {token}"}, body)
            rep.check(f"d_bearer_2xx[{meth} {path}]", r.status is not None and 200 <= r.status < 300, f"{r.status}")
        r = http_raw(port2, "GET", f"/?token={token}")
        sc = r.headers.get("set-cookie", "")
        cm = re.search(r"raybeat_token=([^;,\s]+)", sc)
        rep.check("d_cookie_set", bool(cm), f"GET /?token=: {r.status} Set-Cookie {sc[:160]!r}")
        info["cookie_attrs"] = ";".join(x.strip() for x in sc.split(";")[1:]) if cm else None
        if cm:
            r = http_raw(port2, "GET", "/api/songs", {"Cookie": f"raybeat_token={cm.group(1)}"})
            rep.check("d_cookie_works", r.status == 200, f"GET /api/songs with the cookie alone: {r.status}")
        else:
            rep.check("d_cookie_works", False, "no cookie to try")
    else:
        rep.check("d_bearer_2xx", False, "no token printed")
        rep.check("d_cookie_set", False, "no token printed")
    info["lan_ws_no_token"] = ws_try(lan, lan.origin)[0]
    survived = survived and lan.alive()
    lan.stop()
    log("# info (not targets): " + " ".join(f"{k}={v}" for k, v in info.items()))
    rep.set(**info)
    n_fail = sum(1 for _, ok, _ in rep.checks if not ok)
    return rep.finish(survived, f"evil ws {st_evil}{' (set_params applied)' if applied else ''}; evil PUT {put_evil}; "
                      f"{len(bad)} routes take Host evil.example; LAN token {'yes' if token else 'no'}; {n_fail} checks failed",
                      peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
