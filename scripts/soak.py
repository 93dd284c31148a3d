#!/usr/bin/env python3
"""Soak test (issue 15): flies a mission with people back to back for hours of simulated time
with `vantage sim --repeat N` and samples the process's resident memory.

  python3 scripts/soak.py [--repeat 19] [--out build/soak] [--mission M --scenario S]

Writes OUT/ (the sim output) and OUT.rss.csv (wall time [s], VmRSS [kB], every 2 s), then prints
the flights done, the simulated time, collisions, watchdog landings, and the memory: RSS after
the first flight, the largest, the last, and the growth per simulated hour from the end of the
first flight to the end. The bundled office with people flies about 1,900 s per mission, so the
default 19 repeats are about 10 simulated hours.
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from docs_section import replace_section  # noqa: E402

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rss_kb(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=19)
    p.add_argument("--out", default=os.path.join(HERE, "build", "soak"))
    p.add_argument("--mission", default=os.path.join(HERE, "samples/missions/office_floor.mission.json"))
    p.add_argument("--scenario", default=os.path.join(HERE, "samples/scenarios/office_floor_people.json"))
    p.add_argument("--vantage", default=os.environ.get(
        "VANTAGE_BIN", os.path.join(HERE, "build", "cli", "vantage")))
    p.add_argument("--docs", default="",
                   help="also write the summary between <!-- soak:begin --> and "
                        "<!-- soak:end --> of this file (docs/reliability.md)")
    p.add_argument("--summarize", action="store_true",
                   help="do not fly: summarize an earlier run's OUT/ and OUT.rss.csv")
    args = p.parse_args()
    out = os.path.abspath(args.out)
    if not args.summarize:
        if os.path.exists(os.path.join(out, "report.json")):
            subprocess.run(["rm", "-rf", out], check=True)
        cmd = [args.vantage, "sim", args.mission, "--scenario", args.scenario, "--repeat",
               str(args.repeat), "-q", "-o", out]
        start = time.time()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        samples = []
        while proc.poll() is None:
            kb = rss_kb(proc.pid)
            if kb is not None:
                samples.append((time.time() - start, kb))
            time.sleep(2.0)
        text = proc.stdout.read()
        with open(out + ".rss.csv", "w") as f:
            f.write("wall_s,rss_kb\n")
            for t, kb in samples:
                f.write("%.1f,%d\n" % (t, kb))
        if proc.returncode != 0:
            sys.stderr.write(text)
            sys.exit("soak.py: vantage sim exited %d" % proc.returncode)
    samples = []
    with open(out + ".rss.csv") as f:
        next(f)
        for line in f:
            t, kb = line.strip().split(",")
            samples.append((float(t), int(kb)))
    wall = samples[-1][0] if samples else 0.0
    report = json.load(open(os.path.join(out, "report.json")))
    summaries, repeats = [], []
    with open(os.path.join(out, "flight_log.jsonl")) as f:
        for line in f:
            if '"type":"summary"' in line:
                summaries.append(json.loads(line))
            elif '"type":"repeat"' in line:
                repeats.append(json.loads(line))
    done = sum(1 for s in summaries if s.get("phase") == "done")
    watchdog = sum(s.get("watchdog_landings", 0) for s in summaries)
    # Wall time at which the first flight ended, from its share of the simulated time.
    sim_s = report["flight_time_s"]
    first_end_sim = repeats[0]["t"] if repeats else sim_s
    first_end_wall = wall * first_end_sim / sim_s if sim_s > 0 else 0.0
    after = [kb for t, kb in samples if t >= first_end_wall] or [kb for _, kb in samples]
    growth_per_h = 0.0
    if len(after) >= 2 and sim_s > first_end_sim:
        growth_per_h = (after[-1] - after[0]) / 1024.0 / ((sim_s - first_end_sim) / 3600.0)
    lines = []
    lines.append("soak: %d of %d flights done, %.0f s simulated (%.2f h) in %.0f s wall" % (
        done, args.repeat, sim_s, sim_s / 3600.0, wall))
    lines.append("  collisions %d (people %d, boxes %d, walls %d), min clearance %.3f m, "
                 "outcome %s" % (
                     report["collisions"], report["collisions_by_kind"]["person"],
                     report["collisions_by_kind"]["box"], report["collisions_by_kind"]["wall"],
                     report["min_clearance_m"], report["outcome"]))
    lines.append("  watchdog landings %d" % watchdog)
    lines.append("  RSS after the first flight %.1f MB, largest %.1f MB, last %.1f MB; "
                 "growth %.2f MB per simulated hour after the first flight" % (
                     after[0] / 1024.0, max(kb for _, kb in samples) / 1024.0,
                     after[-1] / 1024.0, growth_per_h))
    for i, s in enumerate(summaries):
        lines.append("  flight %d: phase %s, %d visited, %d skipped, give-way %.0f s, "
                     "watchdog %d" % (
                         i + 1, s.get("phase"), s.get("visited", -1), s.get("skipped", -1),
                         s.get("give_way_s", 0.0), s.get("watchdog_landings", 0)))
    print("\n".join(lines))
    if args.docs:
        block = ("Generated by `scripts/soak.py --repeat %d` (mission %s, scenario %s; do not "
                 "edit by hand):\n\n```\n%s\n```\n" % (
                     args.repeat, os.path.basename(args.mission),
                     os.path.basename(args.scenario), "\n".join(lines)))
        replace_section(args.docs, "soak", block, "soak.py")


if __name__ == "__main__":
    main()
