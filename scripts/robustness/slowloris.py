#!/usr/bin/env python3
"""Attack 6: slowloris. Phase 1: 500 TCP connections each sending a request line and headers
one byte every --interval (3) s, never the blank line, held for --hold (40) s while
GET /api/health is probed every second. Phase 2: 1100 such connections against a server
started with RLIMIT_NOFILE 1024 (soft; the hard limit is left as it is), then one normal request.

Target: phase 1: every slow connection closed by the server by the end (its header-read
timeout, <= 30 s), /api/health answering within 1 s throughout; phase 2: the normal request
answered within --phase2-deadline (5) s. The attacker raises its own RLIMIT_NOFILE to 4096.

    python3 scripts/robustness/slowloris.py [--bin target/debug/raybeat]
"""
import random
import selectors
import socket
import statistics
import threading
import time

import requests

from common import MainStream, ProcMonitor, Report, Server, arg_parser, fd_count, log, raise_nofile, run_main


class Slow:
    """Slow connections: one byte of a never-ending header block every `interval` s."""

    def __init__(self, port: int, interval: float):
        self.port, self.interval = port, interval
        self.msg = (f"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUser-Agent: slowloris\r\nX-Slow: ").encode()
        self.sel = selectors.DefaultSelector()
        self.conns: dict[socket.socket, dict] = {}
        self.lock = threading.Lock()
        self.connect_failures = 0
        self.answered = 0  # connections that got some bytes back (a 408, say) before closing
        self._stop = threading.Event()
        self._th = threading.Thread(target=self._run, daemon=True)
        self._th.start()

    def open(self, n: int, t_budget: float = 15.0):
        t_end = time.monotonic() + t_budget
        for _ in range(n):
            if time.monotonic() > t_end:
                self.connect_failures += 1
                continue
            try:
                s = socket.create_connection(("127.0.0.1", self.port), timeout=2)
                s.setblocking(False)
                s.send(self.msg[:1])
            except OSError:
                self.connect_failures += 1
                continue
            with self.lock:
                self.conns[s] = {"pos": 1, "next": time.monotonic() + random.uniform(0, self.interval), "closed": None, "t0": time.monotonic()}
                self.sel.register(s, selectors.EVENT_READ)

    def _closed(self, s, now):
        c = self.conns[s]
        if c["closed"] is None:
            c["closed"] = now
            try:
                self.sel.unregister(s)
            except (KeyError, ValueError):
                pass

    def _run(self):
        while not self._stop.is_set():
            with self.lock:
                if not self.conns:
                    ev = []
                else:
                    ev = self.sel.select(timeout=0)
                now = time.monotonic()
                for key, _ in ev:
                    s = key.fileobj
                    try:
                        d = s.recv(4096)
                    except BlockingIOError:
                        continue
                    except OSError:
                        d = b""
                    if d:
                        self.answered += self.conns[s].get("got", 0) == 0
                        self.conns[s]["got"] = 1
                    else:
                        self._closed(s, now)
                for s, c in self.conns.items():
                    if c["closed"] is None and now >= c["next"]:
                        i = c["pos"]
                        b = self.msg[i:i + 1] if i < len(self.msg) else b"a"
                        try:
                            s.send(b)
                            c["pos"] += 1
                        except BlockingIOError:
                            pass
                        except OSError:
                            self._closed(s, now)
                        c["next"] = now + self.interval
            time.sleep(0.1)

    def held(self) -> int:
        with self.lock:
            return sum(1 for c in self.conns.values() if c["closed"] is None)

    def close_times(self) -> list[float]:
        with self.lock:
            return [c["closed"] - c["t0"] for c in self.conns.values() if c["closed"] is not None]

    def close(self):
        self._stop.set()
        self._th.join(timeout=2)
        for s in self.conns:
            try:
                s.close()
            except OSError:
                pass
        self.sel.close()


class Prober:
    """GET /api/health every `every` s on a fresh connection; latencies and failures."""

    def __init__(self, url: str, every: float = 1.0, timeout: float = 5.0):
        self.url, self.every, self.timeout = url, every, timeout
        self.lat: list[float] = []
        self.fail = 0
        self._stop = threading.Event()
        self._th = threading.Thread(target=self._run, daemon=True)
        self._th.start()

    def _run(self):
        while not self._stop.is_set():
            t = time.monotonic()
            try:
                with requests.Session() as s:
                    r = s.get(self.url + "/api/health", timeout=self.timeout, headers={"Connection": "close"})
                if r.status_code == 200:
                    self.lat.append(time.monotonic() - t)
                else:
                    self.fail += 1
            except requests.RequestException:
                self.fail += 1
                self.lat.append(time.monotonic() - t)
            self._stop.wait(max(0.0, self.every - (time.monotonic() - t)))

    def stop(self):
        self._stop.set()
        self._th.join(timeout=self.timeout + 1)


