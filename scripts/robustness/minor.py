#!/usr/bin/env python3
"""Attack 8: the small ones.

* PATCH /api/params {"overide": {}} (a misspelt field) must be 422 naming the field (old: 200).
* GET /api/fpga/ws without `scene` must answer a JSON error body, both as a plain GET and as a
  WebSocket upgrade request (old: plain text).
* A WebSocket message over 2 MB on /api/ws must get a close frame with code 1009 and a reason
  (old: the connection dropped, 1006, no reason).

    python3 scripts/robustness/minor.py [--bin target/debug/raybeat]
"""
import json
import select
import socket
import struct
import time

from common import MainStream, ProcMonitor, Report, Server, arg_parser, http_raw, log, read_handshake, run_main, ws_frame, ws_handshake_bytes


def json_error(r) -> tuple[bool, str]:
    ct = r.headers.get("content-type", "")
    try:
        b = json.loads(r.body)
        ok = isinstance(b, dict) and isinstance(b.get("error"), dict) and "message" in b["error"]
    except ValueError:
        ok = False
    return ok and ct.startswith("application/json"), f"{r.status} Content-Type {ct!r} body {r.body[:120]!r}"


def big_ws_message(port: int, size: int, timeout: float = 20.0) -> dict:
    """Send one text frame of `size` bytes on /api/ws (after hello), reading while sending; what came back."""
    out = {"close_code": None, "close_reason": None, "reset": False, "eof": False, "handshake": None}
    s = socket.create_connection(("127.0.0.1", port), timeout=5)
    s.sendall(ws_handshake_bytes(port, origin=f"http://127.0.0.1:{port}"))
    out["handshake"], rest = read_handshake(s)
    if out["handshake"] != 101:
        s.close()
        return out
    payload = b'{"type":"hello","v":1,"client":"' + b"x" * (size - 40) + b'"}'
    data = memoryview(ws_frame(json.dumps({"type": "hello", "v": 1}).encode()) + ws_frame(payload))
    s.setblocking(False)
    inbuf, sent, t0 = bytearray(rest), 0, time.monotonic()

    def parse():
        i = 0
        while len(inbuf) - i >= 2:
            op, n = inbuf[i] & 0x0F, inbuf[i + 1] & 0x7F
            j = i + 2
            if n == 126:
                if len(inbuf) < j + 2:
                    return
                n, j = struct.unpack(">H", inbuf[j:j + 2])[0], j + 2
            elif n == 127:
                if len(inbuf) < j + 8:
                    return
                n, j = struct.unpack(">Q", inbuf[j:j + 8])[0], j + 8
            if len(inbuf) < j + n:
                return
            if op == 8:
                p = bytes(inbuf[j:j + n])
                out["close_code"] = struct.unpack(">H", p[:2])[0] if len(p) >= 2 else 1005
                out["close_reason"] = p[2:].decode(errors="replace")
            i = j + n
        del inbuf[:i]

    try:
        while time.monotonic() - t0 < timeout and out["close_code"] is None:
            r, w, _ = select.select([s], [s] if sent < len(data) else [], [], 1.0)
            if r:
                try:
                    d = s.recv(1 << 16)
                except (ConnectionResetError, BrokenPipeError):
                    out["reset"] = True
                    break
                if not d:
                    out["eof"] = True
                    break
                inbuf += d
                parse()
            if w:
                try:
                    sent += s.send(data[sent:sent + (1 << 16)])
                except (ConnectionResetError, BrokenPipeError):
                    out["send_error"] = True
                    sent = len(data)
    finally:
        s.close()
    out["sent"] = sent
    return out


def main():
    ap = arg_parser(__doc__)
    ap.add_argument("--ws-mb", type=float, default=2.5, help="size of the big WebSocket message in MiB (default 2.5; the limit is 2)")
    a = ap.parse_args()
    rep = Report("minor")
    srv = Server(a.bin, a.web).start()
    mon = ProcMonitor(srv)
    stream = MainStream(srv).start()
    t0 = time.monotonic()

    r = http_raw(srv.port, "PATCH", "/api/params", {"Content-Type": "application/json"}, b'{"overide": {}}')
    rep.check("misspelt_field_422", r.status == 422 and b"overide" in r.body, f"{r.status} {r.body[:160]!r}")
    typo = r.status

    r1 = http_raw(srv.port, "GET", "/api/fpga/ws")
    ok1, d1 = json_error(r1)
    rep.check("fpga_ws_no_scene_json[plain GET]", ok1, d1)
    ws_h = {"Upgrade": "websocket", "Connection": "Upgrade", "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==", "Sec-WebSocket-Version": "13"}
    r2 = http_raw(srv.port, "GET", "/api/fpga/ws", ws_h)
    ok2, d2 = json_error(r2)
    rep.check("fpga_ws_no_scene_json[upgrade]", ok2, d2)

    big = big_ws_message(srv.port, int(a.ws_mb * (1 << 20)))
    log(f"# big message: {big}")
    code = big["close_code"] or 1006
    rep.check("big_ws_message_1009", big["close_code"] == 1009 and bool(big["close_reason"]),
              f"close code {code}" + (f" reason {big['close_reason']!r}" if big["close_code"] else " (no close frame: " + ("reset" if big["reset"] else "closed") + ")"))
    stream.hold(t0, 3)
    st = stream.stats(since=t0, until=time.monotonic())
    stream.stop()
    survived = srv.alive() and srv.health()[0]
    mon.stop()
    peak = mon.peak_mb()
    srv.stop()
    rep.set(typo_status=typo, fpga_plain=r1.status, fpga_upgrade=r2.status, ws_close_code=code, ws_close_reason=big["close_reason"])
    return rep.finish(survived, f"typo {typo}; fpga/ws {r1.status}/{r2.status} {'json' if ok1 and ok2 else 'not json'}; big message: close {code}",
                      peak_rss_mb=peak, stream=st)


if __name__ == "__main__":
    run_main(main)
