#!/usr/bin/env python3
"""Draw a bench chart (SVG and PNG) from its data file.

    python3 scripts/charts/draw.py docs/charts/render-speed-vs-flip-menger.json [MORE.json ...]

writes docs/charts/render-speed-vs-flip-menger.svg and .png beside each data file. The data file is
what the benches write (`raybeat bench render --quality --chart F`, `raybeat bench fpga
--chart F`; server/lab/src/bench/chart.rs):

    {"title": str, "x_label": str, "y_label": str,
     "label_name": str (optional: what the point labels are, e.g. "max steps"),
     "source": str (optional: the command or table the data came from; not drawn),
     "series": [{"name": str, "points": [{"x": num, "y": num, "label": str}, ...]}, ...]}

One line per series. An axis is logarithmic where its values span two decades or more
(symmetric-log with a linear part around 0 where some are 0). Point labels: where the
series share a few labels (the same settings swept on each line) each label gets a marker
shape, explained in a second legend; otherwise each label is written beside its point in
the first free place around it, and a label that finds none is left out (and reported).
Both legends sit outside the plot, on the right, so they cover nothing.

Exit status: 0 drawn, 1 bad data file, 3 matplotlib missing (pip install -r scripts/requirements.txt).
"""

import json
import math
import sys
from pathlib import Path

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter, SymmetricalLogLocator
except ImportError as e:  # the bench prints the command to run instead
    print(f"draw.py: matplotlib is not installed ({e}); pip install -r scripts/requirements.txt", file=sys.stderr)
    sys.exit(3)

MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*"]
# Labels are written at the first of these offsets (points) from the point where they fit.
OFFSETS = [(5, 5), (5, -11), (-5, 5), (-5, -11), (0, 9), (0, -15), (10, -3), (-10, -3)]


def load(path):
    d = json.loads(Path(path).read_text())
    for k in ("title", "x_label", "y_label", "series"):
        if k not in d:
            raise ValueError(f"missing '{k}'")
    for s in d["series"]:
        for p in s["points"]:
            p["x"], p["y"], p["label"] = float(p["x"]), float(p["y"]), str(p.get("label", ""))
    return d


def scale_of(values):
    """('linear',) | ('log',) | ('symlog', linthresh) for an axis holding these values."""
    v = [x for x in values if math.isfinite(x)]
    if not v or min(v) < 0:
        return ("linear",)
    nz = [x for x in v if x > 0]
    if len(nz) < 2 or max(nz) / min(nz) < 100:
        return ("linear",)
    if len(nz) == len(v):
        return ("log",)
    return ("symlog", 10 ** math.floor(math.log10(min(nz))))


def plain(v, _pos=None):
    """A tick label without exponent notation: 0.01, 0.1, 1, 10, 5000."""
    if v == 0:
        return "0"
    if abs(v) >= 1:
        return f"{v:,.0f}" if v == round(v) else f"{v:,g}"
    return f"{v:.{max(0, -math.floor(math.log10(abs(v))) + 1)}f}".rstrip("0").rstrip(".")


def set_scale(ax, which, sc):
    axis = ax.xaxis if which == "x" else ax.yaxis
    setter = ax.set_xscale if which == "x" else ax.set_yscale
    if sc[0] == "linear":
        axis.set_major_locator(MaxNLocator(nbins=7, steps=[1, 2, 2.5, 5, 10]))
        axis.set_major_formatter(FuncFormatter(plain))
        return
    if sc[0] == "log":
        setter("log")
        axis.set_major_locator(LogLocator(base=10))
    else:
        setter("symlog", linthresh=sc[1], linscale=0.5)
        axis.set_major_locator(SymmetricalLogLocator(base=10, linthresh=sc[1]))
    axis.set_major_formatter(FuncFormatter(plain))
    axis.set_minor_formatter(NullFormatter())


def label_mode(d):
    """'markers' where every label recurs across series and there are few, else 'text'."""
    labels = []
    for s in d["series"]:
        for p in s["points"]:
            if p["label"] not in labels:
                labels.append(p["label"])
    if not any(labels):
        return "none", []
    shared = all(sum(any(p["label"] == l for p in s["points"]) for s in d["series"]) > 1 for l in labels)
    if len(d["series"]) > 1 and shared and len(labels) <= len(MARKERS):
        return "markers", labels
    return "text", labels


