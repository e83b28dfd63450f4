#!/usr/bin/env python3
"""Generate the classroom example: classroom.obj (geometry) and classroom.json (the scene).

Usage: python3 examples/classroom/make_classroom.py [--out DIR]
(DIR defaults to this script's folder). Plain Python 3 standard library; deterministic: the same
files, byte for byte, on every run (the few random choices, book sizes and pinned papers, come
from a fixed seed).

A classroom of about RenderPark's classroom size: 9 m (x, front to back) by 7 m (z) by 3 m (y,
up), metres. The blackboard is on the front wall (x = 0); 30 desks with 30 chairs stand in five
rows of six, facing it (-x); four windows (emitting panels of daylight-like sky) are on the wall
z = 7, on the pupils' left, with frames, sills and radiators under them; a door and a pin board
on the wall z = 0; cupboards and bookshelves along the back wall (x = 9); nine surface-mounted
ceiling luminaires (4000 K panels under their housings).

Every face is an axis-aligned quad (a few are split into several quads around openings), listed
counter-clockwise seen from its front side: walls, floor and ceiling face into the room, the
furniture faces out. Faces where two boxes touch (a leg under a desk top, a box against a wall,
a book on a shelf) are left out, so that no two faces are coplanar and overlapping; elsewhere
boxes keep at least 1 mm apart. The script checks all of this before writing and prints the
polygon count.
"""

import argparse
import json
import os
import random
import sys

COMMAND = "python3 examples/classroom/make_classroom.py"

# Room extent (m).
LX, LY, LZ = 9.0, 3.0, 7.0
NICHE = 0.30  # window reveal depth (wall thickness at the windows)
WIN_Y0, WIN_Y1 = 0.90, 2.50  # window openings, bottom and top
WIN_W = 1.60
WINDOWS = [(0.52 + i * 2.12, 0.52 + i * 2.12 + WIN_W) for i in range(4)]  # x ranges on z = LZ
GAP = 0.001  # the clearance kept between faces that would otherwise touch

AXES = "xyz"


def r4(v):
    """Coordinates are written and checked at 0.1 mm."""
    return round(v + 0.0, 4)


class Scene:
    def __init__(self):
        self.faces = []  # (material, axis, sign, coord, (a0, a1), (b0, b1))
        self.boxes = []  # (name, min, max)

    # A rectangle perpendicular to `axis` at `coord`, spanning the two other axes (in xyz order)
    # over range1 and range2, facing +axis (sign = +1) or -axis (sign = -1).
    def rect(self, material, axis, sign, coord, range1, range2):
        r1 = (r4(range1[0]), r4(range1[1]))
        r2 = (r4(range2[0]), r4(range2[1]))
        if not (r1[1] - r1[0] >= 0.0009 and r2[1] - r2[0] >= 0.0009):
            sys.exit(f"degenerate face: {material} axis {axis} at {coord}: {r1} x {r2}")
        self.faces.append((material, axis, sign, r4(coord), r1, r2))

    # An axis-aligned box; `omit` lists faces to leave out ("-x", "+y", ...), those that touch
    # another surface.
    def box(self, material, lo, hi, omit=(), name=None):
        lo = [r4(v) for v in lo]
        hi = [r4(v) for v in hi]
        for a in range(3):
            if hi[a] - lo[a] < 0.0009:
                sys.exit(f"degenerate box {name or material}: {lo} {hi}")
        self.boxes.append((name or material, lo, hi))
        for a in range(3):
            o = [i for i in range(3) if i != a]
            rng = ((lo[o[0]], hi[o[0]]), (lo[o[1]], hi[o[1]]))
            if "-" + AXES[a] not in omit:
                self.rect(material, a, -1, lo[a], *rng)
            if "+" + AXES[a] not in omit:
                self.rect(material, a, +1, hi[a], *rng)

    # Quad corners, counter-clockwise seen from the front.
    @staticmethod
    def corners(face):
        _, axis, sign, c, (a0, a1), (b0, b1) = face
        o = [i for i in range(3) if i != axis]
        pts = []
        for (u, v) in ((a0, b0), (a1, b0), (a1, b1), (a0, b1)):
            p = [0.0, 0.0, 0.0]
            p[axis], p[o[0]], p[o[1]] = c, u, v
            pts.append(tuple(p))
        # (o0 x o1) is +axis for the cyclic order (axis, o0, o1), -axis otherwise (axis y).
        cyclic = (o[0] - axis) % 3 == 1
        if (sign > 0) != cyclic:
            pts.reverse()
        return pts


def overlap(r, s):
    return min(r[1], s[1]) - max(r[0], s[0])


# ---------------------------------------------------------------------------------------------
# The pieces.

