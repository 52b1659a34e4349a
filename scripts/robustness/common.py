"""Shared pieces of the attack scripts in scripts/robustness/ (long_flac.py ... minor.py, run_all.py).

* `Server`: `raybeat serve` on a free loopback port with a fresh `--data` folder, waited for
  on GET /api/health, killed at the end (also on an error, Ctrl-C or SIGTERM: see `_kill_all`).
* `ProcMonitor`: samples the server's VmRSS/VmHWM (/proc/PID/status) and CPU time
  (utime+stime of /proc/PID/stat) in a background thread; can kill the server above an RSS cap.
* `MainStream`: one WebSocket client on /api/ws that says hello, plays the demo song and stamps
  every `frame` message: frames per second and the largest gap between frames while an attack runs.
* `http_raw`: one HTTP/1.1 request on a raw socket that keeps reading while it sends, so an early
  answer (413 before the body is read) is seen instead of a reset, and any Host header can be sent.
* `Report`: CHECK lines and the one `RESULT name=... key=value ...` line; exit 0 only if the
  server survived and every check passed.

Needs Python 3.11, requests and websockets==15.0.1.
"""
from __future__ import annotations

import argparse
import atexit
import base64
import io
import json
import math
import os
import resource
import select
import shlex
import shutil
import signal
import socket
import statistics
import struct
import subprocess
import sys
import tempfile
import threading
import time
import wave
from pathlib import Path

import requests

ROOT = Path(__file__).resolve().parents[2]
CACHE = Path(tempfile.gettempdir()) / "raybeat-robustness"
CLK_TCK = os.sysconf("SC_CLK_TCK")


def default_bin() -> str:
    rel = ROOT / "target/release/raybeat"
    return str(rel if rel.exists() else ROOT / "target/debug/raybeat")


def arg_parser(doc: str | None) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=(doc or "").strip().splitlines()[0] if doc else None,
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=doc)
    p.add_argument("--bin", default=default_bin(), help="the raybeat binary (default: target/release/raybeat if built, else target/debug/raybeat)")
    p.add_argument("--web", default=str(ROOT / "web/dist"), help="--web folder given to the server")
    return p


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def free_port(host: str = "127.0.0.1") -> int:
    s = socket.socket()
    s.bind((host, 0))
    port = s.getsockname()[1]
    s.close()
    return port


