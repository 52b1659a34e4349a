#!/usr/bin/env python3
"""Attack 2: stored script. A valid 1 s WAV carrying a RIFF chunk with
<script>fetch('/api/params',{method:'PUT',...})</script>, uploaded as cover.html, page.html,
script.sh, noext, x.aiff and a.verylongextension.

Target: every upload 201; its audio_url serves Content-Type audio/wav (or audio/x-wav; any
audio/* with --any-audio-type) with X-Content-Type-Options: nosniff; GET / carries a
Content-Security-Policy; after a restart on the same --data folder every uploaded id is
still in GET /api/songs.

    python3 scripts/robustness/stored_script.py [--bin target/debug/raybeat]
"""
import time

import requests

from common import all_songs, MainStream, ProcMonitor, Report, Server, arg_parser, body_json, log, run_main, sine_wav, upload, with_chunk

NAMES = ["cover.html", "script.sh", "noext", "x.aiff", "page.html", "a.verylongextension"]
PAYLOAD = (b"<html><body><script>fetch('/api/params',{method:'PUT',headers:{'Content-Type':'application/json'},"
           b"body:JSON.stringify({scene:'menger',overrides:{twist:0.6}})})</script></body></html>")


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--any-audio-type", action="store_true", help="accept any audio/* type, not only audio/wav or audio/x-wav")
    a = ap.parse_args()
    rep = Report("stored_script")
    wav = with_chunk(sine_wav(1.0), b"junk", PAYLOAD)
    srv = Server(a.bin, a.web).start()
    mon = ProcMonitor(srv)
    stream = MainStream(srv).start()
    t0 = time.monotonic()
    ids, types = {}, []
    for name in NAMES:
        r = upload(srv, name, wav)
        b = body_json(r) or {}
        ok = r.status_code == 201 and "id" in b
        rep.check(f"upload_201[{name}]", ok, f"{r.status_code} {r.text[:120] if not ok else 'id ' + b['id']}")
        if not ok:
            types.append(f"{name}:{r.status_code}")
            continue
        ids[name] = b["id"]
        url = b.get("audio_url") or f"/api/songs/{b['id']}/audio"
        g = requests.get(srv.url + url, timeout=10)
        ct = g.headers.get("content-type", "")
        nosniff = g.headers.get("x-content-type-options", "").lower() == "nosniff"
        good_type = ct.startswith("audio/") if a.any_audio_type else ct.split(";")[0].strip() in ("audio/wav", "audio/x-wav")
        types.append(f"{name}:{ct or '(none)'}")
        rep.check(f"audio_type[{name}]", g.status_code == 200 and good_type, f"GET {url}: {g.status_code} Content-Type {ct!r}")
        rep.check(f"nosniff[{name}]", nosniff, f"X-Content-Type-Options {g.headers.get('x-content-type-options')!r}")
    page = requests.get(srv.url + "/", timeout=10)
    csp = page.headers.get("content-security-policy")
    rep.check("page_csp", bool(csp), f"GET / {page.status_code}: Content-Security-Policy {csp!r}")
    stream.hold(t0, 3)
    t1 = time.monotonic()
    st = stream.stats(since=t0, until=t1)
    stream.stop()
    mon.stop()
    peak = mon.peak_mb()

    # restart on the same data folder: every upload must come back
    srv.restart()
    listed = {s["id"]: s for s in all_songs(srv.url)}
    lost = [f"{n}({i})" for n, i in ids.items() if i not in listed]
    rep.check("kept_after_restart", not lost and len(ids) == len(NAMES),
              f"{len(ids) - len(lost)} of {len(ids)} uploaded ids listed after the restart" + (f"; lost {', '.join(lost)}" if lost else ""))
    survived = srv.alive() and srv.health()[0]
    srv.stop()
    log("# content types: " + " ".join(types))
    rep.set(uploaded=len(ids), lost_after_restart=len(lost), csp=bool(csp), types=" ".join(types))
    return rep.finish(survived, f"{len(ids)}/{len(NAMES)} stored; {len(lost)} lost on restart; CSP {'yes' if csp else 'no'}",
                      peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