def shell(sc):
    """Floor, ceiling, the four walls (the window wall cut around its openings) and the window
    niches (reveals and glass)."""
    sc.rect("floor", 1, +1, 0.0, (0, LX), (0, LZ))
    sc.rect("ceiling", 1, -1, LY, (0, LX), (0, LZ))
    # The walls are cut at the windows' bottom and top heights, and the window wall also at
    # the windows' sides, so that the wall pieces meet edge to edge (a conforming mesh).
    bands = ((0, WIN_Y0), (WIN_Y0, WIN_Y1), (WIN_Y1, LY))
    for y0, y1 in bands:
        sc.rect("wall", 0, +1, 0.0, (y0, y1), (0, LZ))   # front wall, x = 0
        sc.rect("wall", 0, -1, LX, (y0, y1), (0, LZ))    # back wall, x = 9
        sc.rect("wall", 2, +1, 0.0, (0, LX), (y0, y1))   # door wall, z = 0
    # Window wall z = LZ: below and above each window, and full-height piers between them.
    edges = [0.0] + [v for w in WINDOWS for v in w] + [LX]
    for k, (x0, x1) in enumerate(zip(edges[:-1], edges[1:])):
        for j, (y0, y1) in enumerate(bands):
            if j != 1 or k % 2 == 0:   # odd columns are the openings
                sc.rect("wall", 2, -1, LZ, (x0, x1), (y0, y1))
    zg = LZ + NICHE
    for a, b in WINDOWS:
        sc.rect("wall", 0, +1, a, (WIN_Y0, WIN_Y1), (LZ, zg))   # reveals
        sc.rect("wall", 0, -1, b, (WIN_Y0, WIN_Y1), (LZ, zg))
        sc.rect("wall", 1, +1, WIN_Y0, (a, b), (LZ, zg))
        sc.rect("wall", 1, -1, WIN_Y1, (a, b), (LZ, zg))
        sc.rect("window", 2, -1, zg, (a, b), (WIN_Y0, WIN_Y1))  # the sky seen through the glass
        # Frame (5 cm deep, 1 mm before the glass and off the reveals), a mullion, two transoms.
        f0, f1, t = zg - 0.06, zg - GAP, 0.06
        y0, y1 = WIN_Y0 + GAP, WIN_Y1 - GAP
        sc.box("window_frame", (a + GAP, y0, f0), (a + t, y1, f1))
        sc.box("window_frame", (b - t, y0, f0), (b - GAP, y1, f1))
        # Members that butt against others are set back in depth (5 mm, 10 mm), so that no edge
        # is shared by more than two faces of the frame.
        h0, h1, i0, i1 = f0 + 0.005, f1 - 0.005, f0 + 0.01, f1 - 0.01
        sc.box("window_frame", (a + t, y0, h0), (b - t, y0 + t, h1), omit=("-x", "+x"))
        sc.box("window_frame", (a + t, y1 - t, h0), (b - t, y1, h1), omit=("-x", "+x"))
        m = 0.5 * (a + b)
        sc.box("window_frame", (m - 0.03, y0 + t, i0), (m + 0.03, y1 - t, i1), omit=("-y", "+y"))
        yt = 1.95
        sc.box("window_frame", (a + t, yt, i0 + 0.005), (m - 0.03, yt + 0.05, i1 - 0.005),
               omit=("-x", "+x"))
        sc.box("window_frame", (m + 0.03, yt, i0 + 0.005), (b - t, yt + 0.05, i1 - 0.005),
               omit=("-x", "+x"))
        # Sill: from 6 cm into the room to 1 mm before the frame, 1 mm above the niche floor.
        sc.box("sill", (a + GAP, WIN_Y0 + GAP, LZ - 0.06), (b - GAP, WIN_Y0 + 0.04, f0 - GAP))


def radiators(sc):
    """A finned radiator under each window, on two pipes from the floor."""
    for a, b in WINDOWS:
        x0, x1 = a + 0.10, b - 0.10
        n = int((x1 - x0 + 0.015) / 0.04)
        for i in range(n):
            fx = x0 + i * 0.04
            sc.box("radiator", (fx, 0.15, LZ - 0.12), (fx + 0.025, 0.70, LZ - 0.05))
        for px in (x0 - 0.05, x0 + n * 0.04):
            sc.box("radiator", (px, 0.0, LZ - 0.095), (px + 0.025, 0.30, LZ - 0.07), omit=("-y",))
        # Thermostatic valve on the right-hand pipe.
        px = x0 + n * 0.04
        sc.box("metal", (px - 0.01, 0.30 + GAP, LZ - 0.105), (px + 0.035, 0.36, LZ - 0.06))