def raise_nofile(n: int = 4096) -> int:
    """Raise this process's soft RLIMIT_NOFILE to at least n (bounded by the hard limit)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = n if hard == resource.RLIM_INFINITY else min(n, hard)
    if soft != resource.RLIM_INFINITY and soft < want:
        resource.setrlimit(resource.RLIMIT_NOFILE, (want, hard))
    return resource.getrlimit(resource.RLIMIT_NOFILE)[0]


# --------------------------------------------------------------------------- the server

_SERVERS: list["Server"] = []
_STREAMS: list["MainStream"] = []


def _kill_all():
    for m in list(_STREAMS):
        try:
            m.stop()
        except Exception:
            pass
    for s in list(_SERVERS):
        try:
            s.stop(grace=0.5)
        except Exception:
            pass
        s.remove_data()


atexit.register(_kill_all)


def _on_signal(signum, frame):
    _kill_all()
    sys.exit(128 + signum)


for _sig in (signal.SIGTERM, signal.SIGHUP):
    signal.signal(_sig, _on_signal)


class ServerDied(Exception):
    pass


class Server:
    """`BIN serve --addr HOST:PORT --data DIR --web WEB` with stdout/stderr kept in files.

    nofile: soft RLIMIT_NOFILE given to the server (None: inherit this process's).
    """

    def __init__(self, bin: str, web: str | None = None, data: str | None = None, host: str = "127.0.0.1",
                 port: int | None = None, nofile: int | None = None, extra: tuple = (), name: str = "server"):
        self.bin, self.web, self.host, self.nofile, self.extra, self.name = bin, web or str(ROOT / "web/dist"), host, nofile, tuple(extra), name
        self.own_data = data is None
        self.data = data or tempfile.mkdtemp(prefix="raybeat-attack-")
        self.port = port
        self.proc: subprocess.Popen | None = None
        self.logdir = tempfile.mkdtemp(prefix="raybeat-attack-log-")
        self.starts = 0
        _SERVERS.append(self)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def ws_url(self) -> str:
        return f"ws://127.0.0.1:{self.port}/api/ws"

    @property
    def origin(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def pid(self) -> int:
        return self.proc.pid

    def _preexec(self):
        if self.nofile is not None:
            soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
            resource.setrlimit(resource.RLIMIT_NOFILE, (self.nofile, hard))

    def start(self, new_port: bool = False, timeout: float = 60.0) -> "Server":
        if self.port is None or new_port:
            self.port = free_port("127.0.0.1")
        self.starts += 1
        self.out_path = os.path.join(self.logdir, f"stdout{self.starts}.txt")
        self.err_path = os.path.join(self.logdir, f"stderr{self.starts}.txt")
        cmd = [self.bin, "serve", "--addr", f"{self.host}:{self.port}", "--data", self.data, "--web", self.web, *self.extra]
        with open(self.out_path, "wb") as out, open(self.err_path, "wb") as err:
            self.proc = subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                         preexec_fn=self._preexec, start_new_session=True)
        deadline = time.monotonic() + timeout
        while True:
            if self.proc.poll() is not None:
                raise ServerDied(f"{self.name} exited with {self.proc.returncode} at start-up: {self.stderr()[-2000:]}")
            try:
                requests.get(self.url + "/api/health", timeout=1)
                return self  # any HTTP answer means it listens (a token-protected one may say 401)
            except requests.RequestException:
                if time.monotonic() > deadline:
                    raise ServerDied(f"{self.name} did not answer /api/health within {timeout:.0f} s")
                time.sleep(0.1)

    def stdout(self) -> str:
        try:
            return Path(self.out_path).read_text(errors="replace")
        except OSError:
            return ""

    def stderr(self) -> str:
        try:
            return Path(self.err_path).read_text(errors="replace")
        except OSError:
            return ""

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def health(self, timeout: float = 2.0) -> tuple[bool, float | None]:
        """(answered 200, seconds) for GET /api/health."""
        t = time.monotonic()
        try:
            r = requests.get(self.url + "/api/health", timeout=timeout)
            return r.status_code == 200, time.monotonic() - t
        except requests.RequestException:
            return False, None

    def kill(self):
        if self.alive():
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait()

    def stop(self, grace: float = 3.0):
        if not self.alive():
            return
        try:
            os.killpg(self.proc.pid, signal.SIGINT)  # the server's graceful shutdown is on Ctrl-C
            self.proc.wait(timeout=grace)
        except (subprocess.TimeoutExpired, ProcessLookupError):
            pass
        self.kill()

    def restart(self, new_port: bool = True) -> "Server":
        self.stop()
        return self.start(new_port=new_port)

    def remove_data(self):
        if self.own_data:
            shutil.rmtree(self.data, ignore_errors=True)
        shutil.rmtree(self.logdir, ignore_errors=True)

    def __enter__(self):
        return self.start() if self.proc is None else self

    def __exit__(self, *exc):
        self.stop()


# --------------------------------------------------------------------------- /proc sampling

def read_proc(pid: int) -> tuple[int, int, float] | None:
    """(VmRSS kB, VmHWM kB, utime+stime seconds) or None when the process is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            st = f.read()
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    rss = hwm = 0
    for line in st.splitlines():
        if line.startswith("VmRSS:"):
            rss = int(line.split()[1])
        elif line.startswith("VmHWM:"):
            hwm = int(line.split()[1])
    if rss == 0 and hwm == 0:
        return None  # a zombie has no memory lines
    fields = stat[stat.rindex(")") + 2:].split()
    cpu = (int(fields[11]) + int(fields[12])) / CLK_TCK  # utime, stime (fields 14 and 15 of stat)
    return rss, hwm, cpu


def fd_count(pid: int) -> int | None:
    try:
        return len(os.listdir(f"/proc/{pid}/fd"))
    except OSError:
        return None


class ProcMonitor:
    """Samples a process every `interval` s. `rss_limit_mb`: kill it (and set limit_hit) above that."""

    def __init__(self, server: Server, interval: float = 0.05, rss_limit_mb: float | None = None):
        self.server, self.pid, self.interval, self.rss_limit_kb = server, server.pid, interval, (rss_limit_mb * 1024 if rss_limit_mb else None)
        self.samples: list[tuple[float, int, int, float]] = []  # (monotonic t, rss kB, hwm kB, cpu s)
        self.limit_hit = False
        self.limit_hit_at: float | None = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self.t0 = time.monotonic()
        self.sample()
        self._th = threading.Thread(target=self._run, daemon=True)
        self._th.start()

    def sample(self):
        p = read_proc(self.pid)
        if p is None:
            return None
        t = time.monotonic()
        with self._lock:
            self.samples.append((t, *p))
        if self.rss_limit_kb and p[0] > self.rss_limit_kb and not self.limit_hit:
            self.limit_hit, self.limit_hit_at = True, t
            log(f"# RSS {p[0] / 1024:.0f} MB passed the cap of {self.rss_limit_kb / 1024:.0f} MB: killing the server")
            self.server.kill()
        return p

    def _run(self):
        while not self._stop.wait(self.interval):
            if self.sample() is None and not self.server.alive():
                break

    def stop(self):
        self._stop.set()
        self._th.join(timeout=2)

    def now(self) -> tuple[int, int, float] | None:
        return read_proc(self.pid)

    def cpu_s(self) -> float | None:
        p = read_proc(self.pid)
        return p[2] if p else None

    def rss_mb(self) -> float | None:
        p = read_proc(self.pid)
        return p[0] / 1024 if p else None

    def peak_mb(self, since: float | None = None, until: float | None = None) -> float:
        """Largest RSS sampled in [since, until] (monotonic times); with no window, also VmHWM."""
        with self._lock:
            s = list(self.samples)
        if since is None and until is None:
            return max((max(r, h) for _, r, h, _ in s), default=0) / 1024
        return max((r for t, r, _, _ in s if (since is None or t >= since) and (until is None or t <= until)), default=0) / 1024

    def reset_hwm(self) -> bool:
        """Reset VmHWM to the current RSS (writing 5 to /proc/PID/clear_refs)."""
        try:
            with open(f"/proc/{self.pid}/clear_refs", "w") as f:
                f.write("5")
            return True
        except OSError:
            return False

    def cpu_percent(self, seconds: float) -> float | None:
        """CPU the process used over the next `seconds`, as % of one core."""
        a, ta = self.cpu_s(), time.monotonic()
        time.sleep(seconds)
        b, tb = self.cpu_s(), time.monotonic()
        if a is None or b is None:
            return None
        return 100.0 * (b - a) / (tb - ta)


# --------------------------------------------------------------------------- the main stream

class MainStream:
    """A page-like client: hello, play the demo song, and stamp each `frame` message.

    The client runs in its own Python process (`common.py --main-stream`), so the attack's
    threads in this one (uploads, sockets) cannot delay its receive loop through the GIL; it
    stamps frames with CLOCK_MONOTONIC (time.monotonic(), shared by all processes) and sends
    the stamps here through a pipe.
    """

    def __init__(self, server: Server, song: str = "demo", origin: str | None = "same"):
        self.server, self.song = server, song
        self.origin = server.origin if origin == "same" else origin
        self.times: list[float] = []
        self.error: str | None = None
        self.closed_at: float | None = None
        self._first = threading.Event()
        self.proc: subprocess.Popen | None = None
        self._th = threading.Thread(target=self._read, daemon=True)

    def start(self, wait_first: float = 10.0) -> "MainStream":
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--main-stream", self.server.ws_url,
                                      self.origin or "", self.song], stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
        _STREAMS.append(self)
        self._th.start()
        self._first.wait(wait_first)
        return self

    def _read(self):
        for line in self.proc.stdout:
            if line.startswith("ERR "):
                self.error = line[4:].strip()
                continue
            try:
                self.times.append(float(line))
            except ValueError:
                continue
            self._first.set()
        self.closed_at = time.monotonic()
        self._first.set()

    def hold(self, t0: float, seconds: float):
        """Keep measuring until t0 + seconds (short attacks get a window of a few seconds)."""
        time.sleep(max(0.0, t0 + seconds - time.monotonic()))

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=3)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._th.join(timeout=3)

    def stats(self, since: float | None = None, until: float | None = None) -> dict:
        """fps per whole second of the window (min, median), the largest gap (ms; a stream that
        died counts the time until the window's end), the number of frames."""
        until = until if until is not None else time.monotonic()
        since = since if since is not None else (self.times[0] if self.times else until)
        ts = [t for t in self.times if since <= t <= until]
        n_sec = int(until - since)
        counts = [0] * n_sec
        for t in ts:
            k = int(t - since)
            if k < n_sec:
                counts[k] += 1
        gaps = [b - a for a, b in zip(ts, ts[1:])]
        if ts:
            gaps.append(ts[0] - since)  # a stall at the start of the attack counts too
        end_gap = until - (ts[-1] if ts else since)
        gaps.append(end_gap)
        if not counts and until > since:  # a window under 1 s: its mean rate
            counts = [round(len(ts) / (until - since))]
        return {
            "fps_min": min(counts) if counts else None,
            "fps_median": float(statistics.median(counts)) if counts else None,
            "max_gap_ms": round(1000 * max(gaps)) if gaps else None,
            "frames": len(ts),
            "stream_error": self.error,
        }


