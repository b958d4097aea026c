#!/usr/bin/env python3
"""Render cutting files to PNG: DXF with ezdxf's drawing add-on, HP-GL by its pen moves, both
through matplotlib.

    render.py IN.dxf|IN.plt OUT.png [IN OUT ...]

Every DXF entity is drawn as the file describes it, blocks expanded through their INSERTs, on
a white background; an HP-GL file is drawn pen by pen (PU/PD moves at 40 units per mm). Used
by .ci/run to check that each profile's file renders, and to make the pictures in docs/img/.
Exit status 1 if a file cannot be read or drawn.
"""
import sys

import ezdxf
import ezdxf.bbox
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from ezdxf.addons.drawing import Frontend, RenderContext  # noqa: E402
from ezdxf.addons.drawing.config import BackgroundPolicy, ColorPolicy, Configuration  # noqa: E402
from ezdxf.addons.drawing.matplotlib import MatplotlibBackend  # noqa: E402


PEN_COLOURS = {1: "red", 2: "blue", 3: "black"}


def render_hpgl(src, dst, units_per_mm=40.0):
    text = open(src, encoding="ascii").read()
    pen, at, down, strokes = 0, (0.0, 0.0), False, []
    for cmd in (c.strip() for c in text.split(";")):
        if len(cmd) < 2:
            continue
        op, args = cmd[:2], cmd[2:]
        nums = [float(a) / units_per_mm for a in args.split(",") if a.strip()]
        pts = list(zip(nums[::2], nums[1::2]))
        if op == "SP":
            pen = int(float(args or 0))
        elif op in ("PU", "PD"):
            down = op == "PD"
            for p in pts:
                if down:
                    strokes.append((pen, at, p))
                at = p
    if not strokes:
        raise ValueError("no pen-down moves")
    xs = [c for _, a, b in strokes for c in (a[0], b[0])]
    ys = [c for _, a, b in strokes for c in (a[1], b[1])]
    w, h = max(max(xs) - min(xs), 1e-9), max(max(ys) - min(ys), 1e-9)
    scale = 12.0 / max(w, h)
    fig = plt.figure(figsize=(max(w * scale, 2.0), max(h * scale, 2.0)))
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_aspect("equal")
    ax.axis("off")
    for pen, a, b in strokes:
        ax.plot([a[0], b[0]], [a[1], b[1]], color=PEN_COLOURS.get(pen, "black"), linewidth=0.6)
    fig.savefig(dst, dpi=100, facecolor="white")
    plt.close(fig)


def render(src, dst):
    if src.lower().endswith((".plt", ".hpgl")):
        return render_hpgl(src, dst)
    doc = ezdxf.readfile(src)
    lo, hi = ezdxf.bbox.extents(doc.modelspace()).extmin, ezdxf.bbox.extents(doc.modelspace()).extmax
    w, h = max(hi.x - lo.x, 1e-9), max(hi.y - lo.y, 1e-9)
    # the figure takes the drawing's shape, 12 inches on its long side
    scale = 12.0 / max(w, h)
    fig = plt.figure(figsize=(max(w * scale, 2.0), max(h * scale, 2.0)))
    ax = fig.add_axes([0, 0, 1, 1])
    ctx = RenderContext(doc)
    # a file without a layer table (the Gerber-safe garment DXF) draws everything in colour 7,
    # which ezdxf keeps white: draw it black; a file with one in its layers' colours
    layered = any(layer.dxf.name not in ("0", "Defpoints") for layer in doc.layers)
    config = Configuration(
        background_policy=BackgroundPolicy.WHITE,
        color_policy=ColorPolicy.COLOR if layered else ColorPolicy.BLACK,
        min_lineweight=0.3,
    )
    Frontend(ctx, MatplotlibBackend(ax), config=config).draw_layout(doc.modelspace(), finalize=True)
    fig.savefig(dst, dpi=100, facecolor="white")
    plt.close(fig)


def main():
    args = sys.argv[1:]
    if len(args) % 2:
        sys.exit("usage: render.py IN.dxf|IN.plt OUT.png [IN OUT ...]")
    status = 0
    for src, dst in zip(args[::2], args[1::2]):
        try:
            render(src, dst)
            print(f"{src} -> {dst}")
        except Exception as e:
            print(f"{src}: {type(e).__name__}: {e}", file=sys.stderr)
            status = 1
    sys.exit(status)


if __name__ == "__main__":
    main()
