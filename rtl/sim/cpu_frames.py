#!/usr/bin/env python3
"""CPU seconds per frame of one or more Verilator harnesses, measured side by side.

usage: cpu_frames.py REGS HARNESS [HARNESS ...] [--runs N]

REGS holds harness register writes ("w ADDR DATA" lines; '#' lines are skipped). Each run
starts a harness, writes REGS, "go" and "quit", and takes the CPU time (user + system) the
process used from getrusage, so a busy machine's waiting does not count. The harnesses take
turns (run 1 of each, then run 2 of each, ...) so that a change in the machine's load hits
all of them alike; the table gives the median of N runs and the spread.
"""
import argparse
import resource
import statistics
import subprocess
import sys


def one_frame(harness, regs):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run([harness], input=(regs + "go\nquit\n").encode(), stdout=subprocess.PIPE, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    head = p.stdout.split(b"\n", 1)[0].decode(errors="replace")
    if p.returncode != 0 or not head.startswith("frame "):
        sys.exit(f"{harness}: no frame (exit {p.returncode}): {head[:200]}")
    return cpu, int(head.split()[3])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("regs")
    ap.add_argument("harness", nargs="+")
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    if a.runs < 1:
        sys.exit("--runs must be at least 1")
    with open(a.regs) as f:
        regs = "".join(l for l in f if l.strip() and not l.startswith("#"))
    cpu = {h: [] for h in a.harness}
    cycles = {}
    for _ in range(a.runs):
        for h in a.harness:
            t, c = one_frame(h, regs)
            cpu[h].append(t)
            cycles[h] = c
    print(f"| harness | cycles/frame | CPU s/frame (median of {a.runs}) | min..max | fps (CPU) | Mcycles/s (CPU) |")
    print("|---|---|---|---|---|---|")
    for h in a.harness:
        m = statistics.median(cpu[h])
        print(f"| {h} | {cycles[h]} | {m:.2f} | {min(cpu[h]):.2f}..{max(cpu[h]):.2f} | {1 / m:.2f} | {cycles[h] / m / 1e6:.3f} |")


if __name__ == "__main__":
    main()
