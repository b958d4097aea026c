#!/usr/bin/env python3
"""Read DXF files with ezdxf's strict reader, audit them, and print what they hold as JSON.

    check_dxf.py FILE.dxf...

For each file: the DXF version, the audit's error and fix counts, the layers, blocks and
inserts used, every POLYLINE/LWPOLYLINE as {layer, block, closed, area, perimeter, xy}
(area by the shoelace formula, positive; perimeter including the closing segment), every
TEXT as {layer, block, text, insert, height, rotation} (rotation in degrees), every LINE as
{layer, block, start, end}, every POINT as {layer, block, at}, and the count of LINEs per
layer.
Exit status 1 if a file cannot be read strictly. Used by tests/integration/exports.rs; .ci/run
installs ezdxf with pip.
"""
import json
import math
import sys

import ezdxf


def polyline_points(e):
    if e.dxftype() == "LWPOLYLINE":
        return [(p[0], p[1]) for p in e.get_points("xy")], e.closed
    return [(v.dxf.location.x, v.dxf.location.y) for v in e.vertices], e.is_closed


def measure(pts, closed):
    n = len(pts)
    area = 0.0
    per = 0.0
    for i in range(n if closed else n - 1):
        (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % n]
        area += x0 * y1 - x1 * y0
        per += math.hypot(x1 - x0, y1 - y0)
    return abs(area) / 2.0, per


def describe(path):
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    out = {
        "file": path,
        "version": doc.dxfversion,
        "insunits": doc.header.get("$INSUNITS", None),
        "audit_errors": len(auditor.errors),
        "audit_fixes": len(auditor.fixes),
        "audit_messages": [str(m) for m in list(auditor.errors) + list(auditor.fixes)][:10],
        "layers": sorted({e.dxf.layer for e in doc.modelspace()} |
                         {e.dxf.layer for b in doc.blocks for e in b if not b.name.startswith("*")}),
        "blocks": sorted(b.name for b in doc.blocks if not b.name.startswith("*")),
        "inserts": sorted(e.dxf.name for e in doc.modelspace().query("INSERT")),
        "texts": [],
        "polylines": [],
        "lines": {},
        "segments": [],
        "points": [],
    }
    spaces = [("", doc.modelspace())] + [(b.name, b) for b in doc.blocks if not b.name.startswith("*")]
    for block, space in spaces:
        for e in space:
            t = e.dxftype()
            if t in ("POLYLINE", "LWPOLYLINE"):
                pts, closed = polyline_points(e)
                area, per = measure(pts, closed)
                out["polylines"].append({"layer": e.dxf.layer, "block": block, "closed": bool(closed),
                                         "points": len(pts), "area": area, "perimeter": per,
                                         "xy": [list(p) for p in pts]})
            elif t == "TEXT":
                out["texts"].append({"layer": e.dxf.layer, "block": block, "text": e.dxf.text,
                                     "insert": [e.dxf.insert.x, e.dxf.insert.y],
                                     "height": e.dxf.height, "rotation": e.dxf.rotation})
            elif t == "LINE":
                out["lines"][e.dxf.layer] = out["lines"].get(e.dxf.layer, 0) + 1
                out["segments"].append({"layer": e.dxf.layer, "block": block,
                                        "start": [e.dxf.start.x, e.dxf.start.y],
                                        "end": [e.dxf.end.x, e.dxf.end.y]})
            elif t == "POINT":
                out["points"].append({"layer": e.dxf.layer, "block": block,
                                      "at": [e.dxf.location.x, e.dxf.location.y]})
    return out


def main():
    results = []
    status = 0
    for path in sys.argv[1:]:
        try:
            results.append(describe(path))
        except Exception as e:  # a strict-read failure is the finding
            results.append({"file": path, "error": f"{type(e).__name__}: {e}"})
            status = 1
    json.dump(results, sys.stdout, indent=1)
    sys.exit(status)


if __name__ == "__main__":
    main()
