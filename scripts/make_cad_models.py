"""Write the DXF and SVG example parts in models/ (run from the repository root: .venv/bin/python scripts/make_cad_models.py).

Each is drawn the way CAD users draw parts: bulged polylines, circles, blocks, nested SVG transforms.
"""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf

MODELS = Path(__file__).resolve().parents[1] / "models"


def fixed_meta():
    ezdxf.options.write_fixed_meta_data_for_testing = True  # no dates or GUIDs: the same bytes every run


def slot_with_bore() -> None:
    """R2000, mm: a 40 x 16 mm slot (LWPOLYLINE, two half-circle bulges) with an 8 mm bore off centre."""
    doc = ezdxf.new("R2000")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    msp.add_lwpolyline([(8, 0, 0), (32, 0, 1), (32, 16, 0), (8, 16, 1)], format="xyb", close=True,
                       dxfattribs={"layer": "PART"})
    msp.add_circle((14, 8), 4, dxfattribs={"layer": "PART"})
    msp.add_text("SLOT 40x16", dxfattribs={"layer": "NOTES"}).set_placement((0, -6))
    doc.saveas(MODELS / "slot-with-bore.dxf")


def hex_nut() -> None:
    """R2010, mm: the M8 hex nut (13 mm across flats, 8 mm bore) as a block inserted on layer NUT."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    blk = doc.blocks.new("M8NUT")
    r = 6.5 / math.cos(math.radians(30))
    blk.add_lwpolyline([(r * math.cos(math.radians(60 * k)), r * math.sin(math.radians(60 * k))) for k in range(-1, 5)],
                       close=True)
    blk.add_circle((0, 0), 4)
    doc.modelspace().add_blockref("M8NUT", (0, 0), dxfattribs={"layer": "NUT"})
    doc.saveas(MODELS / "hex-nut.dxf")


L_BRACKET_SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="60mm" height="50mm" viewBox="-10 -40 60 50">
  <title>l-bracket</title>
  <!-- the README L-bracket drawn y-up: the group flips y, so after the reader's flip it is as in l-bracket.json -->
  <g id="part" transform="scale(1,-1)">
    <g transform="translate(20,0)"><polygon points="-20,0 20,0 20,10 -10,10 -10,30 -20,30"/></g>
  </g>
  <text x="0" y="8" font-size="3">40 x 30 L-bracket</text>
</svg>
"""

KEYED_SHAFT_SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="30mm" height="30mm" viewBox="-15 -15 30 30">
  <title>keyed-shaft-d</title>
  <!-- a 20 mm shaft with a flat 2 mm deep: one arc and one line -->
  <path id="shaft" d="M -6 -8 A 10 10 0 1 0 6 -8 Z"/>
</svg>
"""


def main() -> None:
    fixed_meta()
    slot_with_bore()
    hex_nut()
    (MODELS / "l-bracket.svg").write_text(L_BRACKET_SVG, encoding="utf-8")
    (MODELS / "keyed-shaft.svg").write_text(KEYED_SHAFT_SVG, encoding="utf-8")


if __name__ == "__main__":
    main()
