#!/usr/bin/python3
"""Writes config/probe/craniotomy_ch2.json: the scripted craniotomy on ch2, made the way a
surgeon opens the head over a tumour (the tumour of config/scenarios/craniotomy.json, at
(120, 130, 122) mm with a 10 mm radius), along the microscope's axis (azimuth 20, elevation
70 degrees) leant 12 degrees to the right of its picture, as every instrument's shaft
is held: a cylinder about that axis through the tumour, so the shafts run down it:

1. the bone window, with the drill (tool 0, a 6 mm cutting burr): a disc of WINDOW_MM
   diameter taken down in layers of LAYER_MM, each a raster of passes LINE_MM apart, from
   the scalp to the bone's end. Measured along the axis from the tumour's centre on the
   scenario's labels (`microsim labels`): the scalp at 35 mm, the skull from 24 mm to
   12.5 mm, then brain, the tumour from 10 mm;
2. the tumour, with the aspirator (tool 1): rings that hollow it out from the top down.

The simulated hand holds each waypoint through a fingertip grip ("hand"), so a waypoint
below the tissue's surface presses with the grip's force and the burr goes down as fast
as the bone wears (Archard's law): each layer's waypoints lie PRESS_MM under the layer,
and the passes are slow enough (BONE_SPEED) for the burr to keep up.

Run it again after changing a figure; the JSON it writes is committed.
"""
import json
import math
import os

CENTRE = (120.0, 130.0, 122.0)          # the tumour's centre
AZIMUTH, ELEVATION = 20.0, 70.0         # the microscope's, in the scenario
WINDOW_MM = 16.0                        # the bone window's diameter
LINE_MM = 4.0                           # raster pass spacing (a 6 mm burr)
LAYER_MM = 3.25
PRESS_MM = 1.5                          # how far under the layer the hand aims
BURR_R, SUCKER_R = 3.0, 1.5             # the tools' tip radii (the scenario's)
SCALP_S, BONE_END_S = 35.0, 12.0        # along the axis from the tumour's centre [mm]: the last layer reaches the inner table on the axis (it leans: 2 mm off the axis it reaches 10.3 mm)
TUMOUR_TOP_S, TUMOUR_R = 10.0, 10.0
FAST, BONE_SPEED, SUCK_SPEED = 30.0, 6.0, 10.0  # mm/s: in air, drilling, aspirating


LEAN = 12.0  # degrees: the shafts lean off the microscope's axis to its picture's right


def frame():
    """The approach's axis (the instruments' shafts: the microscope's axis leant LEAN
    degrees to the right, as rt/sim/simulator.cpp's toolsInto holds them) and two
    directions across it."""
    az, el = math.radians(AZIMUTH), math.radians(ELEVATION)
    m = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))  # towards the eye
    f = (-m[0], -m[1], -m[2])
    right = (f[1], -f[0], 0.0)  # f x (0, 0, 1)
    n = math.hypot(right[0], right[1])
    right = (right[0] / n, right[1] / n, 0.0)
    lean = math.radians(LEAN)
    a = tuple(m[k] * math.cos(lean) + right[k] * math.sin(lean) for k in range(3))
    n = math.sqrt(sum(x * x for x in a))
    a = tuple(x / n for x in a)
    u = (a[2], 0.0, -a[0])  # a x (0, 1, 0), normalised
    n = math.hypot(u[0], u[2])
    u = (u[0] / n, 0.0, u[2] / n)
    v = (a[1] * u[2] - a[2] * u[1], a[2] * u[0] - a[0] * u[2], a[0] * u[1] - a[1] * u[0])
    return a, u, v


A, U, V = frame()


def at(s, du, dv):
    """The point s along the axis from the tumour's centre, du and dv across it."""
    return [round(CENTRE[k] + s * A[k] + du * U[k] + dv * V[k], 2) for k in range(3)]


def point(p, speed, cut, dwell=0.0, tool=None):
    w = {"position_mm": p, "speed_mm_s": speed}
    if cut:
        w["cut"] = True
    if dwell:
        w["dwell_s"] = dwell
    if tool is not None:
        w["tool"] = tool
    return w