# --------------------------------------------------------------------------- HTTP helpers

class RawResponse:
    def __init__(self):
        self.status: int | None = None
        self.reason = ""
        self.headers: dict[str, str] = {}
        self.body = b""
        self.error: str | None = None
        self.write_error: str | None = None
        self.elapsed = 0.0

    def json(self):
        return json.loads(self.body)

    def __repr__(self):
        return f"<RawResponse {self.status} {len(self.body)} B err={self.error} write_err={self.write_error} {self.elapsed:.2f}s>"


def _parse_response(buf: bytes, eof: bool, resp: RawResponse) -> bool:
    """Fill resp from buf; True once a whole response is there."""
    end = buf.find(b"\r\n\r\n")
    if end < 0:
        return False
    head = buf[:end].decode("latin-1").split("\r\n")
    parts = head[0].split(" ", 2)
    try:
        resp.status = int(parts[1])
    except (IndexError, ValueError):
        resp.status = None
    resp.reason = parts[2] if len(parts) > 2 else ""
    resp.headers = {}
    for line in head[1:]:
        if ":" in line:
            k, v = line.split(":", 1)
            k = k.strip().lower()
            resp.headers[k] = (resp.headers[k] + ", " if k in resp.headers else "") + v.strip()
    rest = buf[end + 4:]
    if resp.status in (101, 204, 304) or (resp.status is not None and 100 <= resp.status < 200):
        resp.body = b""
        return True
    if "content-length" in resp.headers:
        n = int(resp.headers["content-length"])
        resp.body = rest[:n]
        return len(rest) >= n
    if "chunked" in resp.headers.get("transfer-encoding", "").lower():
        body, i = bytearray(), 0
        while True:
            j = rest.find(b"\r\n", i)
            if j < 0:
                break
            size = int(rest[i:j].split(b";")[0] or b"0", 16)
            if size == 0:
                resp.body = bytes(body)
                return True
            if len(rest) < j + 2 + size + 2:
                break
            body += rest[j + 2:j + 2 + size]
            i = j + 2 + size + 2
        resp.body = bytes(body)
        return eof
    resp.body = rest
    return eof


