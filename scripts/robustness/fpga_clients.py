#!/usr/bin/env python3
"""Attack 9: ten clients open the FPGA view at once (issue 22).

The server runs with its default FPGA settings (boards and process cap: one per core beyond
the first). The box model is built and started first (not timed: about a minute). Then,
while the main stream plays the demo song, ten clients open /api/fpga/ws at once, two for
each of five scenes. Checks:
* every client gets a frame or a `busy` error (with retry_after_s) within 2 s;
* the number of model processes (the server's harness children) never exceeds the cap;
* the main /api/ws stream keeps >= 55 fps in every whole second of the 10 s window.

    python3 scripts/robustness/fpga_clients.py [--bin target/release/raybeat] [--boards K]
"""
import json
import os
import threading
import time

from common import CACHE, MainStream, Report, Server, arg_parser, log, run_main

SCENES = ["box", "crosses", "menger", "sierpinski", "shapes"]


def harness_processes() -> int:
    """Running Verilator harnesses of this script's server (their path is under its data folder)."""
    n = 0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")[0].decode(errors="replace")
        except OSError:
            continue
        if cmd.endswith("/harness") and str(DATA) in cmd:
            n += 1
    return n


DATA = CACHE / "fpga-clients-data"  # kept between runs: the model is built once


def client(url: str, out: dict, t0: float, window: float):
    from websockets.sync.client import connect
    out["first"] = None
    out["frames"] = 0
    try:
        with connect(url, open_timeout=10, max_size=None, compression=None, close_timeout=1) as ws:
            while time.monotonic() < t0 + window:
                try:
                    m = ws.recv(timeout=0.5)
                except TimeoutError:
                    continue
                if isinstance(m, bytes):
                    out["frames"] += 1
                    if out["first"] is None:
                        out["first"] = ("frame", time.monotonic() - t0)
                    continue
                v = json.loads(m)
                if v.get("type") == "error" and out["first"] is None:
                    out["first"] = (v.get("code"), time.monotonic() - t0)
                    out["retry"] = v.get("retry_after_s")
                    out["message"] = v.get("message")
    except Exception as e:  # noqa: BLE001 (a closed socket after busy ends here)
        out.setdefault("closed", f"{type(e).__name__}")


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--boards", type=int, default=None, help="--fpga-boards for the server (default: its own)")
    ap.add_argument("--window", type=float, default=10.0)
    ap.add_argument("--fps-target", type=float, default=55)
    a = ap.parse_args()
    rep = Report("fpga_clients")
    DATA.mkdir(parents=True, exist_ok=True)
    extra = ("--fpga-boards", str(a.boards)) if a.boards else ()
    srv = Server(a.bin, a.web, data=str(DATA), extra=extra).start()
    base = f"ws://127.0.0.1:{srv.port}/api/fpga/ws"
    # the box model, built (first run) and started, as a page that opened the view before
    warm: dict = {}
    # it stays open through the window (daemon: it ends with the script), so box stays watched
    th = threading.Thread(target=client, args=(f"{base}?scene=box", warm, time.monotonic(), 900.0), daemon=True)
    t = time.monotonic()
    th.start()
    while warm.get("first") is None and time.monotonic() - t < 600:
        time.sleep(0.2)
    log(f"# box model ready after {time.monotonic() - t:.1f} s: {warm.get('first')}")
    main = MainStream(srv).start()
    time.sleep(2.0)
    t0 = time.monotonic()
    outs = [dict() for _ in range(10)]
    threads = [threading.Thread(target=client, args=(f"{base}?scene={SCENES[i % 5]}", outs[i], t0, a.window)) for i in range(10)]
    for c in threads:
        c.start()
    most = 0
    while time.monotonic() < t0 + a.window:
        most = max(most, harness_processes())
        time.sleep(0.1)
    for c in threads:
        c.join(timeout=5)
    st = main.stats(since=t0, until=t0 + a.window)
    cap = (os.cpu_count() or 2) - 1 if not a.boards else max(a.boards, (os.cpu_count() or 2) - 1)
    cap = max(cap, 1)
    late = [(SCENES[i % 5], o.get("first")) for i, o in enumerate(outs) if o.get("first") is None or o["first"][1] > 2.0 or o["first"][0] not in ("frame", "busy")]
    busy = sum(1 for o in outs if o.get("first", (None,))[0] == "busy")
    framed = sum(1 for o in outs if o.get("first", (None,))[0] == "frame")
    rep.check("answer_within_2s", not late, f"{framed} clients got frames, {busy} heard busy (retry_after_s {sorted({o.get('retry') for o in outs if o.get('retry')})}); late or other: {late}")
    rep.check("process_cap", most <= cap, f"at most {most} model processes (cap {cap})")
    rep.check("main_stream_fps", st["fps_min"] is not None and st["fps_min"] >= a.fps_target, f"main stream fps min {st['fps_min']}, median {st['fps_median']}, largest gap {st['max_gap_ms']} ms (target >= {a.fps_target:.0f})")
    frames = [o.get("frames", 0) for o in outs]
    rep.set(fpga_frames=sum(frames), most_processes=most, busy=busy, framed=framed)
    log(f"# frames per client over {a.window:.0f} s: {frames}")
    main.stop()
    return rep.finish(srv.proc.poll() is None, "served", stream=st)


if __name__ == "__main__":
    run_main(main)
