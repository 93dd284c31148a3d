#!/usr/bin/env python3
"""A TEST DOUBLE of the vantage CLI for tests/scripts/test_montecarlo.py: it answers the calls
scripts/montecarlo.py makes (--version, scenario generate, plan, sim) with small canned files
so that the orchestration (resume, shards, merge) is tested in a second. Its numbers are
made up from the seed and mean nothing; it is not a result of Vantage.

Environment:
  FAKE_VANTAGE_LOG       append one line per call ("generate office 3", "plan", "sim static").
  FAKE_VANTAGE_KILL_SIM  kill this process with SIGKILL at the start of the n-th sim call
                         (counted in FAKE_VANTAGE_LOG), to mimic a run stopped mid-way.
  FAKE_VANTAGE_VERSION   what --version prints (default "vantage 0.1.0").
"""

import json
import os
import signal
import sys


def log(line):
    path = os.environ.get("FAKE_VANTAGE_LOG")
    if path:
        with open(path, "a", encoding="utf-8") as f:
            f.write(line + "\n")


def calls(prefix):
    path = os.environ.get("FAKE_VANTAGE_LOG")
    if not path or not os.path.exists(path):
        return 0
    with open(path, encoding="utf-8") as f:
        return sum(1 for l in f if l.startswith(prefix))


def option(args, name, default=None):
    return args[args.index(name) + 1] if name in args else default


def main(args):
    if args == ["--version"]:
        print(os.environ.get("FAKE_VANTAGE_VERSION", "vantage 0.1.0"))
        return 0
    if args[:2] == ["scenario", "generate"]:
        kind, seed, out = option(args, "--kind"), int(option(args, "--seed")), option(args, "-o")
        log("generate %s %d" % (kind, seed))
        if kind == "hall" and seed == 13:
            print("vantage: error: hall 13: made-up generator failure", file=sys.stderr)
            return 2
        os.makedirs(out)
        with open(os.path.join(out, "map.ply"), "w") as f:
            f.write("ply\n")
        scenario = {"format": "vantage.scenario", "version": 1, "name": "%s_%d" % (kind, seed),
                    "reference_map": "map.ply", "start": [1.0, 2.0, 1.0], "seed": seed,
                    "static_obstacles": [{"center": [3, 3, 0.5], "size": [1, 1, 1], "yaw": 0}]
                    * (seed % 3),
                    "dynamic_obstacles": [{"size": [0.5, 0.5, 1.8], "speed": 0.5,
                                           "waypoints": [[2, 2, 0], [5, 2, 0]], "loop": False}]}
        with open(os.path.join(out, "scenario.json"), "w") as f:
            json.dump(scenario, f)
        if seed % 2 == 0:  # Even seeds come with the generator's own static world.
            static = dict(scenario, name=scenario["name"] + "_static", static_obstacles=[],
                          dynamic_obstacles=[])
            with open(os.path.join(out, "static.json"), "w") as f:
                json.dump(static, f)
        return 0
    if args[0] == "plan":
        log("plan")
        with open(option(args, "-o"), "w") as f:
            json.dump({"stats": {"viewpoints": 10, "flight_time_estimate": 100.0,
                                 "predicted_coverage": 1.0}}, f)
        return 0
    if args[0] == "sim":
        if str(calls("sim") + 1) == os.environ.get("FAKE_VANTAGE_KILL_SIM"):
            log("killed")
            os.kill(os.getpid(), signal.SIGKILL)
        with open(option(args, "--scenario")) as f:
            scenario = json.load(f)
        static = not scenario["dynamic_obstacles"]  # No people (the static or boxes flights).
        adapt = "--no-view-adapt" not in args
        if static and scenario["static_obstacles"]:
            name = "boxes" if adapt else "boxes_no_view_adapt"
        elif static:
            name = "static"
        else:
            name = "obstacles" if adapt else "no_view_adapt"
        log("sim " + name)
        seed = scenario["seed"]
        out = option(args, "-o")
        os.makedirs(out)
        skipped = [] if static or seed % 2 else [{"id": 4, "reason": "leg timed out"}]
        collisions = 1 if (not static and seed == 5) else 0
        report = {
            "format": "vantage.sim_report", "version": 1,
            "tool_version": os.environ.get("FAKE_VANTAGE_VERSION", "vantage 0.1.0"),
            "seed": seed,
            "coverage": (1.0 if name == "static" else
                         (0.995 if adapt else 0.994) - 0.001 * seed if name.startswith("boxes")
                         else (0.98 if adapt else 0.97) - 0.001 * seed),
            "outcome": "collision" if collisions else (
                "completed_with_skips" if skipped else "completed"),
            "timed_out": False, "collisions": collisions,
            "collisions_by_kind": {"person": collisions, "box": 0, "wall": 0},
            "min_clearance_m": 0.1, "min_clearance_person_m": None if static else 0.4,
            "min_clearance_box_m": None, "min_clearance_wall_m": 0.1,
            "flight_time_s": 200.0 if static else 250.0 + seed,
            "viewpoints_visited": 10 - len(skipped), "viewpoints_blocked": len(skipped),
            "viewpoints_skipped": len(skipped), "skipped": skipped,
            "give_ways": 0 if static else 2, "give_way_s": 0.0 if static else 12.5,
            "max_time_s_seen": float(option(args, "--max-time")),
            "real_time_factor": 10.0,
        }
        with open(os.path.join(out, "report.json"), "w") as f:
            json.dump(report, f)
        return 0
    print("fake vantage: unexpected call %s" % args, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