def skirting(sc, door_x):
    """Skirting boards (8 cm x 1.5 cm) along the walls; broken at the door and where furniture
    stands against the back wall."""
    h, d = 0.08, 0.015
    # Long walls run corner to corner (their ends against the short walls are left out).
    for x0, x1 in ((0.0, door_x[0] - GAP), (door_x[1] + GAP, LX)):
        omit = ["-y", "-z"] + (["-x"] if x0 == 0.0 else []) + (["+x"] if x1 == LX else [])
        sc.box("skirting", (x0, 0, 0), (x1, h, d), omit=omit)
    sc.box("skirting", (0, 0, LZ - d), (LX, h, LZ), omit=("-y", "+z", "-x", "+x"))
    # Short walls: between the long walls' boards, 1 mm off them.
    sc.box("skirting", (0, 0, d + GAP), (d, h, LZ - d - GAP), omit=("-y", "-x"))
    free = [(d + GAP, LZ - d - GAP)]
    for z0, z1 in BACK_FURNITURE:
        nxt = []
        for f0, f1 in free:
            if z1 + GAP <= f0 or z0 - GAP >= f1:
                nxt.append((f0, f1))
                continue
            if z0 - GAP - f0 > 0.01:
                nxt.append((f0, z0 - GAP))
            if f1 - (z1 + GAP) > 0.01:
                nxt.append((z1 + GAP, f1))
        free = nxt
    for z0, z1 in free:
        sc.box("skirting", (LX - d, 0, z0), (LX, h, z1), omit=("-y", "+x"))


def desk(sc, cx, cz):
    """A pupil's desk, 0.5 m (x) x 0.7 m (z), top at 0.76 m; the pupil sits on the +x side."""
    x0, x1, z0, z1 = cx - 0.25, cx + 0.25, cz - 0.35, cz + 0.35
    sc.box("desk_top", (x0, 0.735, z0), (x1, 0.76, z1))
    lx = ((x0 + 0.02, x0 + 0.055), (x1 - 0.055, x1 - 0.02))
    lz = ((z0 + 0.02, z0 + 0.055), (z1 - 0.055, z1 - 0.02))
    for ax in lx:
        for az in lz:
            sc.box("metal", (ax[0], 0, az[0]), (ax[1], 0.735, az[1]), omit=("-y", "+y"))
    # Modesty panel between the front legs, side rails between front and back legs.
    sc.box("desk_panel", (x0 + 0.03, 0.30, lz[0][1]), (x0 + 0.045, 0.70, lz[1][0]),
           omit=("-z", "+z"))
    for az in lz:
        sc.box("metal", (lx[0][1], 0.08, az[0] + 0.01), (lx[1][0], 0.11, az[1] - 0.01),
               omit=("-x", "+x"))
    # Drawer hanging under the top, open to the pupil, with a handle on its front.
    sc.box("desk_panel", (x0 + 0.08, 0.63, cz - 0.22), (x1 - 0.10, 0.735, cz + 0.22), omit=("+y",))
    sc.box("metal", (x1 - 0.10, 0.67, cz - 0.06), (x1 - 0.085, 0.69, cz + 0.06), omit=("-x",))


def chair(sc, cx, cz, facing=-1, seat="chair_seat"):
    """A chair, seat 0.42 m square at 0.455 m, back on the side away from `facing` (the x
    direction the sitter looks along)."""
    x0, x1, z0, z1 = cx - 0.21, cx + 0.21, cz - 0.21, cz + 0.21
    sc.box(seat, (x0, 0.43, z0), (x1, 0.455, z1))
    lx = ((x0 + 0.015, x0 + 0.04), (x1 - 0.04, x1 - 0.015))
    lz = ((z0 + 0.015, z0 + 0.04), (z1 - 0.04, z1 - 0.015))
    for ax in lx:
        for az in lz:
            sc.box("metal", (ax[0], 0, az[0]), (ax[1], 0.43, az[1]), omit=("-y", "+y"))
    back = lx[1] if facing < 0 else lx[0]
    front = lx[0] if facing < 0 else lx[1]
    for az in lz:   # back posts on the seat, over the back legs
        sc.box("metal", (back[0], 0.455, az[0]), (back[1], 0.86, az[1]), omit=("-y",))
    sc.box(seat, (back[0] + 0.005, 0.60, lz[0][1]), (back[1] - 0.005, 0.84, lz[1][0]),
           omit=("-z", "+z"))
    for az in lz:   # side rails
        sc.box("metal", (lx[0][1], 0.15, az[0] + 0.005), (lx[1][0], 0.17, az[1] - 0.005),
               omit=("-x", "+x"))
    sc.box("metal", (front[0] + 0.005, 0.20, lz[0][1]), (front[1] - 0.005, 0.22, lz[1][0]),
           omit=("-z", "+z"))


