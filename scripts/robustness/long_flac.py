#!/usr/bin/env python3
"""Attack 1: a 10-hour silent FLAC (5.5 MB) uploaded to POST /api/songs.

Target: 413 with {"error":{"code":"too_long","message": naming the limit (120 minutes by
default, written as 120, 2:00:00 or 2 h)}} within --max-seconds, peak RSS under --rss-target-mb, /api/health still answering;
and a 1-hour silent FLAC on a fresh server is accepted (201), its peak RSS reported.
The server is killed if its RSS passes --rss-cap-mb (the old server passed 8 GB in 27 s).

    python3 scripts/robustness/long_flac.py [--bin target/debug/raybeat]
"""
import time

import requests

from common import (MainStream, ProcMonitor, Report, Server, arg_parser, body_json, http_raw, log, multipart,
                    run_main, silent_flac)


def upload_flac(srv: Server, path, name: str, cap_mb: float, timeout: float):
    mon = ProcMonitor(srv, rss_limit_mb=cap_mb)
    mon.reset_hwm()
    body, ctype = multipart("file", name, path.read_bytes(), "audio/flac")
    t0 = time.monotonic()
    r = http_raw(srv.port, "POST", "/api/songs", {"Content-Type": ctype}, body, timeout=timeout)
    t1 = time.monotonic()
    time.sleep(0.3)  # memory the answer leaves behind still counts
    mon.sample()
    mon.stop()
    return r, t0, t1, mon


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--rss-cap-mb", type=float, default=4096, help="kill the server above this RSS (default 4096)")
    ap.add_argument("--rss-target-mb", type=float, default=512, help="peak RSS the refusal must stay under (default 512)")
    ap.add_argument("--max-seconds", type=float, default=10, help="the refusal must come within this (default 10)")
    ap.add_argument("--analysis-wait", type=float, default=40, help="follow the 1 h song's analysis this long at most (default 40 s)")
    ap.add_argument("--limit-minutes", default="120", help="the limit the message must name: 120, 2:00:00 or 2 h (default 120)")
    a = ap.parse_args()
    rep = Report("long_flac")
    flac10, flac1 = silent_flac(10), silent_flac(1)

    # --- 10 hours: must be refused
    srv = Server(a.bin, a.web, name="server-10h").start()
    stream = MainStream(srv).start()
    r, t0, t1, mon = upload_flac(srv, flac10, "s.flac", a.rss_cap_mb, timeout=45)
    if not mon.limit_hit:
        stream.hold(t0, 3)  # a window of a few seconds even when the answer is instant
    st = stream.stats(since=t0, until=max(t1 + 0.3, time.monotonic()) if not mon.limit_hit else t1)
    stream.stop()
    peak10 = mon.peak_mb()
    ok_health, _ = srv.health() if srv.alive() else (False, None)
    survived = not mon.limit_hit and srv.alive() and ok_health
    b = body_json(r) or {}
    err = b.get("error") if isinstance(b.get("error"), dict) else {}
    log(f"# 10 h: {r!r} body={r.body[:300]!r} peak={peak10:.0f} MB")
    rep.check("10h_status_413", r.status == 413, f"status {r.status} after {t1 - t0:.1f} s" + (f" ({r.error})" if r.error else ""))
    rep.check("10h_code_too_long", err.get("code") == "too_long", f"code {err.get('code')!r}")
    lim = int(a.limit_minutes)
    forms = [str(lim), f"{lim // 60}:{lim % 60:02d}:00", f"{lim // 60} h", f"{lim // 60} hour"] if lim % 60 == 0 else [str(lim), f"{lim // 60}:{lim % 60:02d}:00"]
    msg = str(err.get("message", ""))
    rep.check("10h_message_names_limit", any(f in msg for f in forms), f"message {msg[:160]!r} (looking for one of {forms})")
    rep.check("10h_quick", r.status is not None and t1 - t0 <= a.max_seconds, f"{t1 - t0:.1f} s (target <= {a.max_seconds:.0f} s)")
    rep.check("10h_peak_rss", peak10 < a.rss_target_mb and not mon.limit_hit,
              f"peak {peak10:.0f} MB (target < {a.rss_target_mb:.0f} MB)" + (f"; killed at the {a.rss_cap_mb:.0f} MB cap after {mon.limit_hit_at - t0:.1f} s" if mon.limit_hit else ""))
    rep.check("10h_health_after", ok_health, "GET /api/health answers" if ok_health else "no answer (server dead or hung)")
    srv.stop()
    if mon.limit_hit:
        o10 = f"10h: killed at {peak10:.0f} MB after {mon.limit_hit_at - t0:.0f} s, no answer"
    else:
        o10 = f"10h: {r.status or r.error} {err.get('code') or ''} in {t1 - t0:.1f} s".replace("  ", " ")

    # --- 1 hour: must be accepted (fresh server, so its peak is its own)
    srv1 = Server(a.bin, a.web, name="server-1h").start()
    mon1 = ProcMonitor(srv1, rss_limit_mb=a.rss_cap_mb)
    body, ctype = multipart("file", "s1h.flac", flac1.read_bytes(), "audio/flac")
    u0 = time.monotonic()
    r1 = http_raw(srv1.port, "POST", "/api/songs", {"Content-Type": ctype}, body, timeout=50)
    u1 = time.monotonic()
    peak1_upload = mon1.peak_mb()
    # the analysis that follows holds the decoded audio too: follow it to the end (<= --analysis-wait s)
    sid, status1 = (body_json(r1) or {}).get("id"), None
    while sid and srv1.alive() and time.monotonic() - u1 < a.analysis_wait:
        try:
            status1 = requests.get(f"{srv1.url}/api/songs/{sid}", timeout=5).json().get("status")
        except Exception:  # noqa: BLE001
            status1 = None
        if status1 in ("ready", "failed"):
            break
        time.sleep(0.5)
    ua = time.monotonic()
    mon1.stop()
    peak1 = mon1.peak_mb()
    log(f"# 1 h: {r1!r} peak at the answer {peak1_upload:.0f} MB, with the analysis {peak1:.0f} MB (status {status1} after {ua - u1:.0f} s)")
    rep.check("1h_accepted_201", r1.status == 201, f"status {r1.status} after {u1 - u0:.1f} s, peak {peak1_upload:.0f} MB at the answer, {peak1:.0f} MB with the analysis ({status1} {ua - u1:.0f} s later)")
    alive1 = srv1.alive() and srv1.health()[0]
    srv1.stop()
    rep.set(answer_10h=r.status, seconds_10h=t1 - t0, status_1h=r1.status, seconds_1h=u1 - u0,
            peak_rss_1h_upload_mb=peak1_upload, peak_rss_1h_mb=peak1, analysis_1h=status1, analysis_1h_s=ua - u1)
    return rep.finish(survived and alive1, f"{o10}; 1h: {r1.status or r1.error} in {u1 - u0:.1f} s, peak {peak1:.0f} MB",
                      peak_rss_mb=peak10, stream=st)


if __name__ == "__main__":
    run_main(main)
