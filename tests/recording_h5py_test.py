#!/usr/bin/env python3
"""A session recording read without microsim, as an analyst would (docs/FORMATS.md).

Usage: recording_h5py_test.py MICROSIM_BINARY SCENARIO

1. `microsim run --record` writes a file that h5py opens: the /ticks and /events
   columns and the root attributes that docs/FORMATS.md lists, one continuous time
   base, the scenario as loaded.
2. A tick whose recorded force is changed in a copy makes `microsim replay` say the
   replay differs (exit 1), and name the tick.
3. A copy with the format attribute changed is refused with exit 2.

Uses Debian's python3-h5py and numpy. Prints one line per check.
"""
import json
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

MICROSIM, SCENARIO = sys.argv[1], sys.argv[2]
TICK_COLUMNS = ["tick", "time_ns", "dt_ns", "period_error_ns", "work_ns", "device_sequence", "device_mm",
                "device_velocity_mm_s", "device_orientation_wxyz", "tool_mm", "force_n", "cut_centre_mm",
                "cut_radius_mm", "cut_sequence", "buttons", "read_status", "fault", "tissue", "flags",
                "events", "tool"]
META = ["format", "format_version", "software_version", "trainee", "started_utc", "scenario_path", "scenario_json",
        "config_dir", "tissues_path", "tissues_json", "instruments_path", "instruments_json", "tf_path", "tf_json", "device", "device_name",
        "device_config_path", "device_config_json", "max_force_n", "max_stiffness_n_per_mm", "volume", "dims",
        "spacing_mm", "initial_llo_checksum", "period_ns", "start_monotonic_ns", "branched_from", "branched_at_s"]
SUMMARY = ["ticks", "recorded_ticks", "dropped_ticks", "final_llo_checksum", "seconds", "score",
           "tumour_removed_fraction", "healthy_removed_mm3", "approach_removed_mm3", "edits_sent", "ended_utc"]
failed = 0


def check(ok, what):
    global failed
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failed += 1


def microsim(*args):
    return subprocess.run([MICROSIM, *args], capture_output=True, text=True)


with tempfile.TemporaryDirectory() as d:
    rec = d + "/s.h5"
    r = microsim("run", "--headless", "--seconds", "4", "--realtime", "off", "--quiet", "--trainee", "analyst-1",
                 "--results", d + "/r.sqlite", "--record", rec, "--scenario", SCENARIO)
    check(r.returncode == 0, "run --record exits 0: " + r.stderr.strip()[-200:])
    with h5py.File(rec, "r") as f:
        ticks, events = f["ticks"], f["events"]
        check(list(ticks.dtype.names) == TICK_COLUMNS, "/ticks has the documented columns")
        check(ticks.chunks is not None and ticks.compression == "gzip", "/ticks is chunked and compressed")
        check([n for n in META + SUMMARY if n not in f.attrs] == [], "the root has every documented attribute")
        check(f.attrs["format"] == "microsim-session" and f.attrs["format_version"] == 2, "format and version")
        check(f.attrs["trainee"] == "analyst-1", "the trainee's id")
        check(json.loads(f.attrs["scenario_json"])["name"] == "craniotomy on the phantom", "the scenario as loaded, as JSON")
        t = ticks["time_ns"]
        check(len(t) == f.attrs["recorded_ticks"] and np.all(np.diff(t) > 0), "one increasing time base")
        check(np.array_equal(ticks["tick"], np.arange(len(t))), "every tick, none dropped")
        check(abs(np.median(ticks["dt_ns"]) - f.attrs["period_ns"]) < 50000, "dt_ns is the measured period")
        check(ticks["device_mm"].shape == (len(t), 3), "positions are 3-vectors")
        kinds = [k.decode() for k in events["kind"]]
        check(kinds[0] == "start" and kinds[-1] == "end", "events start and end: %s" % kinds)
        cut_rows = np.nonzero(ticks["flags"] & 4)[0]
        check(len(cut_rows) > 0, "the cuts sent are recorded (%d)" % len(cut_rows))

    tampered = d + "/tampered.h5"
    shutil.copy(rec, tampered)
    with h5py.File(tampered, "r+") as f:
        row = int(cut_rows[len(cut_rows) // 2])
        tick = f["ticks"][row]
        tick["force_n"][2] += 0.5
        f["ticks"][row] = tick
    r = microsim("replay", tampered, "--headless", "--json")
    out = json.loads(r.stdout) if r.stdout.strip().startswith("{") else {}
    check(r.returncode == 1 and out.get("match") is False, "a changed tick makes the replay differ (exit %d)" % r.returncode)
    check(out.get("first_difference_tick") == row, "and names the tick: %s" % out.get("first_difference_tick"))

    foreign = d + "/foreign.h5"
    shutil.copy(rec, foreign)
    with h5py.File(foreign, "r+") as f:
        f.attrs.modify("format", "something-else")
    r = microsim("replay", foreign, "--headless")
    check(r.returncode == 2 and "format" in r.stderr and foreign in r.stderr, "another format is refused: " + r.stderr.strip())

print("%d failed" % failed)
sys.exit(1 if failed else 0)
