#!/usr/bin/python3
"""Writes config/probe/craniotomy_ch2.json: the scripted craniotomy on ch2, made the way a
surgeon opens the head over a tumour (the tumour of config/scenarios/craniotomy.json, at
(120, 130, 122) mm with a 10 mm radius):

1. the bone window: a disc of WINDOW_MM diameter over the tumour, skin and skull taken
   down in layers of LAYER_MM by a raster of passes LINE_MM apart (at this point on ch2
   the scalp is at z = 161 mm, the bone ends at z = 140 mm and the brain begins);
2. the dura: one narrower layer just under the bone;
3. the way down: a corticotomy of CORRIDOR_MM to the tumour's top (z = 132 mm);
4. the tumour: rings that hollow it out from the top down.

Run it again after changing a figure; the JSON it writes is committed.
"""
import json
import math
import os

CENTRE = (120.0, 130.0)
WINDOW_MM = 24.0      # the bone window's diameter (2-3 cm)
LINE_MM = 2.8         # raster pass spacing (the tool is a 2 mm-radius ball)
LAYER_MM = 3.5
SCALP_Z, BONE_END_Z = 161.0, 142.0
DURA_Z = 139.5
CORRIDOR_MM = 10.0
TUMOUR_TOP_Z, TUMOUR_Z, TUMOUR_R = 132.0, 122.0, 10.0
FAST, CUT = 30.0, 30.0  # mm/s: moving in air, cutting


def point(x, y, z, speed, cut, dwell=0.0):
    w = {"position_mm": [round(x, 2), round(y, 2), round(z, 2)], "speed_mm_s": speed}
    if cut:
        w["cut"] = True
    if dwell:
        w["dwell_s"] = dwell
    return w


def raster(z, diameter, speed, flip):
    """Passes along x across a disc, alternating direction (a boustrophedon)."""
    r = diameter / 2.0
    out = []
    n = int(diameter // LINE_MM) + 1
    for k in range(n):
        dy = -r + (k + 0.5) * diameter / n
        half = math.sqrt(max(r * r - dy * dy, 0.0))
        xs = (-half, half) if (k % 2 == 0) != flip else (half, -half)
        for dx in xs:
            out.append(point(CENTRE[0] + dx, CENTRE[1] + dy, z, speed, True))
    return out


def ring(z, radius, speed, steps=12):
    return [point(CENTRE[0] + radius * math.cos(2 * math.pi * i / steps),
                  CENTRE[1] + radius * math.sin(2 * math.pi * i / steps), z, speed, True)
            for i in range(steps + 1)]


def waypoints():
    w = [point(CENTRE[0], CENTRE[1], 190, FAST, False),
         point(CENTRE[0] - WINDOW_MM / 2, CENTRE[1], SCALP_Z + 2, FAST, False, 0.3)]
    z, flip = SCALP_Z - 1.0, False
    while z > BONE_END_Z - 0.5:                 # skin, then skull
        w += raster(z, WINDOW_MM, CUT, flip)
        z -= LAYER_MM
        flip = not flip
    w += raster(DURA_Z, WINDOW_MM - 6.0, CUT, flip)  # the dura, inside the bone edge
    z = DURA_Z - LAYER_MM
    while z > TUMOUR_TOP_Z - 0.5:               # through the cortex to the tumour
        w += raster(z, CORRIDOR_MM, CUT * 0.6, flip)
        z -= LAYER_MM
        flip = not flip
    z = TUMOUR_TOP_Z - 2.0
    while z >= TUMOUR_Z - 6.0:                  # the tumour, hollowed out ring by ring
        reach = math.sqrt(max(TUMOUR_R ** 2 - (z - TUMOUR_Z) ** 2, 1.0)) - 3.0
        for r in (3.0, max(reach, 3.0)):
            w += ring(z, r, 10.0)
        z -= 3.0
    w.append(point(CENTRE[0], CENTRE[1], 150, FAST, False))
    w.append(point(175, 130, 200, FAST, False))
    return w


def main():
    doc = {"$schema": "../schema/probe.schema.json", "max_force_n": 4.0, "max_stiffness_n_per_mm": 3.0,
           "waypoints": waypoints()}
    here = os.path.dirname(os.path.abspath(__file__))
    out = os.path.join(here, "..", "config", "probe", "craniotomy_ch2.json")
    with open(out, "w") as f:
        f.write("{\n")
        f.write('  "$schema": "../schema/probe.schema.json",\n')
        f.write('  "max_force_n": 4.0,\n  "max_stiffness_n_per_mm": 3.0,\n  "waypoints": [\n')
        f.write(",\n".join("    " + json.dumps(p) for p in doc["waypoints"]))
        f.write("\n  ]\n}\n")
    length, t = 0.0, 0.0
    pts = doc["waypoints"]
    for a, b in zip(pts, pts[1:]):
        d = math.dist(a["position_mm"], b["position_mm"])
        length += d
        t += d / b["speed_mm_s"] + b.get("dwell_s", 0.0)
    print(f"{out}: {len(pts)} waypoints, {length:.0f} mm, {t:.0f} s")


if __name__ == "__main__":
    main()