def http_raw(port: int, method: str, path: str, headers: dict | None = None, body: bytes = b"", timeout: float = 30.0,
             host_header: str | None = None, chunk: int = 1 << 16, read_after_101: bool = False) -> RawResponse:
    """One request on a fresh connection to 127.0.0.1:port ("Connection: close")."""
    resp = RawResponse()
    t0 = time.monotonic()
    hdrs = {"Host": host_header or f"127.0.0.1:{port}", "Connection": "close", "User-Agent": "raybeat-robustness"}
    if body or method in ("POST", "PUT", "PATCH"):
        hdrs["Content-Length"] = str(len(body))
    hdrs.update(headers or {})
    req = f"{method} {path} HTTP/1.1\r\n".encode() + b"".join(f"{k}: {v}\r\n".encode() for k, v in hdrs.items()) + b"\r\n"
    out = memoryview(req + body)
    try:
        s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    except OSError as e:
        resp.error, resp.elapsed = f"connect: {e}", time.monotonic() - t0
        return resp
    s.setblocking(False)
    sent, buf, eof = 0, bytearray(), False
    deadline = t0 + timeout
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                resp.error = "timeout"
                break
            want_w = sent < len(out) and resp.write_error is None
            r, w, _ = select.select([s], [s] if want_w else [], [], min(left, 1.0))
            if r:
                try:
                    data = s.recv(1 << 16)
                except (ConnectionResetError, BrokenPipeError) as e:
                    resp.error = f"read: {e.__class__.__name__}"
                    eof = True
                    data = b""
                if not data:
                    eof = True
                buf += data
                if _parse_response(bytes(buf), eof, resp) or eof:
                    break
            if w:
                try:
                    sent += s.send(out[sent:sent + chunk])
                except (BrokenPipeError, ConnectionResetError) as e:
                    resp.write_error = e.__class__.__name__
    finally:
        s.close()
    if buf and resp.status is None:
        _parse_response(bytes(buf), True, resp)
    resp.elapsed = time.monotonic() - t0
    return resp


