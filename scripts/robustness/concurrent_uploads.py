#!/usr/bin/env python3
"""Attack 3: 20 concurrent uploads (threads, released together) of the same small WAV, all
named same.wav.

Target: 20 distinct ids in the 201 answers and 20 songs of "kind":"upload" in GET /api/songs
(none overwritten or lost), each serving its own audio.

    python3 scripts/robustness/concurrent_uploads.py [--bin target/debug/raybeat] [--n 20]
"""
import threading
import time

import requests

from common import all_songs, MainStream, ProcMonitor, Report, Server, arg_parser, body_json, log, run_main, sine_wav, upload


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--n", type=int, default=20, help="concurrent uploads (default 20)")
    a = ap.parse_args()
    rep = Report("concurrent_uploads")
    wav = sine_wav(1.0)
    srv = Server(a.bin, a.web).start()
    mon = ProcMonitor(srv)
    stream = MainStream(srv).start()
    barrier = threading.Barrier(a.n)
    answers: list = [None] * a.n

    def one(i):
        barrier.wait()
        try:
            r = upload(srv, "same.wav", wav, timeout=60)
            answers[i] = (r.status_code, (body_json(r) or {}).get("id"))
        except requests.RequestException as e:
            answers[i] = (None, f"{type(e).__name__}")

    t0 = time.monotonic()
    th = [threading.Thread(target=one, args=(i,)) for i in range(a.n)]
    for t in th:
        t.start()
    for t in th:
        t.join(90)
    stream.hold(t0, 3)
    t1 = time.monotonic()
    st = stream.stats(since=t0, until=t1)
    stream.stop()
    codes = [c for c, _ in answers]
    ids = [i for c, i in answers if c == 201]
    songs = all_songs(srv.url)
    uploads = [s for s in songs if s.get("kind") == "upload"]
    n201 = codes.count(201)
    rep.check("all_201", n201 == a.n, f"{n201} of {a.n} answered 201; codes {sorted(set(map(str, codes)))}")
    rep.check("distinct_ids", len(set(ids)) == a.n, f"{len(set(ids))} distinct ids among {len(ids)} answers")
    rep.check("listed_uploads", len(uploads) == a.n, f"{len(uploads)} songs of kind upload in GET /api/songs")
    # each id's audio is there (a shared file name would leave some ids pointing at nothing or at another's file)
    missing = [i for i in set(ids) if requests.get(f"{srv.url}/api/songs/{i}/audio", timeout=10, headers={"Range": "bytes=0-3"}).status_code not in (200, 206)]
    rep.check("audio_served", not missing, f"{len(set(ids)) - len(missing)} of {len(set(ids))} ids serve audio")
    survived = srv.alive() and srv.health()[0]
    mon.stop()
    peak = mon.peak_mb()
    srv.stop()
    log(f"# ids: {sorted(ids)}")
    rep.set(answered_201=n201, distinct_ids=len(set(ids)), listed_uploads=len(uploads))
    return rep.finish(survived, f"{n201}x201, {len(set(ids))} distinct ids, {len(uploads)} listed", peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