def teacher(sc):
    """The teacher's desk (1.6 m x 0.8 m, drawer pedestal), chair, monitor and papers."""
    x0, x1, z0, z1 = 1.0, 1.8, 2.7, 4.3
    sc.box("teacher_desk", (x0, 0.73, z0), (x1, 0.76, z1))
    p0, p1 = z0 + 0.02, z0 + 0.44   # pedestal under the top
    sc.box("teacher_desk", (x0 + 0.02, 0, p0), (x1 - 0.02, 0.73, p1), omit=("-y", "+y"))
    for k in range(3):              # drawer fronts, on the teacher's side (-x)
        y0 = 0.06 + k * 0.22
        sc.box("teacher_desk", (x0 + 0.005, y0, p0 + 0.01), (x0 + 0.02 - GAP, y0 + 0.21, p1 - 0.01))
        sc.box("metal", (x0 - 0.01, y0 + 0.15, p0 + 0.15), (x0 + 0.005, y0 + 0.17, p1 - 0.15),
               omit=("+x",))
    sc.box("teacher_desk", (x0 + 0.02, 0, z1 - 0.05), (x1 - 0.02, 0.73, z1 - 0.02),
           omit=("-y", "+y"))       # end panel
    sc.box("teacher_desk", (x1 - 0.05, 0.25, p1), (x1 - 0.03, 0.73, z1 - 0.05),
           omit=("+y", "-z", "+z"))  # modesty panel on the pupils' side
    # Monitor: foot, neck, screen (the screen faces the teacher, -x).
    mz = 3.75
    sc.box("metal", (1.45, 0.76, mz - 0.12), (1.65, 0.775, mz + 0.12), omit=("-y",))
    sc.box("metal", (1.53, 0.775, mz - 0.03), (1.57, 0.90, mz + 0.03), omit=("-y",))
    sc.box("monitor", (1.50, 0.90 + GAP, mz - 0.30), (1.54, 1.24, mz + 0.30))
    sc.rect("screen", 0, -1, 1.50 - GAP, (0.92, 1.22), (mz - 0.28, mz + 0.28))
    # Papers and two books on the desk.
    sc.box("paper", (1.15, 0.76, 3.05), (1.45, 0.775, 3.26), omit=("-y",))
    sc.box("book_blue", (1.20, 0.76, 3.40), (1.44, 0.79, 3.57), omit=("-y",))
    sc.box("book_red", (1.22, 0.79, 3.42), (1.42, 0.815, 3.56), omit=("-y",))
    chair(sc, 0.62, 3.30, facing=+1, seat="teacher_chair")


def blackboard(sc):
    """A blackboard 4 m x 1.2 m on the front wall, aluminium frame, chalk tray; a clock above."""
    z0, z1, y0, y1 = 1.5, 5.5, 0.9, 2.1
    sc.rect("blackboard", 0, +1, 0.015, (y0, y1), (z0, z1))
    d, t = 0.03, 0.04
    sc.box("board_frame", (0, y0 - t, z0 - t), (d, y1 + t, z0), omit=("-x",))
    sc.box("board_frame", (0, y0 - t, z1), (d, y1 + t, z1 + t), omit=("-x",))
    # The top and bottom members stop 5 mm short of the sides' ends (no shared edges).
    sc.box("board_frame", (0, y1, z0), (d, y1 + t - 0.005, z1), omit=("-x", "-z", "+z"))
    sc.box("board_frame", (0, y0 - t + 0.005, z0), (d, y0, z1), omit=("-x", "-z", "+z"))
    ty = y0 - t - GAP
    sc.box("board_frame", (0, ty - 0.03, z0), (0.08, ty, z1), omit=("-x",))      # chalk tray
    sc.box("board_frame", (0.068, ty, z0 + 0.002), (0.078, ty + 0.015, z1 - 0.002),
           omit=("-y",))  # its lip
    for k in range(5):   # chalk sticks and a sponge in the tray
        zc = 2.0 + k * 0.11
        sc.box("paper", (0.03 + GAP, ty, zc), (0.045, ty + 0.012, zc + 0.08), omit=("-y",))
    sc.box("sponge", (0.03 + GAP, ty, 4.6), (0.066, ty + 0.04, 4.75), omit=("-y",))
    sc.box("clock", (0, 2.36, 3.35), (0.05, 2.66, 3.65), omit=("-x",))
    sc.rect("paper", 0, +1, 0.05 + GAP, (2.38, 2.64), (3.37, 3.63))   # the clock's face