def one_request(url: str, timeout: float) -> tuple[int | None, float]:
    t = time.monotonic()
    try:
        r = requests.get(url + "/api/health", timeout=timeout, headers={"Connection": "close"})
        return r.status_code, time.monotonic() - t
    except requests.RequestException:
        return None, time.monotonic() - t


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--n1", type=int, default=500)
    ap.add_argument("--n2", type=int, default=1100)
    ap.add_argument("--hold", type=float, default=40, help="seconds phase 1 holds its connections (default 40)")
    ap.add_argument("--interval", type=float, default=3, help="seconds between bytes on a slow connection (default 3)")
    ap.add_argument("--phase2-deadline", type=float, default=5, help="the normal request of phase 2 must come back within this (default 5 s)")
    ap.add_argument("--server-nofile", type=int, default=1024)
    a = ap.parse_args()
    rep = Report("slowloris")
    mine = raise_nofile(4096)
    srv = Server(a.bin, a.web, nofile=a.server_nofile).start()
    mon = ProcMonitor(srv, interval=0.2)
    stream = MainStream(srv).start()

    # --- phase 1
    t0 = time.monotonic()
    slow = Slow(srv.port, a.interval)
    prober = Prober(srv.url)
    slow.open(a.n1)
    log(f"# phase 1: {slow.held()} slow connections open after {time.monotonic() - t0:.1f} s (attacker RLIMIT_NOFILE {mine}), server fds {fd_count(srv.pid)}")
    marks = {}
    for mark in (10, 20, 30, a.hold):
        time.sleep(max(0.0, t0 + mark - time.monotonic()))
        marks[mark] = slow.held()
        log(f"# t={mark:.0f} s: {marks[mark]} held, server fds {fd_count(srv.pid)}, health probes {len(prober.lat)} (failed {prober.fail})")
    prober.stop()
    t1 = time.monotonic()
    st = stream.stats(since=t0, until=t1)
    held40 = marks[a.hold]
    closes = slow.close_times()
    slow.close()
    worst = max(prober.lat) if prober.lat else None
    rep.check("p1_all_closed_by_server", held40 == 0 and slow.connect_failures == 0,
              f"{held40} of {a.n1} held after {a.hold:.0f} s" + (f"; closed after median {statistics.median(closes):.0f} s, last {max(closes):.0f} s" if closes else "")
              + (f"; {slow.connect_failures} connects failed" if slow.connect_failures else ""))
    rep.check("p1_health_within_1s", prober.fail == 0 and worst is not None and worst <= 1.0,
              f"{len(prober.lat)} probes, {prober.fail} failed, slowest {worst if worst is None else round(worst, 3)} s")

    # --- phase 2
    time.sleep(0.5)
    slow2 = Slow(srv.port, a.interval)
    u0 = time.monotonic()
    slow2.open(a.n2)
    log(f"# phase 2: {slow2.held()} slow connections open in {time.monotonic() - u0:.1f} s ({slow2.connect_failures} connects failed), server fds {fd_count(srv.pid)}")
    time.sleep(1.0)
    code, lat = one_request(srv.url, timeout=max(10.0, a.phase2_deadline))
    log(f"# phase 2 normal request: {code} after {lat:.2f} s; server fds {fd_count(srv.pid)}")
    rep.check("p2_normal_request_answered", code == 200 and lat <= a.phase2_deadline,
              f"{'answered ' + str(code) if code else 'no answer'} after {lat:.2f} s with {a.n2} slow connections (server RLIMIT_NOFILE {a.server_nofile}); target <= {a.phase2_deadline:.0f} s")
    held2 = slow2.held()
    slow2.close()
    stream.stop()
    time.sleep(0.5)
    survived = srv.alive() and srv.health(timeout=10)[0]
    mon.stop()
    peak = mon.peak_mb()
    srv.stop()
    rep.set(held_10s=marks[10], held_20s=marks[20], held_30s=marks[30], held_after_hold=held40, health_probes=len(prober.lat),
            health_failed=prober.fail, health_slowest_s=worst, p2_status=code, p2_seconds=lat, p2_held=held2)
    return rep.finish(survived, f"{held40}/{a.n1} held after {a.hold:.0f} s; health slowest {worst if worst is None else round(worst, 2)} s, {prober.fail} failed; "
                      f"with {a.n2}: {'answered in ' + format(lat, '.2f') + ' s' if code else 'blocked'}", peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