def multipart(field: str, filename: str, data: bytes, content_type: str = "application/octet-stream") -> tuple[bytes, str]:
    """(body, Content-Type header) of a multipart/form-data body with one file field."""
    boundary = "----raybeatrobustness" + os.urandom(8).hex()
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"{field}\"; filename=\"{filename}\"\r\n"
            f"Content-Type: {content_type}\r\n\r\n").encode() + data + f"\r\n--{boundary}--\r\n".encode()
    return body, f"multipart/form-data; boundary={boundary}"


def upload(server: Server, filename: str, data: bytes, timeout: float = 60.0, headers: dict | None = None) -> requests.Response:
    return requests.post(server.url + "/api/songs", files={"file": (filename, data, "application/octet-stream")},
                         timeout=timeout, headers=headers or {})


def body_json(r) -> dict | None:
    try:
        return r.json()
    except Exception:  # noqa: BLE001
        return None


# --------------------------------------------------------------------------- audio

def sine_wav(seconds: float, sr: int = 44100, channels: int = 1, freq: float = 440.0) -> bytes:
    """A 16-bit WAV of a sine (one second of it, repeated), written with the wave module."""
    n = int(seconds * sr)
    sec = b"".join(struct.pack("<h", int(12000 * math.sin(2 * math.pi * freq * i / sr))) * channels for i in range(sr))
    frame = 2 * channels
    reps = n // sr + 1
    pcm = (sec * reps)[:n * frame]
    f = io.BytesIO()
    with wave.open(f, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(sr)
        w.writeframes(pcm)
    return f.getvalue()


def with_chunk(wav: bytes, chunk_id: bytes, payload: bytes) -> bytes:
    """Insert a RIFF chunk right after `fmt ` (before `data`) and fix the RIFF size."""
    assert wav[:4] == b"RIFF" and wav[8:12] == b"WAVE" and wav[12:16] == b"fmt "
    fmt_end = 20 + struct.unpack("<I", wav[16:20])[0]
    ch = chunk_id + struct.pack("<I", len(payload)) + payload + (b"\0" if len(payload) % 2 else b"")
    out = wav[:fmt_end] + ch + wav[fmt_end:]
    return out[:4] + struct.pack("<I", len(out) - 8) + out[8:]


def silent_flac(hours: float) -> Path:
    """A silent stereo 44.1 kHz FLAC of `hours`, made once with ffmpeg and kept under CACHE."""
    CACHE.mkdir(parents=True, exist_ok=True)
    secs = int(round(hours * 3600))
    p = CACHE / f"silence-{secs}s.flac"
    if not p.exists() or p.stat().st_size == 0:
        log(f"# making {p} with ffmpeg (once; a 10 h file takes about a minute)")
        tmp = p.with_suffix(".tmp.flac")
        subprocess.run(["nice", "-n", "10", "ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "lavfi",
                        "-i", "anullsrc=r=44100:cl=stereo", "-t", str(secs), "-c:a", "flac", str(tmp)], check=True)
        tmp.rename(p)
    return p


# --------------------------------------------------------------------------- WebSocket on a raw socket

def ws_handshake_bytes(port: int, path: str = "/api/ws", origin: str | None = None, host: str | None = None) -> bytes:
    key = base64.b64encode(os.urandom(16)).decode()
    lines = [f"GET {path} HTTP/1.1", f"Host: {host or f'127.0.0.1:{port}'}", "Upgrade: websocket", "Connection: Upgrade",
             f"Sec-WebSocket-Key: {key}", "Sec-WebSocket-Version: 13"]
    if origin:
        lines.append(f"Origin: {origin}")
    return ("\r\n".join(lines) + "\r\n\r\n").encode()


def ws_frame(payload: bytes, opcode: int = 1) -> bytes:
    """A masked client frame (FIN set)."""
    mask = os.urandom(4)
    n = len(payload)
    head = bytes([0x80 | opcode])
    if n < 126:
        head += bytes([0x80 | n])
    elif n < 1 << 16:
        head += bytes([0x80 | 126]) + struct.pack(">H", n)
    else:
        head += bytes([0x80 | 127]) + struct.pack(">Q", n)
    masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload)) if n < 4096 else _mask_fast(payload, mask)
    return head + mask + masked