def door(sc, x0, x1):
    """A door leaf on the wall z = 0 with its frame and a lever handle."""
    h = 2.13
    sc.box("door", (x0 + GAP, 0.005, 0), (x1 - GAP, h - GAP, 0.04), omit=("-z",))
    fw = 0.08
    sc.box("door_frame", (x0 - fw, 0, 0), (x0, h, 0.05), omit=("-y", "+y", "-z"))
    sc.box("door_frame", (x1, 0, 0), (x1 + fw, h, 0.05), omit=("-y", "+y", "-z"))
    sc.box("door_frame", (x0 - fw - 0.005, h, 0), (x1 + fw + 0.005, h + fw, 0.05), omit=("-z",))
    hx = x0 + 0.07
    sc.box("metal", (hx, 0.98, 0.04), (hx + 0.05, 1.08, 0.05), omit=("-z",))        # rosette
    sc.box("metal", (hx + 0.01, 1.02, 0.05 + GAP), (hx + 0.14, 1.04, 0.065))         # lever
    sc.box("metal", (x1 - 0.04, 0.35, 0.04), (x1 - 0.02, 0.45, 0.07), omit=("-z",))  # door stop


def pinboard(sc):
    """A cork pin board on the wall z = 0 with papers pinned to it."""
    x0, x1, y0, y1 = 2.8, 6.2, 1.0, 2.0
    sc.box("cork", (x0, y0, 0), (x1, y1, 0.012), omit=("-z",))
    rng = random.Random(7)
    cols, rows = 10, 3
    cw, rh = (x1 - x0) / cols, (y1 - y0) / rows
    for i in range(cols):
        for j in range(rows):
            if rng.random() < 0.2:
                continue
            portrait = rng.random() < 0.7
            w, h = (0.21, 0.297) if portrait else (0.297, 0.21)
            w, h = min(w, cw - 0.04), min(h, rh - 0.03)
            px = x0 + i * cw + 0.02 + rng.uniform(0, cw - 0.04 - w)
            py = y0 + j * rh + 0.015 + rng.uniform(0, rh - 0.03 - h)
            sc.rect("paper", 2, +1, 0.012 + GAP, (px, px + w), (py, py + h))
    # Coat hooks on a rail between the pin board and the door.
    sc.box("wood", (6.4, 1.55, 0), (7.2, 1.65, 0.02), omit=("-z",))
    for k in range(6):
        hx = 6.47 + k * 0.13
        sc.box("metal", (hx, 1.58, 0.02), (hx + 0.02, 1.60, 0.08), omit=("-z",))
        sc.box("metal", (hx + 0.003, 1.60, 0.06), (hx + 0.017, 1.63, 0.077), omit=("-y",))


# Furniture against the back wall (x = LX): z ranges.
BACK_FURNITURE = [(0.20, 1.10), (1.20, 2.10), (2.20, 3.10), (3.20, 4.10), (4.20, 5.10),
                  (5.20, 6.10)]
BOOK_COLOURS = ["book_red", "book_blue", "book_green", "book_yellow", "book_white"]


def cupboard(sc, z0, z1):
    """A low cupboard (0.9 m high, 0.45 m deep) with two doors; box files on top."""
    xf = LX - 0.45
    sc.box("cupboard", (xf, 0, z0), (LX, 0.9, z1), omit=("-y", "+x"))
    zm = 0.5 * (z0 + z1)
    for a, b in ((z0 + 0.01, zm - GAP), (zm + GAP, z1 - 0.01)):
        sc.box("cupboard_door", (xf - 0.019, 0.08, a), (xf - GAP, 0.88, b))
    for a in (zm - 0.03, zm + 0.015):
        sc.box("metal", (xf - 0.04, 0.60, a), (xf - 0.019, 0.75, a + 0.015), omit=("+x",))
    for k in range(5):
        a = z0 + 0.05 + k * 0.085
        sc.box(BOOK_COLOURS[k % 5], (xf + 0.05, 0.9, a), (xf + 0.35, 1.22, a + 0.075),
               omit=("-y",))


