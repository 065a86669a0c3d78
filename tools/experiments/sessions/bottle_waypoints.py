#!/usr/bin/env python3
"""Prints the `strokes:` list of config/sessions/bottle.yaml (docs/sessions.md, "The bottle").

The waypoints are aimed points in the object frame (metres from the base centre, -y up, +x toward
the handle, +z away from the cameras); fires::motion::Session projects them onto the analytic
bottle, so the radii here only need to be close (linear in the profile knots). Usage:
  python3 tools/experiments/sessions/bottle_waypoints.py > /tmp/strokes.yaml
"""
import math

PROFILE = [(0, 0.033), (0.010, 0.036), (0.080, 0.036), (0.100, 0.029), (0.115, 0.018), (0.128, 0.014),
           (0.150, 0.014)]
WALL = 0.036                                   # radius of the straight body
HANDLE_H, HANDLE_R, TUBE_R = 0.050, 0.021, 0.007  # the torus: centre height, centre circle radius, tube radius
HOLE_R = 0.010                                 # the hole circles around the two junctions
PROFILE_HEIGHTS = [0.010, 0.050, 0.092, 0.105, 0.118, 0.131, 0.145]


def radius(h):
    for (h0, r0), (h1, r1) in zip(PROFILE, PROFILE[1:]):
        if h0 <= h <= h1:
            return r0 + (r1 - r0) * (h - h0) / (h1 - h0)
    return PROFILE[-1][1]


def at(h, theta, rho=None):
    """The point at height h, angle theta from +x toward +z, distance rho from the axis."""
    rho = radius(h) if rho is None else rho
    return [round(rho * math.cos(theta), 5), round(-h, 5), round(rho * math.sin(theta), 5)]


def strokes():
    out = []
    for i, h in enumerate(PROFILE_HEIGHTS):  # closed rings of 24 points, starting at the front
        pts = [at(h, -math.pi / 2 + 2 * math.pi * k / 24) for k in range(24)]
        out.append(dict(name="profile %d at %g mm" % (i + 1, h * 1000), closed=True, through=pts,
                        tool="skin" if i == 0 else None))
    for name, theta, down in (("spine front", -math.pi / 2, False), ("spine back", math.pi / 2, True)):
        hs = [0.002] + [0.01 * k for k in range(1, 15)] + [0.148]  # a little past both end profiles
        out.append(dict(name=name, through=[at(h, theta) for h in (hs[::-1] if down else hs)]))

    def hole(hc):  # a circle of radius HOLE_R on the wall around (theta 0, hc), from its front point
        pts = []
        for k in range(16):
            a = 2 * math.pi * k / 16
            pts.append(at(hc + HOLE_R * math.sin(a), -HOLE_R * math.cos(a) / WALL, WALL))
        return pts

    out.append(dict(name="hole 1 (lower handle end)", closed=True, through=hole(HANDLE_H - HANDLE_R), tool="hole"))
    out.append(dict(name="hole 2 (upper handle end)", closed=True, through=hole(HANDLE_H + HANDLE_R)))

    def tube(phi, side):  # the handle's front (side -1) or back (+1) line
        rho, h = WALL + HANDLE_R * math.cos(phi), HANDLE_H + HANDLE_R * math.sin(phi)
        return [round(rho, 5), round(-h, 5), round(side * TUBE_R, 5)]

    for name, side in (("glue C1, along the handle's front", -1), ("glue C2, along the handle's back", 1)):
        ends = [at(HANDLE_H + s * HANDLE_R, side * HOLE_R / WALL, WALL) for s in (-1, 1)]
        pts = [ends[0]] + [tube(math.radians(d), side) for d in (-78, -60, -40, -20, 0, 20, 40, 60, 78)] + [ends[1]]
        out.append(dict(name=name, through=pts, tool="glue" if side < 0 else None))
    for name, h in (("tap, the inner half on hole 1 (its upper border)", HANDLE_H - HANDLE_R + HOLE_R),
                    ("tap, the inner half on hole 2 (its lower border)", HANDLE_H + HANDLE_R - HOLE_R)):
        d = 0.0038 / WALL  # a 7.6 mm flick along the border
        out.append(dict(name=name, tap=True, through=[at(h, -d, WALL), at(h, d, WALL)]))
    return out


def main():
    for st in strokes():
        print("  - name: %s" % st["name"])
        if st.get("tool"):
            print("    tool: %s" % st["tool"])
        if st.get("closed"):
            print("    closed: true")
        if st.get("tap"):
            print("    tap: true")
        items = ["[%g, %g, %g]" % tuple(p) for p in st["through"]]
        lines, cur = [], "    through: ["
        for i, it in enumerate(items):
            piece = it + (", " if i + 1 < len(items) else "]")
            if len(cur) + len(piece) > 118:
                lines.append(cur.rstrip())
                cur = "              "
            cur += piece
        lines.append(cur)
        print("\n".join(lines))


if __name__ == "__main__":
    main()