def _mask_fast(payload: bytes, mask: bytes) -> bytes:
    m = int.from_bytes(mask * (len(payload) // 4 + 1), "little")
    return (int.from_bytes(payload, "little") ^ (m & ((1 << (8 * len(payload))) - 1))).to_bytes(len(payload), "little")


def raw_ws_open(port: int, origin: str | None = None, timeout: float = 10.0, path: str = "/api/ws") -> tuple[socket.socket | None, int | None]:
    """A WebSocket handshake on a raw socket; (socket, status). The socket is then left alone."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    s.sendall(ws_handshake_bytes(port, path, origin))
    status, _ = read_handshake(s)
    return s, status


def read_handshake(s: socket.socket) -> tuple[int | None, bytes]:
    """Reads an HTTP answer's head from `s`: (status, the bytes that came after the head)."""
    buf = b""
    while b"\r\n\r\n" not in buf:
        d = s.recv(4096)
        if not d:
            break
        buf += d
    head, _, rest = buf.partition(b"\r\n\r\n")
    try:
        status = int(head.split(b" ", 2)[1])
    except (IndexError, ValueError):
        status = None
    return status, rest


# --------------------------------------------------------------------------- the report

def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        v = f"{v:.1f}" if abs(v) >= 10 else f"{v:.3g}"
    v = str(v)
    return v if v and all(c not in v for c in " \t\n'\"\\=") else shlex.quote(v.replace("\n", " "))


class Report:
    def __init__(self, name: str):
        self.name = name
        self.checks: list[tuple[str, bool, str]] = []
        self.values: dict = {}
        self.t0 = time.monotonic()

    def check(self, label: str, ok: bool, detail: str = "") -> bool:
        self.checks.append((label, bool(ok), detail))
        print(f"CHECK {'PASS' if ok else 'FAIL'} {label}{': ' + detail if detail else ''}", flush=True)
        return bool(ok)

    def set(self, **kv):
        self.values.update(kv)

    def finish(self, survived: bool, outcome: str, peak_rss_mb: float | None = None, stream: dict | None = None) -> int:
        stream = stream or {}
        met = bool(self.checks) and all(ok for _, ok, _ in self.checks)
        failed = [label for label, ok, _ in self.checks if not ok]
        kv = {"name": self.name, "survived": survived, "target_met": met, "peak_rss_mb": peak_rss_mb,
              "fps_min": stream.get("fps_min"), "fps_median": stream.get("fps_median"), "max_gap_ms": stream.get("max_gap_ms"),
              "outcome": outcome, "failed": ",".join(failed) or None, **self.values,
              "seconds": time.monotonic() - self.t0}
        print("RESULT " + " ".join(f"{k}={_fmt(v)}" for k, v in kv.items()), flush=True)
        return 0 if survived and met else 1


def parse_result(line: str) -> dict:
    """The key=value pairs of a RESULT line (run_all.py)."""
    out = {}
    for tok in shlex.split(line[len("RESULT "):] if line.startswith("RESULT ") else line):
        k, _, v = tok.partition("=")
        out[k] = v
    return out


def _main_stream_child(url: str, origin: str, song: str):
    """The MainStream client process: prints one CLOCK_MONOTONIC stamp per frame, 'ERR ...' on failure."""
    from websockets.sync.client import connect
    parent = os.getppid()
    signal.signal(signal.SIGTERM, lambda *_: os._exit(0))
    try:
        kw = dict(open_timeout=10, max_size=None, compression=None, ping_interval=None, close_timeout=1)
        if origin:
            kw["origin"] = origin
        with connect(url, **kw) as ws:
            ws.send(json.dumps({"type": "hello", "v": 1, "client": "robustness-main-stream"}))
            ws.send(json.dumps({"type": "play", "song": song, "position": 0}))
            while True:
                try:
                    m = ws.recv(timeout=0.5)
                except TimeoutError:
                    if os.getppid() != parent:
                        return
                    continue
                t = time.monotonic()
                if not isinstance(m, str):
                    continue
                # serde writes the tag first; anything else is parsed to be sure
                if m.startswith('{"type":"frame"') or (not m.startswith('{"type":') and json.loads(m).get("type") == "frame"):
                    sys.stdout.write(f"{t:.6f}\n")
                    sys.stdout.flush()
    except Exception as e:  # noqa: BLE001 (a refused or broken connection is a result)
        msg = f"{type(e).__name__}: {e}".replace("\n", " ")
        sys.stdout.write(f"ERR {msg}\n")
        sys.stdout.flush()


def run_main(fn):
    """Run fn() -> exit code; any exception is a failed run with a RESULT line, servers killed."""
    name = Path(sys.argv[0]).stem
    try:
        code = fn()
    except KeyboardInterrupt:
        code = 130
    except Exception as e:  # noqa: BLE001
        import traceback
        traceback.print_exc()
        Report(name).finish(False, f"script error: {type(e).__name__}: {e}")
        code = 1
    finally:
        _kill_all()
    sys.exit(code)


if __name__ == "__main__" and len(sys.argv) == 5 and sys.argv[1] == "--main-stream":
    _main_stream_child(*sys.argv[2:5])


def all_songs(server_url):
    """Every song of GET /api/songs (a page object since the library store; 500 a page)."""
    songs, offset = [], 0
    while True:
        page = requests.get(f"{server_url}/api/songs", params={"offset": offset, "limit": 500}, timeout=10).json()
        songs.extend(page["songs"])
        offset += len(page["songs"])
        if not page["songs"] or offset >= page["total"]:
            return songs