def bookshelf(sc, z0, z1, rng):
    """An open bookshelf, 2 m high and 0.4 m deep, five levels of books."""
    xf = LX - 0.40
    t = 0.02
    sc.box("wood", (xf, 0, z0), (LX, 2.0, z0 + t), omit=("-y", "+x"))
    sc.box("wood", (xf, 0, z1 - t), (LX, 2.0, z1), omit=("-y", "+x"))
    sc.box("wood", (xf + 0.01, 0, z0 + t), (xf + 0.01 + t, 0.06, z1 - t),
           omit=("-y", "+y", "-z", "+z"))  # kick board, recessed 1 cm
    levels = [0.06 + k * 0.38 for k in range(5)]
    for y in levels + [1.975]:   # the top board 5 mm below the sides' tops
        sc.box("wood", (xf, y, z0 + t), (LX, y + t, z1 - t), omit=("-z", "+z", "+x"))
    for y in levels:
        yb = y + t
        z = z0 + t + 0.004
        while True:
            w = rng.uniform(0.018, 0.05)
            if z + w > z1 - t - 0.004:
                break
            if rng.random() < 0.08:   # a gap on the shelf
                z += rng.uniform(0.03, 0.10)
                continue
            h = rng.uniform(0.18, 0.32)
            d = rng.uniform(0.16, 0.26)
            sc.box(rng.choice(BOOK_COLOURS), (LX - 0.02 - d, yb, z), (LX - 0.02, yb + h, z + w),
                   omit=("-y",))
            z += w + 0.002


def lights(sc):
    """Nine surface-mounted luminaires: a housing 1 mm under the ceiling, its emitting panel
    1 mm below the housing's underside."""
    for cx in (2.0, 4.5, 7.0):
        for cz in (1.2, 3.5, 5.8):
            y0 = LY - 0.10
            sc.box("luminaire", (cx - 0.62, y0, cz - 0.17), (cx + 0.62, LY - GAP, cz + 0.17),
                   omit=("+y",))
            sc.rect("lamp", 1, -1, y0 - GAP, (cx - 0.60, cx + 0.60), (cz - 0.15, cz + 0.15))


def misc(sc):
    """A waste bin by the teacher's desk and one by the door."""
    for (x, z) in ((1.95, 2.35), (6.30, 0.30)):
        sc.box("bin", (x - 0.14, 0, z - 0.14), (x + 0.14, 0.35, z + 0.14), omit=("-y",))


DESK_X = [2.9, 4.0, 5.1, 6.2, 7.3]          # desk centres, front to back
DESK_Z = [0.85, 1.60, 3.10, 3.85, 5.35, 6.10]  # pairs of desks with aisles between
DOOR_X = (7.45, 8.35)


def build():
    sc = Scene()
    shell(sc)
    radiators(sc)
    skirting(sc, (DOOR_X[0] - 0.08, DOOR_X[1] + 0.08))
    for x in DESK_X:
        for z in DESK_Z:
            desk(sc, x, z)
            chair(sc, x + 0.50, z)
    teacher(sc)
    blackboard(sc)
    door(sc, *DOOR_X)
    pinboard(sc)
    rng = random.Random(1999)
    for k, (z0, z1) in enumerate(BACK_FURNITURE):
        if k in (0, len(BACK_FURNITURE) - 1):
            bookshelf(sc, z0, z1, rng)
        else:
            cupboard(sc, z0, z1)
    lights(sc)
    misc(sc)
    return sc


# ---------------------------------------------------------------------------------------------
# Checks.

def check(sc):
    problems = []
    # 1. No two faces coplanar (within 0.5 mm) and overlapping with positive area.
    buckets = {}
    for i, f in enumerate(sc.faces):
        buckets.setdefault((f[1], round(f[3] * 2000)), []).append(i)
    for (axis, key), idx in buckets.items():
        cand = idx + [j for k in (key - 1, key + 1) for j in buckets.get((axis, k), [])]
        for i in idx:
            fi = sc.faces[i]
            for j in cand:
                if j <= i and j in idx:
                    continue
                fj = sc.faces[j]
                if abs(fi[3] - fj[3]) >= 0.0005:
                    continue
                if overlap(fi[4], fj[4]) > 1e-6 and overlap(fi[5], fj[5]) > 1e-6:
                    problems.append(f"coplanar overlap: {fi} and {fj}")
    # 2. No two boxes interpenetrate.
    boxes = sorted(sc.boxes, key=lambda b: b[1][0])
    for i, (ni, lo, hi) in enumerate(boxes):
        for nj, lo2, hi2 in boxes[i + 1:]:
            if lo2[0] >= hi[0] - 1e-6:
                break
            if all(min(hi[a], hi2[a]) - max(lo[a], lo2[a]) > 1e-6 for a in range(3)):
                problems.append(f"boxes intersect: {ni} {lo} {hi} and {nj} {lo2} {hi2}")
    # 3. Everything inside the room (or inside a window niche).
    for f in sc.faces:
        for p in Scene.corners(f):
            inside = all(-1e-9 <= p[a] <= (LX, LY, LZ)[a] + 1e-9 for a in range(3))
            in_niche = any(a - 1e-9 <= p[0] <= b + 1e-9 for a, b in WINDOWS) and \
                WIN_Y0 - 1e-9 <= p[1] <= WIN_Y1 + 1e-9 and LZ <= p[2] <= LZ + NICHE + 1e-9
            if not (inside or in_niche):
                problems.append(f"outside the room: {f}")
                break
    # 4. Within a material (one OBJ group, one mesh), no edge is shared by more than two faces
    #    or twice in the same direction (OpenMesh could not connect such faces).
    edges = {}
    for f in sc.faces:
        pts = Scene.corners(f)
        for k in range(4):
            edges.setdefault((f[0], pts[k], pts[(k + 1) % 4]), []).append(f)
    for (m, p, q), fs in edges.items():
        back = edges.get((m, q, p), [])
        if len(fs) > 1 or len(fs) + len(back) > 2:
            if len(fs) > 1 or p < q:
                problems.append(f"non-manifold edge {p}-{q} in {m}: {fs + back}")
    if problems:
        sys.exit("\n".join(problems[:20]) + f"\n{len(problems)} problem(s)")