def place_text_labels(fig, ax, d, colours):
    """Write each label at the first offset where it overlaps no other label, no marker and
    stays inside the plot; return the labels left out."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    inside = ax.get_window_extent(r)
    taken = []
    for s in d["series"]:
        for p in s["points"]:
            cx, cy = ax.transData.transform((p["x"], p["y"]))
            dot = 4 * fig.dpi / 72
            taken.append(matplotlib.transforms.Bbox([[cx - dot, cy - dot], [cx + dot, cy + dot]]))
    left_out = []
    for k, s in enumerate(d["series"]):
        for p in s["points"]:
            if not p["label"]:
                continue
            for dx, dy in OFFSETS:
                t = ax.annotate(p["label"], (p["x"], p["y"]), xytext=(dx, dy), textcoords="offset points",
                                fontsize=8, color=colours[k], ha="left" if dx > 0 else "right" if dx < 0 else "center")
                bb = t.get_window_extent(r).expanded(1.05, 1.1)
                if inside.contains(bb.x0, bb.y0) and inside.contains(bb.x1, bb.y1) and not any(bb.overlaps(o) for o in taken):
                    taken.append(bb)
                    break
                t.remove()
            else:
                left_out.append(f"{s['name']}: {p['label']}")
    return left_out


def draw(path):
    d = load(path)
    xs = [p["x"] for s in d["series"] for p in s["points"]]
    ys = [p["y"] for s in d["series"] for p in s["points"]]
    mode, labels = label_mode(d)
    # tab10 holds 10 distinct colours; more series (the renderer's switches) take tab20's 20.
    cmap, n = ("tab10", 10) if len(d["series"]) <= 10 else ("tab20", 20)
    colours = [plt.get_cmap(cmap)(k % n) for k in range(len(d["series"]))]

    fig, ax = plt.subplots(figsize=(8, 4.8), dpi=100, layout="constrained")
    for k, s in enumerate(d["series"]):
        px = [p["x"] for p in s["points"]]
        py = [p["y"] for p in s["points"]]
        ax.plot(px, py, "-", color=colours[k], lw=1.6, alpha=0.85, zorder=2)
        if mode == "markers":
            for p in s["points"]:
                m = MARKERS[labels.index(p["label"])]
                ax.plot(p["x"], p["y"], m, color=colours[k], ms=6, mec="white", mew=0.6, zorder=3)
        else:
            ax.plot(px, py, "o", color=colours[k], ms=4, zorder=3)
    set_scale(ax, "x", scale_of(xs))
    set_scale(ax, "y", scale_of(ys))
    ax.margins(x=0.04, y=0.06)
    ax.grid(True, which="major", color="#dddddd", lw=0.7)
    ax.set_axisbelow(True)
    ax.set_title(d["title"], fontsize=11, wrap=True)
    ax.set_xlabel(d["x_label"])
    ax.set_ylabel(d["y_label"])
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)

    handles = [Line2D([], [], color=colours[k], lw=2, label=s["name"]) for k, s in enumerate(d["series"])]
    first = fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False, fontsize=9)
    if mode == "markers":
        # the marker key goes right below the series legend, also outside the plot
        fig.canvas.draw()
        below = first.get_window_extent().transformed(fig.transFigure.inverted()).y0
        mk = [Line2D([], [], ls="", marker=MARKERS[i], color="#444444", label=l) for i, l in enumerate(labels)]
        fig.legend(handles=mk, loc="upper left", bbox_to_anchor=(1.0, below - 0.04), frameon=False, fontsize=9,
                   title=d.get("label_name") or "point", title_fontsize=9, alignment="left")
    left_out = place_text_labels(fig, ax, d, colours) if mode == "text" else []
    if left_out:
        print(f"draw.py: {path}: no free place for {len(left_out)} labels: {', '.join(left_out)}", file=sys.stderr)

    out = []
    base = Path(path).with_suffix("")
    # Reproducible output: no date in the SVG, fixed element ids, no software tag in the PNG.
    with matplotlib.rc_context({"svg.hashsalt": "raybeat", "svg.fonttype": "path"}):
        fig.savefig(f"{base}.svg", bbox_inches="tight", metadata={"Date": None})
        fig.savefig(f"{base}.png", bbox_inches="tight", dpi=150, metadata={"Software": None})
    plt.close(fig)
    out += [f"{base}.svg", f"{base}.png"]
    return out


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 1
    status = 0
    for path in argv:
        try:
            for f in draw(path):
                print(f"chart: {f}")
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"draw.py: {path}: {e}", file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
