#!/usr/bin/env python3
"""Summarise a yosys `stat -width` report of one scene's gpu_core (coarse cells, memories
mapped to flip-flops): total cells, multipliers ($mul), adders/subtractors ($add, $sub) and
flip-flop bits. Prints "cells N mul M addsub A ff F" (read by `raybeat bench fpga`) and a
readable line."""
import re
import sys

path, scene, cores, frac = sys.argv[1:5]
block = open(path).read().split("=== design hierarchy ===")[-1]
m = re.search(r"Number of cells:\s+(\d+)", block)
cells = int(m.group(1)) if m else 0
mul = addsub = ff = 0
for kind, width, count in re.findall(r"\$(\w+?)_(\d+)\s+(\d+)", block):
    n = int(count)
    if kind == "mul":
        mul += n
    elif kind in ("add", "sub"):
        addsub += n
    elif re.fullmatch(r"a?s?dffc?e?", kind):
        ff += int(width) * n
print(f"cells {cells} mul {mul} addsub {addsub} ff {ff}")
print(f"scene={scene} cores={cores} frac={frac}: {cells} cells, {mul} multipliers, {addsub} adders, {ff} flip-flop bits")