# ---------------------------------------------------------------------------------------------
# Output.

def fmt(v):
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def write_obj(sc, path):
    groups = {}
    for f in sc.faces:
        groups.setdefault(f[0], []).append(f)
    vidx, verts, lines = {}, [], []
    for name in sorted(groups):
        lines.append(f"g {name}")
        for f in groups[name]:
            ids = []
            for p in Scene.corners(f):
                key = tuple(fmt(c) for c in p)
                if key not in vidx:
                    verts.append(key)
                    vidx[key] = len(verts)
                ids.append(str(vidx[key]))
            lines.append("f " + " ".join(ids))
    with open(path, "w", newline="\n") as out:
        out.write(f"# Generated by: {COMMAND}\n")
        out.write("# The relrad classroom example (see classroom.json): metres, y up; groups named "
                  "by material;\n# quads, counter-clockwise seen from their front side "
                  f"(into the room for the shell, out of the furniture).\n")
        out.write(f"# {len(sc.faces)} polygons, {len(verts)} vertices.\n")
        for v in verts:
            out.write("v " + " ".join(v) + "\n")
        out.write("\n".join(lines) + "\n")
    return groups


def srgb(r, g, b):
    return {"type": "srgb", "rgb": [r, g, b], "extend": "clamp"}


# Linear-sRGB albedos of the classroom's surfaces (typical measured values of such materials).
REFLECTANCES = {
    "wall":          (0.70, 0.68, 0.62, "off-white emulsion paint"),
    "ceiling":       (0.80, 0.80, 0.78, "white acoustic ceiling"),
    "floor":         (0.30, 0.25, 0.18, "warm grey-brown linoleum"),
    "skirting":      (0.08, 0.08, 0.08, "black rubber skirting"),
    "blackboard":    (0.035, 0.055, 0.045, "dark green slate board"),
    "board_frame":   (0.45, 0.45, 0.46, "anodised aluminium"),
    "sponge":        (0.55, 0.45, 0.08, "yellow sponge"),
    "clock":         (0.05, 0.05, 0.05, "black plastic"),
    "desk_top":      (0.55, 0.38, 0.22, "beech laminate"),
    "desk_panel":    (0.45, 0.42, 0.36, "grey-beige melamine"),
    "metal":         (0.22, 0.23, 0.25, "grey powder-coated steel"),
    "chair_seat":    (0.06, 0.14, 0.38, "blue polypropylene"),
    "teacher_desk":  (0.32, 0.20, 0.11, "dark oak veneer"),
    "teacher_chair": (0.10, 0.10, 0.11, "black upholstery"),
    "monitor":       (0.04, 0.04, 0.04, "black plastic"),
    "screen":        (0.02, 0.02, 0.025, "switched-off LCD"),
    "paper":         (0.78, 0.78, 0.74, "white paper"),
    "door":          (0.45, 0.29, 0.15, "wood-veneer door"),
    "door_frame":    (0.72, 0.72, 0.70, "white gloss paint"),
    "window_frame":  (0.74, 0.74, 0.72, "white uPVC"),
    "sill":          (0.52, 0.50, 0.46, "light grey stone"),
    "radiator":      (0.72, 0.72, 0.70, "white enamel"),
    "cupboard":      (0.62, 0.60, 0.55, "light grey melamine"),
    "cupboard_door": (0.30, 0.45, 0.42, "sage green laminate"),
    "wood":          (0.50, 0.35, 0.20, "pine"),
    "cork":          (0.42, 0.28, 0.15, "cork"),
    "bin":           (0.10, 0.25, 0.12, "green plastic"),
    "luminaire":     (0.78, 0.78, 0.78, "white powder-coated housing"),
    "book_red":      (0.42, 0.06, 0.05, "book covers"),
    "book_blue":     (0.05, 0.11, 0.32, "book covers"),
    "book_green":    (0.07, 0.25, 0.09, "book covers"),
    "book_yellow":   (0.62, 0.47, 0.09, "book covers"),
    "book_white":    (0.62, 0.60, 0.52, "book covers"),
}


