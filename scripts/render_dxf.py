#!/usr/bin/env python3
"""Render DXF files to PNG with ezdxf's drawing add-on (matplotlib backend).

    render_dxf.py IN.dxf OUT.png [IN.dxf OUT.png ...]

Every entity is drawn as the file describes it, blocks expanded through their INSERTs, on a
white background. Used by .ci/run to check that each profile's file renders, and to make the
pictures in docs/img/. Exit status 1 if a file cannot be read or drawn.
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


def render(src, dst):
    doc = ezdxf.readfile(src)
    lo, hi = ezdxf.bbox.extents(doc.modelspace()).extmin, ezdxf.bbox.extents(doc.modelspace()).extmax
    w, h = max(hi.x - lo.x, 1e-9), max(hi.y - lo.y, 1e-9)
    # the figure takes the drawing's shape, 12 inches on its long side
    scale = 12.0 / max(w, h)
    fig = plt.figure(figsize=(max(w * scale, 2.0), max(h * scale, 2.0)))
    ax = fig.add_axes([0, 0, 1, 1])
    ctx = RenderContext(doc)
    # files without a layer table (the Gerber-safe garment DXF) draw in colour 7: black on white
    config = Configuration(
        background_policy=BackgroundPolicy.WHITE,
        color_policy=ColorPolicy.COLOR_NEGATIVE,
        min_lineweight=0.3,
    )
    Frontend(ctx, MatplotlibBackend(ax), config=config).draw_layout(doc.modelspace(), finalize=True)
    fig.savefig(dst, dpi=100, facecolor="white")
    plt.close(fig)


def main():
    args = sys.argv[1:]
    if len(args) % 2:
        sys.exit("usage: render_dxf.py IN.dxf OUT.png [IN.dxf OUT.png ...]")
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
