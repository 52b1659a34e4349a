#!/usr/bin/env python3
"""Side-by-side speed of two raybeat builds: runs `BIN bench analysis --runs 5` for each build
in turn, ROUNDS times, and prints (or writes into docs/analysis.md between the speed markers)
one markdown row per run: the analysis median, x real time, aubio's times in the same run and
the ratios. The machine is shared, so rounds alternate the builds a few seconds apart, and each
row gives the CPU steal during its run (the share of this VM's CPU time the hypervisor gave to
other guests: 15-20% of it slowed the same binary by 20-35% on 2026-12-14).

    cargo build --release && python3 scripts/analysis/speed_table.py \\
        --before /path/to/previous/raybeat --after target/release/raybeat --write docs/analysis.md
"""
import argparse, datetime, pathlib, re, statistics, subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cpu_ticks():
    """(steal, all) jiffies of the whole machine from /proc/stat: time the hypervisor gave
    this VM's CPUs to other guests shows as steal, and it slows every run it falls in."""
    f = [int(x) for x in open("/proc/stat").readline().split()[1:]]
    return f[7] if len(f) > 7 else 0, sum(f[:8])


def bench(binary, runs):
    out = subprocess.run([binary, "bench", "analysis", "--runs", str(runs)], check=True,
                         capture_output=True, text=True).stdout
    row = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3:
            continue
        if cells[0].startswith("raybeat analysis"):
            row["analysis"], row["xrt"] = float(cells[1]), float(cells[2])
        elif cells[0].startswith("aubio onset"):
            row["onset"] = float(cells[1])
        elif cells[0].startswith("aubio tempo"):
            row["tempo"] = float(cells[1])
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True, help="raybeat binary of the previous build")
    ap.add_argument("--after", default=str(ROOT / "target/release/raybeat"))
    ap.add_argument("--before-name", default="previous build")
    ap.add_argument("--after-name", default="this build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--write", help="markdown file whose speed block is replaced")
    args = ap.parse_args()
    lines = ["| round | UTC | load (1 min) | CPU steal % | build | analysis median s | x real time | aubio onset s | aubio tempo s | aubio onset / analysis | aubio tempo / analysis |",
             "|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|"]
    ratio = {"before": [], "after": []}
    speedup = []
    for r in range(1, args.rounds + 1):
        pair = {}
        for key, binary, name in [("before", args.before, args.before_name), ("after", args.after, args.after_name)]:
            t = datetime.datetime.now(datetime.timezone.utc).strftime("%H:%M:%S")
            load = open("/proc/loadavg").read().split()[0]
            st0, all0 = cpu_ticks()
            row = bench(binary, args.runs)
            st1, all1 = cpu_ticks()
            steal = 100.0 * (st1 - st0) / max(all1 - all0, 1)
            pair[key] = row
            ro, rt = row["onset"] / row["analysis"], row["tempo"] / row["analysis"]
            ratio[key].append(min(ro, rt))
            lines.append(f"| {r} | {t} | {load} | {steal:.1f} | {name} | {row['analysis']:.4f} | {row['xrt']:.0f} | "
                         f"{row['onset']:.4f} | {row['tempo']:.4f} | {ro:.2f} | {rt:.2f} |")
        speedup.append(pair["before"]["analysis"] / pair["after"]["analysis"])
    lines.append("")
    lines.append(f"Analysis speed-up of {args.after_name} over {args.before_name} within each round: "
                 + ", ".join(f"{s:.2f}x" for s in speedup)
                 + f" (median {statistics.median(speedup):.2f}x). Slower of the two aubio ratios, per round: "
                 + f"{args.after_name} " + ", ".join(f"{x:.2f}" for x in ratio["after"]) + "; "
                 + f"{args.before_name} " + ", ".join(f"{x:.2f}" for x in ratio["before"]) + ".")
    table = "\n".join(lines)
    print(table)
    if args.write:
        p = pathlib.Path(args.write)
        text = p.read_text()
        new, n = re.subn(r"(<!-- speed:begin -->\n).*?(<!-- speed:end -->)", lambda m: m.group(1) + table + "\n" + m.group(2),
                         text, flags=re.S)
        if n != 1:
            raise SystemExit(f"{p}: no speed block (<!-- speed:begin --> ... <!-- speed:end -->)")
        p.write_text(new)


if __name__ == "__main__":
    main()
