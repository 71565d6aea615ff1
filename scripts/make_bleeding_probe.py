#!/usr/bin/python3
"""Writes config/probe/bleeding_ch2.json: a scripted session on ch2 (the craniotomy
scenario, config/scenarios/craniotomy.json) that cuts the vessel, lets it bleed,
suctions the field and coagulates the cut, as docs/BENCHMARKS.md and the simulator's
tests measure it.

A burr hole is drilled parallel to the craniotomy's axis (the instruments' shafts, as
scripts/make_craniotomy_probe.py holds them) where that axis, moved 14 mm along U and
0.8 mm along V, crosses the vessel: measured on the scenario's labels (`microsim
labels`), along it the scalp starts 31.3 mm above the tumour's centre, the skull runs
from 19.3 to 7.4 mm, then brain, and the vessel from 5.2 to 3.0 mm. So:

1. the drill (tool 0, a 6 mm burr) down the hole, slowly through the bone (the hand
   leads the burr by PRESS_MM), a ring at the inner table to widen the burr's exit,
   then through the brain into the vessel;
2. out of the way for BLEED_S while the cut bleeds and the hole fills;
3. the aspirator (tool 1) down the hole, suction on, to the floor;
4. the bipolar (tool 2) on each stump the burr left where the vessel leaves the hole
   (3 mm from the hole's axis along the vessel), the pedal held COAG_S on each: one of
   them is the bleeding end;
5. the aspirator again: held above the floor while the irrigation pedal rinses the hole
   for RINSE_S, then down to the floor to take up the rinse and what blood is left, and
   out.

Run it again after changing a figure; the JSON it writes is committed.
"""
import math

import make_craniotomy_probe as crani

A, U, V = crani.A, crani.U, crani.V
DU, DV = 14.0, 0.8                       # the hole's axis across the craniotomy's
BURR_R, SUCKER_R, BIPOLAR_R = 3.0, 1.5, 1.0
PRESS_MM = 1.5
VESSEL_S = 4.1                           # where the axis meets the vessel's centreline
# The vessel's direction there: from (134, 116, 130) to (131, 150, 110) (the scenario's path).
VESSEL_DIR = (-3.0, 34.0, -20.0)
BLEED_S, SUCK_S, COAG_S, RINSE_S = 2.0, 2.5, 2.2, 1.0
REAM_MM, REAM_STEPS = 1.2, 8
FAST = 30.0


def at(s, du=0.0, dv=0.0):
    return crani.at(s, DU + du, DV + dv)


def point(p, speed, cut=False, dwell=0.0, tool=None):
    return crani.point(p, speed, cut, dwell, tool)


def waypoints():
    n = math.sqrt(sum(x * x for x in VESSEL_DIR))
    d = [x / n for x in VESSEL_DIR]
    c = at(VESSEL_S)
    w = [point(at(70), FAST, tool=0), point(at(34), FAST, dwell=0.3)]
    # The drill: the scalp quickly, the bone slowly, the brain and the vessel.
    w.append(point(at(20.0 + BURR_R - PRESS_MM), 3.0, True))
    w.append(point(at(7.4 + BURR_R - PRESS_MM), 1.2, True))
    # Through the inner table the burr breaks out with its tip: the exit is narrower than
    # the burr, a lip the other instruments' tips would catch under. A ring REAM_MM off
    # the axis takes it back to the burr's width.
    for k in range(REAM_STEPS + 1):
        a = 2.0 * math.pi * k / REAM_STEPS
        w.append(point(at(7.4 + BURR_R - PRESS_MM, REAM_MM * math.cos(a), REAM_MM * math.sin(a)), 3.0, True))
    w.append(point(at(VESSEL_S - 1.0 + BURR_R - PRESS_MM), 1.5, True, 0.5))
    # Out of the hole's floor: it bleeds.
    w.append(point(at(22.0), 10.0, False, BLEED_S))
    # The aspirator to the floor, suction on.
    w.append(point(at(16.0), FAST, False, 0.2, tool=1))
    w.append(point(at(VESSEL_S + SUCKER_R - 0.5), 8.0, True, SUCK_S))
    # The bipolar on each stump, pedal down.
    w.append(point(at(16.0), FAST, False, 0.2, tool=2))
    for sign in (1.0, -1.0):
        stump = [c[k] + sign * (BURR_R - 0.5) * d[k] for k in range(3)]
        w.append(point([round(x, 2) for x in stump], 8.0, False, 0.1))
        w.append(point([round(x, 2) for x in stump], 8.0, True, COAG_S))
    # The aspirator again: a rinse first, then the floor, and out.
    w.append(point(at(16.0), FAST, False, 0.2, tool=1))
    rinse = point(at(16.0), FAST, False, RINSE_S)
    rinse["irrigate"] = True
    w.append(rinse)
    w.append(point(at(VESSEL_S + SUCKER_R - 0.5), 8.0, True, SUCK_S))
    w.append(point(at(40.0), FAST, False))
    w.append(point(at(70.0), FAST, False))
    return w


def main():
    crani.write_probe(waypoints(), "bleeding_ch2.json")


if __name__ == "__main__":
    main()
