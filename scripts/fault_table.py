#!/usr/bin/env python3
"""The fault-injection table of docs/reliability.md (issue 15).

Flies every fault of FAULTS in every world of WORLDS for each seed with `vantage sim --fault`,
plus the same flight without a fault, and writes the table between the markers
<!-- faults:begin --> and <!-- faults:end --> of docs/reliability.md.

  scripts/fault_table.py run   [--work DIR] [--jobs 2] [--seeds 1-5] [--worlds a,b] [--faults a,b]
  scripts/fault_table.py table [--work DIR] [--docs docs/reliability.md]

`run` resumes: a cell whose report.json exists is not flown again. Each flight is a window of
WINDOW_S simulated seconds with the fault at FAULT_AT_S (viewpoint-blocked from the start), so
coverage is that of the window; the table compares it with the same seed's flight without a
fault. A shared map's mission is planned once with default options and the scenario's start.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from docs_section import replace_section  # noqa: E402

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(HERE, "..", "shared"))

WINDOW_S = 150
FAULT_AT_S = 40

# (name, mission or map to plan, scenario, config for planning or None)
WORLDS = [
    ("office_floor", "samples/missions/office_floor.mission.json",
     "samples/scenarios/office_floor_people.json", None),
    ("tunnel_bend", "samples/missions/tunnel_bend.mission.json",
     "samples/scenarios/tunnel_bend_people.json", None),
    ("floorplan1", os.path.join(SHARED, "maps", "floorplan1.ply"),
     os.path.join(SHARED, "scenarios", "floorplan1_dynamic_6.json"),
     "samples/shared_maps/floorplan1.json"),
    ("tunnel_straight", os.path.join(SHARED, "maps", "tunnel_straight.ply"),
     os.path.join(SHARED, "scenarios", "tunnel_straight_dynamic_5.json"),
     "samples/shared_maps/tunnel_straight.json"),
]

# (row name, --fault spec or None for the flight without a fault)
FAULTS = [
    ("none", None),
    ("lidar dropout 5 s", f"lidar-dropout@{FAULT_AT_S}:5"),
    ("lidar NaN points 5 s", f"lidar-nan@{FAULT_AT_S}:5"),
    ("lidar zero ranges 5 s", f"lidar-zero@{FAULT_AT_S}:5"),
    ("lidar wrong pose 3 s", f"lidar-pose@{FAULT_AT_S}:3"),
    ("odometry jump 0.5 m", f"odom-jump@{FAULT_AT_S}:0.5"),
    ("state invalid 2 s", f"state-invalid@{FAULT_AT_S}:2"),
    ("MPC fails 30 solves", f"mpc-fail@{FAULT_AT_S}:30"),
    ("B-spline fails 5 runs", f"planner-fail@{FAULT_AT_S}:5"),
    ("tracks lost 10 s", f"tracks-lost@{FAULT_AT_S}:10"),
    ("person steps in", f"person-steps-in@{FAULT_AT_S}"),
    ("door closes on route", f"door-closes@{FAULT_AT_S}"),
    ("viewpoint in obstacle", "viewpoint-blocked@0:10"),
]


def vantage():
    # VANTAGE_BIN: a copy of the binary, so that a rebuild during a long run changes nothing.
    return os.environ.get("VANTAGE_BIN", os.path.join(HERE, "build", "cli", "vantage"))


def slug(name):
    return name.replace(" ", "_").replace(".", "")


def mission_of(work, world):
    name, source, scenario, config = world
    if source.endswith(".mission.json"):
        return source if os.path.isabs(source) else os.path.join(HERE, source)
    out = os.path.join(work, "missions", name + ".mission.json")
    if os.path.exists(out):
        return out
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(scenario_path(world)) as f:
        start = json.load(f)["start"]
    config = config if os.path.isabs(config) else os.path.join(HERE, config)
    cmd = [vantage(), "plan", source, "--config", config, "--start"] + \
        [str(v) for v in start] + ["-q", "-o", out]
    print("plan", name, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return out


def scenario_path(world):
    p = world[2]
    return p if os.path.isabs(p) else os.path.join(HERE, p)


def cell_dir(work, world_name, fault_name, seed):
    return os.path.join(work, "runs", world_name, slug(fault_name), "seed%d" % seed)


def fly(job):
    mission, scenario, spec, seed, out = job
    if os.path.exists(os.path.join(out, "report.json")):
        return out, 0.0, "kept"
    os.makedirs(os.path.dirname(out), exist_ok=True)
    cmd = [vantage(), "sim", mission, "--scenario", scenario, "--seed", str(seed),
           "--max-time", str(WINDOW_S), "-q", "-o", out]
    if spec:
        cmd += ["--fault", spec]
    start = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    with open(out + ".txt", "w") as f:
        f.write(r.stdout + r.stderr)
    return out, time.time() - start, "ok" if r.returncode == 0 else "exit %d" % r.returncode


def parse_seeds(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def select(items, names):
    if not names:
        return items
    wanted = names.split(",")
    return [i for i in items if i[0] in wanted or slug(i[0]) in wanted]


def cmd_run(args):
    work = os.path.abspath(args.work)
    worlds = select(WORLDS, args.worlds)
    faults = select(FAULTS, args.faults)
    missions = {world[0]: mission_of(work, world) for world in worlds}
    # Seed by seed, so that a run stopped early has every world and fault for the first seeds.
    jobs = []
    for seed in parse_seeds(args.seeds):
        for world in worlds:
            for fault_name, spec in faults:
                jobs.append((missions[world[0]], scenario_path(world), spec, seed,
                             cell_dir(work, world[0], fault_name, seed)))
    start = time.time()
    done = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for out, seconds, status in pool.map(fly, jobs):
            done += 1
            print("[%d/%d] %s %s %.0f s" % (done, len(jobs), os.path.relpath(out, work), status,
                                            seconds), flush=True)
    print("run: %d cells in %.0f s wall" % (len(jobs), time.time() - start))


# ---- The table ----

def read_log(path):
    events, summary = [], {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if r.get("type") == "event":
                events.append(r)
            elif r.get("type") == "summary":
                summary = r
    return events, summary


# Events that say how the executor reacted, in the order they are looked for.
REACTION_WORDS = [
    ("lidar scan refused", "scans refused"),
    ("lidar dropout", "brake and hover"),
    ("state dropout", "hold position"),
    ("state estimate jumped", "brake, re-plan"),
    ("injected solver failure", None),
    ("static planner: injected", "plan failed"),
    ("cannot give way", "hold (no refuge)"),
    ("evading", "evade"),
    ("to the refuge", "give way"),
    ("people guard", "people guard"),
    ("collision ahead", "re-plan around"),
    ("no plan after", "skip viewpoint"),
    ("blocked", "blocked"),
]


def reaction(events, t0, t1, people_fault):
    seen = []
    for e in events:
        if not (t0 - 1e-6 <= e["t"] <= t1):
            continue
        text = e["event"] + ": " + e.get("detail", "")
        for word, label in REACTION_WORDS:
            if word in text:
                if label is None:
                    label = "MPC kept plan" if "kept" in text else "MPC brake"
                if label == "people guard" and not people_fault:
                    break  # The scenario's own people, not the fault.
                if label not in seen:
                    seen.append(label)
                break
        if e["event"] == "relocated" and "relocated" not in seen:
            seen.append("relocated")
        if e["event"] == "skipped" and "skip viewpoint" not in seen:
            seen.append("skip viewpoint")
    return ", ".join(seen[:4]) if seen else "none logged"


def cell(work, world_name, fault, seed):
    out = cell_dir(work, world_name, fault[0], seed)
    rp = os.path.join(out, "report.json")
    if not os.path.exists(rp):
        return None
    with open(rp) as f:
        rep = json.load(f)
    events, summary = read_log(os.path.join(out, "flight_log.jsonl"))
    t0 = FAULT_AT_S
    if fault[1] and fault[1].startswith("viewpoint-blocked"):
        # The box is there from the start; the reaction is at that viewpoint, when reached.
        detail = " ".join(f.get("detail", "") for f in rep.get("faults", []))
        words = detail.split()
        vp = int(words[words.index("viewpoint") + 1]) if "viewpoint" in words else None
        mine = [e for e in events if e.get("viewpoint") == vp and
                e["event"] in ("blocked", "relocated", "skipped", "view_angle_adapted",
                               "captured")]
        react = ", ".join(dict.fromkeys(e["event"].replace("_", " ") for e in mine)) or \
            "viewpoint not reached in the window"
    return {
        "collisions": rep["collisions"],
        "clearance": rep["min_clearance_m"],
        "coverage": rep["coverage"],
        "visited": rep["viewpoints_visited"],
        "skipped": rep["viewpoints_skipped"],
        "reaction": (react if fault[1].startswith("viewpoint-blocked") else
                     reaction(events, t0, t0 + 20.0, fault[1].startswith(("person", "tracks"))))
        if fault[1] else "",
        "placed": all(f.get("started") and not f.get("detail", "").startswith("not placed")
                      for f in rep.get("faults", [])),
        "detail": "; ".join(f.get("detail", "") for f in rep.get("faults", [])),
    }


def cmd_table(args):
    work = os.path.abspath(args.work)
    seeds = parse_seeds(args.seeds)
    lines = []
    lines.append("Generated by `scripts/fault_table.py table` (do not edit by hand). Each cell "
                 "flies %d s simulated with the fault at t = %d s (the viewpoint box from the "
                 "start), seeds %s; *coverage* is that window's, *Δ cov* its difference from "
                 "the same seed's flight without a fault (mean over seeds). Clearance is the "
                 "smallest over the seeds, beyond the drone's radius."
                 % (WINDOW_S, FAULT_AT_S, args.seeds))
    lines.append("")
    lines.append("| fault | world | seeds flown | collisions | min clearance [m] | coverage "
                 "| Δ cov | viewpoints visited | reaction (first 20 s, seed 1) |")
    lines.append("|---|---|---:|---:|---:|---:|---:|---:|---|")
    total_cells = total_collisions = 0
    missed = []
    for fault in FAULTS:
        for world in WORLDS:
            cells = [cell(work, world[0], fault, s) for s in seeds]
            base = [cell(work, world[0], FAULTS[0], s) for s in seeds]
            flown = [c for c in cells if c is not None]
            if not flown:
                lines.append("| %s | %s | 0 | not flown | | | | | |" % (fault[0], world[0]))
                continue
            total_cells += 1
            coll = sum(c["collisions"] for c in flown)
            total_collisions += coll
            if coll:
                missed.append("%s in %s" % (fault[0], world[0]))
            clear = min(c["clearance"] for c in flown)
            cov = sum(c["coverage"] for c in flown) / len(flown)
            deltas = [c["coverage"] - b["coverage"] for c, b in zip(cells, base)
                      if c is not None and b is not None]
            delta = "%+.3f" % (sum(deltas) / len(deltas)) if deltas and fault[1] else "–"
            visited = sum(c["visited"] for c in flown) / len(flown)
            first = cells[0] if cells[0] is not None else flown[0]
            react = first["reaction"]
            if fault[1] and not first["placed"]:
                react += " (seed 1: " + first["detail"] + ")"
            lines.append("| %s | %s | %d | %s | %.3f | %.3f | %s | %.1f | %s |" % (
                fault[0], world[0], len(flown), "**%d**" % coll if coll else "0", clear, cov,
                delta, visited, react or "–"))
    lines.append("")
    lines.append("Cells: %d; with a collision: %d%s." % (
        total_cells, len(missed), (" (" + "; ".join(missed) + ")") if missed else ""))
    replace_section(args.docs, "faults", "\n".join(lines) + "\n", "fault_table.py")
    print("table: %d cells, %d collisions -> %s" % (total_cells, total_collisions, args.docs))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    t = sub.add_parser("table")
    for q in (r, t):
        q.add_argument("--work", default=os.path.join(HERE, "build", "faults"))
        q.add_argument("--seeds", default="1-5")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--worlds", default="")
    r.add_argument("--faults", default="")
    t.add_argument("--docs", default=os.path.join(HERE, "docs", "reliability.md"))
    args = p.parse_args()
    if not os.path.exists(vantage()):
        sys.exit("fault_table.py: %s not built; run scripts/build.sh" % vantage())
    cmd_run(args) if args.cmd == "run" else cmd_table(args)


if __name__ == "__main__":
    main()
