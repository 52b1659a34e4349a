#!/usr/bin/env python3
"""Runs every attack script of scripts/robustness/ against one binary, one after another, and
prints a markdown table (for docs/robustness.md) followed by the RESULT lines.

    python3 scripts/robustness/run_all.py [--bin target/release/raybeat] [--only slowloris,minor] [--out table.md]

Exit 0 only if every script exits 0 (server survived, target met). Each script takes <= 60 s
(long_flac makes its 10 h FLAC once, about a minute, cached under /tmp/raybeat-robustness).
Timings (fps, gaps, CPU) are only comparable on an otherwise idle machine: how busy the machine
was in the second before each script is printed under the table.
"""
import argparse
import datetime
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from common import ROOT, default_bin, parse_result  # noqa: E402

SCRIPTS = [
    ("long_flac", "10 h FLAC upload (and a 1 h one)"),
    ("stored_script", "WAV with a script, served as HTML"),
    ("concurrent_uploads", "20 concurrent uploads, one name"),
    ("origins", "cross-origin, DNS rebinding, LAN without token"),
    ("big_strings", "10 MB strings in PATCH /api/params"),
    ("slowloris", "500 / 1100 slow connections"),
    ("idle_sockets", "1000 idle sockets; 20 uploads under the stream"),
    ("minor", "misspelt field, fpga/ws error, 2.5 MB message"),
    ("fpga_clients", "10 FPGA view clients at once"),
]


def busy_percent(seconds: float = 1.0) -> float:
    """How busy the machine is (all cores, % of their total) over `seconds`, from /proc/stat."""
    def read():
        f = [int(x) for x in open("/proc/stat").readline().split()[1:]]
        idle = f[3] + f[4]
        return sum(f), idle
    t1, i1 = read()
    time.sleep(seconds)
    t2, i2 = read()
    return 100.0 * (1 - (i2 - i1) / max(1, t2 - t1))


def cell(v):
    return "–" if v in (None, "", "-") else str(v).replace("|", "\\|")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=default_bin())
    ap.add_argument("--web", default=str(ROOT / "web/dist"))
    ap.add_argument("--only", default="", help="comma-separated script names")
    ap.add_argument("--timeout", type=float, default=240, help="per script (default 240 s)")
    ap.add_argument("--out", help="also write the table and RESULT lines here")
    a = ap.parse_args()
    only = {x.strip() for x in a.only.split(",") if x.strip()}
    rows, results, loads, codes = [], [], [], []
    for name, what in SCRIPTS:
        if only and name not in only:
            continue
        busy = busy_percent()
        loads.append(f"{name} {busy:.0f} %")
        print(f"== {name} (machine {busy:.0f} % busy before it)", file=sys.stderr, flush=True)
        t = time.monotonic()
        try:
            p = subprocess.run([sys.executable, str(HERE / f"{name}.py"), "--bin", a.bin, "--web", a.web],
                               capture_output=True, text=True, timeout=a.timeout)
            out, err, code = p.stdout, p.stderr, p.returncode
        except subprocess.TimeoutExpired as e:
            out = (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            err, code = f"timed out after {a.timeout:.0f} s", 124
        sys.stderr.write(out + err)
        line = next((ln for ln in out.splitlines()[::-1] if ln.startswith("RESULT ")), None)
        r = parse_result(line) if line else {"survived": "-", "target_met": "no", "outcome": f"no RESULT line (exit {code})"}
        results.append(line or f"RESULT name={name} survived=- target_met=no outcome='no RESULT line (exit {code})'")
        codes.append(code)
        fps = "–" if r.get("fps_min") in (None, "-") else f"{r.get('fps_min')} / {r.get('fps_median')}"
        met = "yes" if code == 0 else "**no**"
        outcome = r.get("outcome", "")
        if r.get("survived") == "no":
            outcome = "server down: " + outcome
        rows.append(f"| {name}: {what} | {cell(r.get('peak_rss_mb'))} | {fps} | {cell(r.get('max_gap_ms'))} | {cell(outcome)} | {met} |")
        print(f"== {name}: exit {code} in {time.monotonic() - t:.0f} s", file=sys.stderr, flush=True)
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = "?"
    doc = [f"Binary `{a.bin}` (checkout {commit}), {datetime.date.today().isoformat()}, {os.cpu_count()} cores.", "",
           "| attack | peak RSS MB | main stream fps min / median | max gap ms | outcome | target met? |",
           "|---|---:|---:|---:|---|---|", *rows, "",
           "CPU busy (all cores) in the second before each script: " + ", ".join(loads) + ".", "", "```", *results, "```"]
    text = "\n".join(doc)
    print(text)
    if a.out:
        Path(a.out).write_text(text + "\n")
    sys.exit(0 if codes and all(c == 0 for c in codes) else 1)


if __name__ == "__main__":
    main()
