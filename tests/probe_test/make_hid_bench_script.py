#!/usr/bin/env python3
"""Writes a umockdev script (hidraw) of the generic force probe (config/devices/
generic_force_probe.json: report 1, int32 x/y/z in micrometres, a buttons byte) as an
integrator moved it on the bench, at 100 reports a second, on the timeline of
tests/probe_test/hid.bench.json: still with the cut and clutch buttons pressed in turn
(1 s), then for each of +x, +y, +z a 40 mm move out and back in quarters of 3 s
(rest, move, hold, back), then a sweep to each face of the config's workspace and back
(3 s), then still. Usage: make_hid_bench_script.py OUT"""
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'umockdev'))
from make_script import caret  # noqa: E402  (umockdev's script encoding)

PERIOD_S = 0.01
CENTRE = (100.0, 110.0, 100.0)   # the config's workspace centre [mm]
BOX = ((0.0, 0.0, 0.0), (200.0, 220.0, 200.0))
TRAVEL = 40.0
REPORTS_S, AXIS_S, SWEEP_S, TAIL_S = 1.0, 3.0, 3.0, 3.0


def smooth(u):
    u = min(max(u, 0.0), 1.0)
    return u * u * (3 - 2 * u)


def mix(a, b, u):
    return tuple(x + (y - x) * u for x, y in zip(a, b))


def at(t):
    """Where the hand holds the handle at t [s], and the buttons."""
    if t < REPORTS_S:
        u = t / REPORTS_S
        b = 1 if 0.125 < u < 0.375 else 2 if 0.625 < u < 0.875 else 0
        return CENTRE, b
    t -= REPORTS_S
    if t < 3 * AXIS_S:
        a, tt = int(t // AXIS_S), t % AXIS_S
        q = AXIS_S / 4
        out = list(CENTRE)
        out[a] += TRAVEL
        out = tuple(out)
        if tt < q:
            return CENTRE, 0
        if tt < 2 * q:
            return mix(CENTRE, out, smooth((tt - q) / q)), 0
        if tt < 3 * q:
            return out, 0
        return mix(out, CENTRE, smooth((tt - 3 * q) / q)), 0
    t -= 3 * AXIS_S
    if t < SWEEP_S:
        leg = SWEEP_S / 12
        k = min(int(t // leg), 11)
        axis, outward = k // 4, (k // 2) % 2
        face = list(CENTRE)
        face[axis] = BOX[1][axis] if outward == 0 else BOX[0][axis]
        u = smooth((t - k * leg) / leg)
        return (mix(CENTRE, tuple(face), u) if k % 2 == 0 else mix(tuple(face), CENTRE, u)), 0
    return CENTRE, 0


with open(sys.argv[1], 'wb') as f:
    n = int((REPORTS_S + 3 * AXIS_S + SWEEP_S + TAIL_S) / PERIOD_S)
    for i in range(n):
        (x, y, z), b = at(i * PERIOD_S)
        report = struct.pack('<BiiiBBB', 1, round(x * 1000), round(y * 1000), round(z * 1000), b, 0, 0)
        f.write(b'r 10 ' + caret(report) + b'\n')
