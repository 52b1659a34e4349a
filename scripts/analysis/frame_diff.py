#!/usr/bin/env python3
"""Which fields of two `raybeat analyze --frames` files differ, and by how much.

    python3 scripts/analysis/frame_diff.py A.jsonl B.jsonl

Prints one line per field (nested fields joined with '.', arrays folded into one entry)
that differs anywhere: how many frames differ in it and the largest absolute difference
for numbers. Exit status 0 when the files hold the same frames, 1 otherwise.
"""
import itertools
import json
import sys


def leaves(value, path, out):
    """Flattens a frame into (field path, value) pairs; array elements share their array's path."""
    if isinstance(value, dict):
        for k, v in value.items():
            leaves(v, f"{path}.{k}" if path else k, out)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            leaves(v, f"{path}[]", out)
            out.append((f"{path}[]#", i))
        out.append((f"{path}.len", len(value)))
    else:
        out.append((path, value))
    return out


def main():
    a_path, b_path = sys.argv[1:3]
    stats = {}  # field -> [frames differing, largest numeric difference]
    with open(a_path) as fa, open(b_path) as fb:
        n = 0
        for la, lb in itertools.zip_longest(fa, fb):
            n += 1
            if la == lb:
                continue
            if la is None or lb is None:
                stats.setdefault("(frame count)", [0, 0.0])[0] += 1
                continue
            fa_, fb_ = leaves(json.loads(la), "", []), leaves(json.loads(lb), "", [])
            seen = set()
            if len(fa_) != len(fb_):
                stats.setdefault("(frame shape)", [0, 0.0])[0] += 1
                continue
            for (ka, va), (kb, vb) in zip(fa_, fb_):
                if ka != kb or va == vb:
                    continue
                s = stats.setdefault(ka, [0, 0.0])
                if ka not in seen:
                    s[0] += 1
                    seen.add(ka)
                if isinstance(va, (int, float)) and isinstance(vb, (int, float)):
                    s[1] = max(s[1], abs(va - vb))
    for field, (frames, worst) in sorted(stats.items()):
        print(f"  {field}: {frames} of {n} frames differ, largest difference {worst:.3g}")
    sys.exit(1 if stats else 0)


if __name__ == "__main__":
    main()
