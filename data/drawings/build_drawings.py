"""Write the test drawings of this folder, by hand, from their exact shapes (python build_drawings.py).

    plate.dxf       120 x 80 plate, corners filleted (radius 10, ARC), a circular hole (radius 12 at
                    (35, 40), CIRCLE) and a slot (centres (70, 40) and (95, 40), width 12, a closed
                    LWPOLYLINE with two semicircular bulges); layer PLATE, millimetres ($INSUNITS 4)
                    area 8900 - 80 pi, curved boundary 56 pi
    two-layers.dxf  layer PLATE: 50 x 30 rectangle (LINEs) with a hole of radius 5 at (25, 15);
                    layer GASKET: an annulus at (100, 15), radii 12 and 7 (two CIRCLEs);
                    layer NOTES: one open LINE (a dimension line), no outline
                    areas 1500 - 25 pi and 95 pi
    plate.svg       100 x 80 rectangle (path), a circular hole of radius 15 at (30, 40) (path of two
                    arcs), a 20 x 30 rectangular hole placed by a translate(60, 20) transform
                    area 7400 - 225 pi; SVG's y axis points down

DXF R12 ASCII with an ENTITIES section (and a HEADER for the units), as any CAD program reads it.
"""

from pathlib import Path

HERE = Path(__file__).parent


def group(code, value) -> str:
    return f"{code}\n{value}\n"


def entity(kind, layer, *pairs) -> str:
    return group(0, kind) + group(8, layer) + "".join(group(c, v) for c, v in pairs)


def line(a, b, layer):
    return entity("LINE", layer, (10, a[0]), (20, a[1]), (30, 0.0), (11, b[0]), (21, b[1]), (31, 0.0))


def arc(centre, radius, start, end, layer):
    """Counter-clockwise from angle ``start`` to ``end`` (degrees), as DXF arcs run."""
    return entity("ARC", layer, (10, centre[0]), (20, centre[1]), (30, 0.0), (40, radius), (50, start), (51, end))


def circle(centre, radius, layer):
    return entity("CIRCLE", layer, (10, centre[0]), (20, centre[1]), (30, 0.0), (40, radius))


def lwpolyline(vertices, bulges, layer):
    """A closed LWPOLYLINE; bulge k = tan(angle / 4) of the arc from vertex k to k + 1 (+: counter-clockwise)."""
    pairs = [(90, len(vertices)), (70, 1)]
    for (x, y), b in zip(vertices, bulges):
        pairs += [(10, x), (20, y), (42, b)]
    return entity("LWPOLYLINE", layer, *pairs)


def dxf(entities: str, units: int = 4) -> str:
    header = group(0, "SECTION") + group(2, "HEADER") + group(9, "$INSUNITS") + group(70, units) + group(0, "ENDSEC")
    return header + group(0, "SECTION") + group(2, "ENTITIES") + entities + group(0, "ENDSEC") + group(0, "EOF")


def plate() -> str:
    r, w, h = 10.0, 120.0, 80.0
    body = line((r, 0), (w - r, 0), "PLATE") + arc((w - r, r), r, 270, 360, "PLATE")
    body += line((w, r), (w, h - r), "PLATE") + arc((w - r, h - r), r, 0, 90, "PLATE")
    body += line((w - r, h), (r, h), "PLATE") + arc((r, h - r), r, 90, 180, "PLATE")
    body += line((0, h - r), (0, r), "PLATE") + arc((r, r), r, 180, 270, "PLATE")
    body += circle((35, 40), 12, "PLATE")
    body += lwpolyline([(70, 34), (95, 34), (95, 46), (70, 46)], [0, 1, 0, 1], "PLATE")
    return dxf(body)


def two_layers() -> str:
    corners = [(0, 0), (50, 0), (50, 30), (0, 30)]
    body = "".join(line(corners[k], corners[(k + 1) % 4], "PLATE") for k in range(4))
    body += circle((25, 15), 5, "PLATE")
    body += circle((100, 15), 12, "GASKET") + circle((100, 15), 7, "GASKET")
    body += line((0, -10), (50, -10), "NOTES")
    return dxf(body)


SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="80" viewBox="0 0 100 80">
  <path d="M 0 0 H 100 V 80 H 0 Z"/>
  <path d="M 15 40 A 15 15 0 0 1 45 40 A 15 15 0 0 1 15 40 Z"/>
  <g transform="translate(60, 20)"><rect width="20" height="30"/></g>
</svg>
"""

if __name__ == "__main__":
    (HERE / "plate.dxf").write_text(plate())
    (HERE / "two-layers.dxf").write_text(two_layers())
    (HERE / "plate.svg").write_text(SVG)