def write_json(sc, groups, path, polygons):
    names = sorted(groups)
    unknown = [n for n in names if n not in REFLECTANCES and n not in ("lamp", "window")]
    if unknown:
        sys.exit(f"no material for groups {unknown}")
    L = []
    L.append(f"// Generated by: {COMMAND}")
    L.append("// A classroom of about RenderPark's classroom size (9 m x 7 m x 3 m, y up), lit by nine")
    L.append("// 4000 K ceiling panels and by daylight through four windows on the wall z = 7 (the")
    L.append(f"// pupils' left). Geometry in classroom.obj: {polygons} quads, groups named by material.")
    L.append("// All surfaces diffuse; reflectances are smooth spectra of linear-sRGB albedos, held")
    L.append("// constant outside 360-830 nm. The observer of run.sh flies towards the blackboard")
    L.append("// (-x) at up to 0.5c.")
    L.append("{")
    L.append('  "format_version": 1,')
    L.append('  "description": "Classroom 9 x 7 x 3 m: 30 desks and chairs, 9 luminaires (4000 K), '
             '4 windows (6500 K sky)",')
    L.append('  "wavelengths": {"max_beta": 0.5, "bins": 32},')
    L.append('  "meshing": {"patch_count": 40000},')
    L.append("  // The accuracy of the README's classroom table (0.043 against the path-traced reference")
    L.append("  // in about 30 s on 2 cores): one subdivision round of up to three splits, the light")
    L.append("  // sources' links finer than the interreflections', small receivers' links coarser.")
    L.append('  "solver": {"link_threshold": 0.03, "emitter_link_threshold": 0.009, "refine_rounds": 1,')
    L.append('             "refine_jump": 0.15, "split_levels": 3, "area_weighted_links": true},')
    L.append('  "spectra": {')
    L.append("    // Luminaire panels: a 4000 K blackbody at 3500 cd/m^2 (1.2 m x 0.3 m each, about")
    L.append("    // 4000 lm). Windows: overcast sky, a 6500 K blackbody at 3000 cd/m^2. Both are")
    L.append("    // defined at every wavelength a Doppler shift brings into view.")
    L.append('    "lamp": {"type": "blackbody", "temperature_k": 4000, "luminance_cd_m2": 3500},')
    L.append('    "sky":  {"type": "blackbody", "temperature_k": 6500, "luminance_cd_m2": 3000},')
    items = [n for n in names if n in REFLECTANCES]
    w = max(len(n) for n in items) + 3
    for k, n in enumerate(items):
        r, g, b, what = REFLECTANCES[n]
        s = json.dumps(srgb(r, g, b))
        comma = "," if k + 1 < len(items) else ""
        L.append(f'    {json.dumps(n) + ":":<{w}} {s}{comma}  // {what}')
    L.append("  },")
    L.append('  "materials": {')
    mats = [(n, json.dumps({"reflectance": n})) for n in items]
    mats.append(("lamp", json.dumps({"reflectance": 0.8, "emission": "lamp"})))
    mats.append(("window", json.dumps({"reflectance": 0.08, "emission": "sky"})))
    for k, (n, m) in enumerate(mats):
        comma = "," if k + 1 < len(mats) else ""
        L.append(f'    {json.dumps(n) + ":":<{w}} {m}{comma}')
    L.append("  },")
    L.append('  "shapes": [')
    L.append('    {"type": "mesh", "name": "classroom", "file": "classroom.obj",')
    L.append('     "materials": {')
    for k, n in enumerate(names):
        comma = "," if k + 1 < len(names) else ""
        L.append(f'       {json.dumps(n)}: {json.dumps(n)}{comma}')
    L.append("     }}")
    L.append("  ]")
    L.append("}")
    with open(path, "w", newline="\n") as out:
        out.write("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)),
                    help="folder to write classroom.obj and classroom.json to")
    args = ap.parse_args()
    sc = build()
    check(sc)
    groups = write_obj(sc, os.path.join(args.out, "classroom.obj"))
    write_json(sc, groups, os.path.join(args.out, "classroom.json"), len(sc.faces))
    counts = ", ".join(f"{n} {len(groups[n])}" for n in sorted(groups))
    print(f"classroom: {len(sc.faces)} polygons (quads), {len(sc.boxes)} boxes, "
          f"{len(groups)} materials; wrote {args.out}/classroom.obj and classroom.json")
    print(f"  per group: {counts}")


if __name__ == "__main__":
    main()
