"""Render the belt layout of a bundled design to reports/examples/quadrilateral-belt-layout.png.

Run from the repository root: .venv/bin/python scripts/layout_example.py
(the quadrilateral, exit belt, the least belt width; the DXF drawn with ezdxf's drawing add-on and matplotlib).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import ezdxf
import matplotlib

from feeder_opt import FeederModel, read_part, shortest_feeder
from feeder_opt.layout import write_layout

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    matplotlib.use("Agg")
    from ezdxf.addons.drawing import matplotlib as draw

    design = shortest_feeder(read_part(ROOT / "models" / "quadrilateral.json"), FeederModel(exit="belt"))
    with tempfile.TemporaryDirectory() as tmp:
        dxf = Path(tmp) / "layout.dxf"
        write_layout(design, dxf)
        out = ROOT / "reports" / "examples" / "quadrilateral-belt-layout.png"
        draw.qsave(ezdxf.readfile(dxf).modelspace(), str(out), dpi=110, bg="#FFFFFF")
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