def raster(s, diameter, speed, flip, shift=0.0):
    """Passes across a disc at s, alternating direction (a boustrophedon); shift moves
    the lines across by that fraction of their spacing."""
    r = diameter / 2.0
    out = []
    n = int(diameter // LINE_MM) + 1
    for k in range(n):
        dv = -r + (k + 0.5 + shift) * diameter / n
        if abs(dv) > r:
            continue
        half = math.sqrt(max(r * r - dv * dv, 0.0))
        us = (-half, half) if (k % 2 == 0) != flip else (half, -half)
        for du in us:
            out.append(point(at(s, du, dv), speed, True))
    return out


def ring(s, radius, speed, steps=12):
    return [point(at(s, radius * math.cos(2 * math.pi * i / steps), radius * math.sin(2 * math.pi * i / steps)),
                  speed, True) for i in range(steps + 1)]


def waypoints():
    w = [point(at(70, 0, 0), FAST, False, tool=0),
         point(at(SCALP_S + BURR_R + 2, -WINDOW_MM / 2, 0), FAST, False, 0.3)]
    # The drill: each layer's burr bottom from just under the scalp to the bone's end.
    bottom, flip = SCALP_S - LAYER_MM, False
    while bottom >= BONE_END_S - 0.01:
        w += raster(bottom + BURR_R - PRESS_MM, WINDOW_MM, BONE_SPEED, flip)
        bottom -= LAYER_MM
        flip = not flip
    # The window's floor once more between the last layer's lines, as a surgeon smooths
    # it: the ridges a 6 mm burr leaves between passes would catch the sucker's shaft.
    w += raster(bottom + LAYER_MM + BURR_R - PRESS_MM, WINDOW_MM, BONE_SPEED, flip, shift=0.5)
    # Lift out of the window, take up the aspirator, and go down its middle.
    w.append(point(at(bottom + 2 * LAYER_MM + BURR_R + 4, 0, 0), FAST, False))
    w.append(point(at(TUMOUR_TOP_S + SUCKER_R + 2, 0, 0), FAST, False, 0.3, tool=1))
    # Through the brain left under the bone to the tumour's top, slowly: the aspirator
    # takes soft tissue as fast as its suction does, whatever the hand presses.
    w.append(point(at(TUMOUR_TOP_S - 1.0, 0, 0), 2.0, True, 0.5))
    s = TUMOUR_TOP_S - 1.0
    while s >= -6.0:  # the tumour, hollowed out ring by ring
        # Within this reach the sucker's shaft (1.5 mm) stays clear of the window's wall.
        reach = min(math.sqrt(max(TUMOUR_R ** 2 - s ** 2, 1.0)) - SUCKER_R - 1.0, 5.5)
        for r in (1.5, max(reach, 1.5)):
            w += ring(s + SUCKER_R - PRESS_MM, r, SUCK_SPEED)
        s -= 2.0
    # Back to the axis at the last ring's depth, then out the way it came in, up the
    # window's axis with the suction on (the tumour's roof over the cavity is soft: the
    # sucker takes what is in its way), clear of the head before moving aside.
    w.append(point(at(s + 2.0 + SUCKER_R - PRESS_MM, 0, 0), SUCK_SPEED, True))
    w.append(point(at(30, 0, 0), SUCK_SPEED, True))
    w.append(point(at(80, 0, 0), FAST, False))
    w.append(point([175, 130, 220], FAST, False))
    return w


def write_probe(pts, name):
    """Writes the waypoints as config/probe/NAME with the scripts' device and hand, and
    says how long and how far."""
    here = os.path.dirname(os.path.abspath(__file__))
    out = os.path.join(here, "..", "config", "probe", name)
    with open(out, "w") as f:
        f.write("{\n")
        f.write('  "$schema": "../schema/probe.schema.json",\n')
        f.write('  "max_force_n": 4.0,\n  "max_stiffness_n_per_mm": 3.0,\n')
        f.write('  "hand": {"mass_kg": 0.2, "stiffness_n_per_mm": 0.5, "damping_n_s_per_mm": 0.005},\n')
        f.write('  "waypoints": [\n')
        f.write(",\n".join("    " + json.dumps(p) for p in pts))
        f.write("\n  ]\n}\n")
    length, t = 0.0, 0.0
    for a, b in zip(pts, pts[1:]):
        d = math.dist(a["position_mm"], b["position_mm"])
        length += d
        t += d / b["speed_mm_s"] + b.get("dwell_s", 0.0)
    print(f"{out}: {len(pts)} waypoints, {length:.0f} mm, {t:.0f} s")


def main():
    write_probe(waypoints(), "craniotomy_ch2.json")


if __name__ == "__main__":
    main()
