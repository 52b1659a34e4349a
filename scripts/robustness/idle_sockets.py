#!/usr/bin/env python3
"""Attack 7: idle sockets and upload load.

Part 1: 1000 WebSocket connections (raw sockets) that send hello and then nothing (no song,
never read); the server's CPU over --seconds (10) as % of one core. Target <= 5 % (old 71-91 %).
The server gets RLIMIT_NOFILE 4096 here (this part is about CPU, not descriptors).
Part 2 (the idle sockets closed first): 20 concurrent uploads of a 30 s stereo WAV while the
main stream plays the demo song; its fps over the uploads and the analysis that follows
(the window: until every upload is analysed, at least --window-min 10 s, at most --window-max 40 s).
Target: fps min >= 55 in every whole second (old 42); the largest gap is reported (old 295 ms).

    python3 scripts/robustness/idle_sockets.py [--bin target/debug/raybeat]
"""
import json
import threading
import time

import requests

from common import (all_songs, MainStream, ProcMonitor, Report, Server, arg_parser, body_json, log, raise_nofile, raw_ws_open, run_main,
                    sine_wav, upload, ws_frame)


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--sockets", type=int, default=1000)
    ap.add_argument("--seconds", type=float, default=10)
    ap.add_argument("--cpu-target", type=float, default=5.0, help="% of one core (default 5)")
    ap.add_argument("--uploads", type=int, default=20)
    ap.add_argument("--fps-target", type=float, default=55)
    ap.add_argument("--window-min", type=float, default=10)
    ap.add_argument("--window-max", type=float, default=40)
    a = ap.parse_args()
    rep = Report("idle_sockets")
    raise_nofile(a.sockets + 1024)
    srv = Server(a.bin, a.web, nofile=max(4096, a.sockets + 512)).start()
    mon = ProcMonitor(srv, interval=0.2)
    time.sleep(1.0)
    cpu_base = mon.cpu_percent(3)

    # --- part 1
    hello = ws_frame(json.dumps({"type": "hello", "v": 1, "client": "idle"}).encode())
    socks, statuses = [], []
    t = time.monotonic()
    for _ in range(a.sockets):
        try:
            s, st = raw_ws_open(srv.port, origin=srv.origin)
            if st == 101:
                s.sendall(hello)
            socks.append(s)
            statuses.append(st)
        except OSError as e:
            statuses.append(type(e).__name__)
    opened = statuses.count(101)
    log(f"# {opened} of {a.sockets} sockets upgraded in {time.monotonic() - t:.1f} s; CPU with none {cpu_base:.1f} %")
    time.sleep(2.0)
    cpu_idle = mon.cpu_percent(a.seconds)
    rep.check("idle_cpu", opened == a.sockets and cpu_idle is not None and cpu_idle <= a.cpu_target,
              f"{cpu_idle:.1f} % of one core over {a.seconds:.0f} s with {opened} idle sockets (target <= {a.cpu_target:.0f} %; {cpu_base:.1f} % with none)")
    for s in socks:
        s.close()
    time.sleep(1.5)

    # --- part 2
    wav = sine_wav(30, channels=2)
    stream = MainStream(srv).start()
    time.sleep(1.0)
    barrier = threading.Barrier(a.uploads)
    answers: list = [None] * a.uploads

    def one(i):
        barrier.wait()
        try:
            r = upload(srv, f"load{i}.wav", wav, timeout=120)
            answers[i] = (r.status_code, (body_json(r) or {}).get("id"))
        except requests.RequestException as e:
            answers[i] = (None, type(e).__name__)

    th = [threading.Thread(target=one, args=(i,)) for i in range(a.uploads)]
    t0 = time.monotonic()
    for x in th:
        x.start()
    for x in th:
        x.join(a.window_max)
    t_answered = time.monotonic()
    ids = [i for c, i in answers if c == 201]
    pending = set(ids)
    while pending and time.monotonic() - t0 < a.window_max:
        songs = {s["id"]: s["status"] for s in all_songs(srv.url)}
        pending = {i for i in pending if songs.get(i) not in ("ready", "failed")}
        if pending:
            time.sleep(0.5)
    stream.hold(t0, a.window_min)
    t1 = time.monotonic()
    st = stream.stats(since=t0, until=t1)
    stream.stop()
    n201 = sum(1 for c, _ in answers if c == 201)
    log(f"# uploads: {n201} x 201 after {t_answered - t0:.1f} s; {len(ids) - len(pending)} analysed after {t1 - t0:.1f} s; stream {st}")
    rep.check("uploads_201", n201 == a.uploads, f"{n201} of {a.uploads}")
    rep.check("stream_fps_under_uploads", st["fps_min"] is not None and st["fps_min"] >= a.fps_target,
              f"fps min {st['fps_min']} median {st['fps_median']} over {t1 - t0:.0f} s, max gap {st['max_gap_ms']} ms (target min >= {a.fps_target:.0f})"
              + (f"; stream error {st['stream_error']}" if st["stream_error"] else ""))
    survived = srv.alive() and srv.health(timeout=10)[0]
    mon.stop()
    peak = mon.peak_mb()
    srv.stop()
    rep.set(sockets=opened, cpu_idle_pct=cpu_idle, cpu_no_sockets_pct=cpu_base, uploads_201=n201, uploads_answered_s=t_answered - t0,
            analysed=len(ids) - len(pending), window_s=t1 - t0)
    return rep.finish(survived, f"{opened} idle sockets: {cpu_idle:.0f} % CPU; {a.uploads} uploads: fps min {st['fps_min']}, max gap {st['max_gap_ms']} ms",
                      peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
