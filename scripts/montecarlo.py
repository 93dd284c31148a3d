#!/usr/bin/env python3
"""Monte-Carlo evaluation of Vantage on generated worlds (issue 12; docs/montecarlo.md).

  run    plans and flies the worlds of one shard: for each (kind, seed) it generates the world
         (`vantage scenario generate`), plans it with default options from the scenario's start,
         and flies it: the static world (no obstacles), the world with its boxes and people
         (Vantage as designed) and the same with --no-view-adapt; a world with boxes also with
         its boxes alone, with and without --no-view-adapt (the paired test of Alg. 2). One
         result.json per world; an interrupted run resumes where it stopped.
  merge  merges the result files of one or more run folders (shards) into one results.json,
         refusing duplicate worlds and mixed tool versions or settings.
  table  writes the per-world table, the totals and the targets of issue 12 as Markdown.

Python 3 standard library only. The statistics are implemented here (Clopper-Pearson upper
bound, Student t quantile) so that no SciPy is needed; see docs/montecarlo.md.
"""

import argparse
import concurrent.futures
import errno
import fcntl
import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

RESULT_FORMAT = "vantage.montecarlo_world"
RESULTS_FORMAT = "vantage.montecarlo_results"
MANIFEST_FORMAT = "vantage.montecarlo_run"
FORMAT_VERSION = 1
KINDS = ("office", "tunnel", "hall")
# The flights of one world: name -> (scenario variant, extra `vantage sim` flags).
FLIGHTS = (
    ("static", "static", []),
    ("obstacles", "obstacles", []),
    ("no_view_adapt", "obstacles", ["--no-view-adapt"]),
    # Only for a world with boxes: its boxes without its people, so that the paired difference
    # measures the view-angle adaptation rather than the chaos of giving way to people.
    ("boxes", "boxes", []),
    ("boxes_no_view_adapt", "boxes", ["--no-view-adapt"]),
)
# What a result depends on besides the world: shards and resumed runs must agree on these.
SETTINGS_KEYS = ("tool_version", "source_commit", "max_time_factor", "max_time_s")
# Of these, merge compares these strictly; the build (source_commit with the binary's SHA-256)
# by same_build().
MERGE_STRICT_KEYS = ("tool_version", "max_time_factor", "max_time_s")
OUTCOMES = ("completed", "completed_with_skips", "collision", "time_out")
# Report keys copied into result.json (everything deterministic; wall-clock values such as
# real_time_factor and planner_timing go to cost.json).
REPORT_KEYS = (
    "seed", "coverage", "coverage_target_samples", "coverage_excluded_samples",
    "coverage_covered_samples", "zbuffer_coverage", "outcome", "timed_out", "collisions",
    "collisions_by_kind", "min_clearance_m", "min_clearance_person_m", "min_clearance_box_m",
    "min_clearance_wall_m", "flight_time_s", "path_length_m", "mean_abs_yaw_change_rad",
    "viewpoints_visited", "viewpoints_blocked", "viewpoints_skipped", "skipped", "give_ways",
    "give_way_s",
)
# Targets of issue 12.
TARGET_MIN_WORLDS_OFFICE = 100
TARGET_MIN_WORLDS_TUNNEL_HALL = 100
TARGET_PERSON_CLEARANCE_M = 0.3
TARGET_COVERAGE_PEOPLE = 0.97
TARGET_COVERAGE_STATIC = 0.99
TARGET_TIME_RATIO = 1.5
# Two coverages equal at this many decimals are a tie in wins/ties/losses.
TIE_DECIMALS = 4


class MonteCarloError(Exception):
    """A problem the user must fix; printed as `montecarlo: error: ...`, exit 2."""


class Interrupted(Exception):
    """The run was stopped (a signal): the world being flown is left unfinished, to be redone."""


# ---------------------------------------------------------------------------------------------
# Statistics (pure functions).


def _log_binom_pmf(k, n, p):
    if p <= 0.0:
        return 0.0 if k == 0 else -math.inf
    if p >= 1.0:
        return 0.0 if k == n else -math.inf
    return (math.lgamma(n + 1) - math.lgamma(k + 1) - math.lgamma(n - k + 1) + k * math.log(p) +
            (n - k) * math.log1p(-p))


def binomial_cdf(x, n, p):
    """P(X <= x) for X ~ Binomial(n, p)."""
    if x < 0:
        return 0.0
    if x >= n:
        return 1.0
    return min(1.0, sum(math.exp(_log_binom_pmf(k, n, p)) for k in range(x + 1)))


def clopper_pearson_upper(x, n, alpha=0.05):
    """Exact one-sided (1 - alpha) upper bound of a binomial proportion after x events in n
    trials: the p at which P(X <= x) = alpha. 0 of n gives 1 - alpha^(1/n) (about 3/n)."""
    if n <= 0:
        raise ValueError("clopper_pearson_upper needs n >= 1")
    if not 0 <= x <= n:
        raise ValueError("clopper_pearson_upper needs 0 <= x <= n")
    if x == n:
        return 1.0
    if x == 0:
        return 1.0 - alpha ** (1.0 / n)
    lo, hi = x / n, 1.0  # binomial_cdf falls in p; at p = x/n it is above alpha.
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if binomial_cdf(x, n, mid) > alpha:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _betacf(a, b, x):
    # Continued fraction of the incomplete beta function (modified Lentz).
    tiny = 1e-300
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return h


def regularized_incomplete_beta(a, b, x):
    """I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) +
                     b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def student_t_cdf(t, df):
    """P(T <= t) for Student's t with df degrees of freedom."""
    if df <= 0:
        raise ValueError("student_t_cdf needs df > 0")
    tail = 0.5 * regularized_incomplete_beta(df / 2.0, 0.5, df / (df + t * t))
    return 1.0 - tail if t > 0 else tail


def student_t_quantile(q, df):
    """The t with P(T <= t) = q, by bisection on the CDF (accurate to ~1e-12)."""
    if not 0.0 < q < 1.0:
        raise ValueError("student_t_quantile needs 0 < q < 1")
    if q < 0.5:
        return -student_t_quantile(1.0 - q, df)
    lo, hi = 0.0, 1.0
    while student_t_cdf(hi, df) < q:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if student_t_cdf(mid, df) < q:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def mean_t_interval(values, confidence=0.95):
    """(mean, low, high) of the two-sided t-interval of the mean; low = high = None for fewer
    than two values (no spread to estimate)."""
    n = len(values)
    if n == 0:
        return None, None, None
    mean = math.fsum(values) / n
    if n < 2:
        return mean, None, None
    var = math.fsum((v - mean) ** 2 for v in values) / (n - 1)
    half = student_t_quantile(0.5 + confidence / 2.0, n - 1) * math.sqrt(var / n)
    return mean, mean - half, mean + half


def wins_ties_losses(differences, decimals=TIE_DECIMALS):
    """Counts of differences above, equal to (at `decimals`) and below zero."""
    wins = ties = losses = 0
    for d in differences:
        r = round(d, decimals)
        if r > 0:
            wins += 1
        elif r < 0:
            losses += 1
        else:
            ties += 1
    return wins, ties, losses


def classify_outcome(collisions, timed_out, viewpoints_skipped):
    """One outcome per flight: collision, else time_out, else completed_with_skips, else
    completed (the same rule as ClassifySimOutcome in core/sim/report.h)."""
    if collisions > 0:
        return "collision"
    if timed_out:
        return "time_out"
    if viewpoints_skipped > 0:
        return "completed_with_skips"
    return "completed"


def report_outcome(report):
    """The outcome of a report.json; checks it against the report's own `outcome`."""
    for key in ("collisions", "timed_out", "viewpoints_skipped"):
        if key not in report:
            raise MonteCarloError(
                "report.json has no \"%s\"; build vantage from a commit with the Monte-Carlo "
                "report fields (docs/scenario-format.md, Outputs)" % key)
    outcome = classify_outcome(report["collisions"], report["timed_out"],
                               report["viewpoints_skipped"])
    if report.get("outcome") is not None and report["outcome"] != outcome:
        raise MonteCarloError("report.json says outcome \"%s\" but its fields give \"%s\"" %
                              (report["outcome"], outcome))
    return outcome


def skip_reason_category(reason):
    """The reason's head: text before the first '(' or ':' (e.g. "blocked", "leg timed out")."""
    head = re.split(r"[(:]", reason or "", maxsplit=1)[0].strip()
    return head or "no reason given"


# ---------------------------------------------------------------------------------------------
# Worlds, shards and files (pure functions and small helpers).


def parse_shard(text):
    """"K/N" -> (K, N) with 0 <= K < N."""
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", text or "")
    if not m:
        raise MonteCarloError("--shard must be K/N with 0 <= K < N, e.g. --shard 3/10")
    k, n = int(m.group(1)), int(m.group(2))
    if n < 1 or k >= n:
        raise MonteCarloError("--shard %s: K must be in 0..N-1 and N >= 1" % text)
    return k, n


def world_id(kind, seed):
    return "%s-%06d" % (kind, seed)


def world_list(kinds, count, seed_start):
    """Every world of a run, in a fixed order (kind by kind, seeds ascending), as dicts
    {index, id, kind, seed}."""
    worlds = []
    for kind in kinds:
        for seed in range(seed_start, seed_start + count):
            worlds.append({"index": len(worlds), "id": world_id(kind, seed), "kind": kind,
                           "seed": seed})
    return worlds


def shard_worlds(worlds, shard_k, shard_n):
    """World i of the list goes to shard i mod N (round robin, so every shard gets every kind)."""
    return [w for w in worlds if w["index"] % shard_n == shard_k]


def write_json_atomically(path, value):
    """Writes `value` as JSON (sorted keys, 2-space indent) to a temp file, then renames it."""
    tmp = "%s.tmp-%d-%d" % (path, os.getpid(), threading.get_ident())
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(value, f, indent=2, sort_keys=True)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise MonteCarloError("%s: not found" % path)
    except json.JSONDecodeError as e:
        raise MonteCarloError("%s: not valid JSON (%s)" % (path, e))


def cell_is_done(world_dir):
    """A world is finished when its result.json exists (it is written last, atomically)."""
    return os.path.isfile(os.path.join(world_dir, "result.json"))


def static_variant(scenario):
    """The same world without obstacles (what the static flight flies when the generator wrote
    no static.json)."""
    s = json.loads(json.dumps(scenario))
    s["static_obstacles"] = []
    s["dynamic_obstacles"] = []
    if "name" in s:
        s["name"] = s["name"] + "_static"
    return s


def boxes_variant(scenario):
    """The same world with its boxes and without its people (the paired test of Alg. 2)."""
    s = json.loads(json.dumps(scenario))
    s["dynamic_obstacles"] = []
    if "name" in s:
        s["name"] = s["name"] + "_boxes"
    return s


def flight_time_limit_s(estimate_s, factor):
    """The --max-time of every flight of a world: 120 s (take-off, landing, slack on tiny
    missions) plus factor x the plan's flight-time estimate."""
    return round(120.0 + factor * max(0.0, estimate_s), 1)


# ---------------------------------------------------------------------------------------------
# Running the tools.


class Runner:
    """Runs vantage subprocesses, collects their CPU time and memory, and kills them all on a
    signal so that an interrupted run leaves no stray simulation behind."""

    def __init__(self, vantage, wall_timeout_s=0.0):
        self.vantage = vantage
        self.wall_timeout_s = wall_timeout_s
        self._lock = threading.Lock()
        self._children = set()
        self.stopping = False

    def run(self, args, log_path):
        """Runs `vantage args...`; returns (exit code, stderr/stdout tail, cost dict)."""
        if self.stopping:
            raise Interrupted()
        start = time.monotonic()
        with open(log_path, "w", encoding="utf-8") as log:
            # Own session: a Ctrl-C reaches this script, which then stops every child itself.
            proc = subprocess.Popen([self.vantage] + args, stdout=log, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, start_new_session=True)
            with self._lock:
                self._children.add(proc)
                if self.stopping:  # stop() ran between the start and the add.
                    proc.kill()
            timer = None
            timed_out = [False]
            if self.wall_timeout_s > 0:
                def kill():
                    timed_out[0] = True
                    proc.kill()
                timer = threading.Timer(self.wall_timeout_s, kill)
                timer.start()
            try:
                _, status, usage = os.wait4(proc.pid, 0)
                proc.returncode = os.waitstatus_to_exitcode(status)
            finally:
                if timer:
                    timer.cancel()
                with self._lock:
                    self._children.discard(proc)
        cost = {"wall_s": round(time.monotonic() - start, 2),
                "cpu_s": round(usage.ru_utime + usage.ru_stime, 2),
                "max_rss_mb": round(usage.ru_maxrss / 1024.0, 1)}
        with open(log_path, encoding="utf-8", errors="replace") as log:
            lines = [l.rstrip() for l in log.read().splitlines() if l.strip()]
        if timed_out[0]:
            return -1, "killed after the wall-clock limit of %g s" % self.wall_timeout_s, cost
        if self.stopping or proc.returncode < 0:
            # Stopped by us or killed by a signal from outside (scancel, OOM killer): not a
            # result of the world; it is flown again on resume.
            raise Interrupted()
        errors = [l for l in lines if "error" in l]
        tail = (errors or lines or ["(no output)"])[-1]
        return proc.returncode, tail, cost

    def stop(self):
        self.stopping = True
        with self._lock:
            for proc in list(self._children):
                try:
                    proc.kill()
                except OSError:
                    pass


def tool_version(vantage):
    """`vantage --version` output, stripped."""
    try:
        out = subprocess.run([vantage, "--version"], capture_output=True, text=True, timeout=60)
    except OSError as e:
        raise MonteCarloError("%s: cannot run (%s); build it or pass --vantage" % (vantage, e))
    text = (out.stdout or out.stderr).strip()
    if out.returncode != 0 or not text:
        raise MonteCarloError("%s --version failed; is it the vantage CLI?" % vantage)
    return text.splitlines()[0]


def source_commit(vantage):
    """The git commit of the tree the vantage binary sits in ("-dirty" when it has local
    changes), or "unknown". Lets merge refuse shards built from different sources."""
    where = os.path.dirname(os.path.realpath(vantage))
    try:
        head = subprocess.run(["git", "-C", where, "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=30)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", where, "status", "--porcelain", "-uno"],
                               capture_output=True, text=True, timeout=60)
        return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except OSError:
        return "unknown"


def file_sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def config_for_map(map_path, repo_dir):
    """The planner config of a bundled or shared map, as scripts/experiments.sh finds it
    (samples/shared_maps/<map>.json, then samples/configs/<map>.json); None for other maps."""
    name = os.path.splitext(os.path.basename(map_path))[0]
    for sub in ("samples/shared_maps", "samples/configs"):
        path = os.path.join(repo_dir, sub, name + ".json")
        if os.path.isfile(path):
            return path
    return None


class WorldTask:
    """Plans and flies one world; writes WORLD_DIR/result.json last."""

    def __init__(self, world, out_dir, runner, settings, log):
        self.world = world
        self.dir = os.path.join(out_dir, "worlds", world["id"])
        self.runner = runner
        self.settings = settings
        self.log = log

    def _step(self, name, args):
        code, tail, cost = self.runner.run(args, os.path.join(self.dir, "logs", name + ".txt"))
        # Kept per step so that a resumed world's cost.json still has the steps run before.
        write_json_atomically(os.path.join(self.dir, "logs", name + ".cost.json"), cost)
        if code != 0:
            raise StepFailed(name, "exit %d: %s" % (code, tail))

    def _make_world(self):
        """WORLD_DIR/world/scenario.json (+ map), from the generator or a given scenario."""
        world_dir = os.path.join(self.dir, "world")
        if os.path.isfile(os.path.join(world_dir, "scenario.json")):
            return
        tmp = os.path.join(self.dir, ".world.tmp")
        shutil.rmtree(tmp, ignore_errors=True)
        if self.world["kind"] == "given":
            os.makedirs(tmp)
            source = self.world["scenario_path"]
            scenario = read_json(source)
            map_path = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(source)),
                                                     scenario["reference_map"]))
            scenario["reference_map"] = map_path
            write_json_atomically(os.path.join(tmp, "scenario.json"), scenario)
        else:
            self._step("generate", ["scenario", "generate", "--kind", self.world["kind"],
                                    "--seed", str(self.world["seed"]), "-o", tmp])
            if not os.path.isfile(os.path.join(tmp, "scenario.json")):
                raise StepFailed("generate", "the generator wrote no scenario.json")
            # The folder is renamed below: a map path into it must be relative.
            for name in ("scenario.json", "static.json"):
                path = os.path.join(tmp, name)
                if not os.path.isfile(path):
                    continue
                scenario = read_json(path)
                ref = scenario.get("reference_map", "")
                if os.path.isabs(ref) and os.path.realpath(ref).startswith(
                        os.path.realpath(tmp) + os.sep):
                    scenario["reference_map"] = os.path.relpath(os.path.realpath(ref),
                                                                os.path.realpath(tmp))
                    write_json_atomically(path, scenario)
        shutil.rmtree(world_dir, ignore_errors=True)
        os.replace(tmp, world_dir)

    def _scenario_paths(self):
        world_dir = os.path.join(self.dir, "world")
        obstacles = os.path.join(world_dir, "scenario.json")
        static = os.path.join(world_dir, "static.json")
        if not os.path.isfile(static):
            static = os.path.join(self.dir, "static.scenario.json")
            if not os.path.isfile(static):
                scenario = read_json(obstacles)
                derived = static_variant(scenario)
                ref = scenario["reference_map"]
                if not os.path.isabs(ref):
                    derived["reference_map"] = os.path.normpath(os.path.join(world_dir, ref))
                write_json_atomically(static, derived)
        paths = {"static": static, "obstacles": obstacles}
        scenario = read_json(obstacles)
        if scenario.get("static_obstacles"):
            boxes = os.path.join(self.dir, "boxes.scenario.json")
            if not os.path.isfile(boxes):
                derived = boxes_variant(scenario)
                ref = scenario["reference_map"]
                if not os.path.isabs(ref):
                    derived["reference_map"] = os.path.normpath(os.path.join(world_dir, ref))
                write_json_atomically(boxes, derived)
            paths["boxes"] = boxes
        return paths

    def run(self):
        os.makedirs(os.path.join(self.dir, "logs"), exist_ok=True)
        lock = open(os.path.join(self.dir, ".lock"), "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno in (errno.EAGAIN, errno.EACCES):
                lock.close()
                return "busy"
            raise
        try:
            if cell_is_done(self.dir):
                return "done before"
            try:
                result = self._fly()
            except StepFailed as e:
                result = self._result(error={"step": e.step, "message": e.message})
            except (KeyError, TypeError, ValueError) as e:
                # A file of the world lacks a field the pipeline needs (e.g. a scenario without
                # "start"): recorded, not fatal to the other worlds.
                result = self._result(error={"step": "reading the world's files",
                                             "message": "%s: %s" % (type(e).__name__, e)})
            write_json_atomically(os.path.join(self.dir, "cost.json"), self._costs())
            write_json_atomically(os.path.join(self.dir, "result.json"), result)
            return "failed" if result["error"] else "flown"
        finally:
            lock.close()

    def _costs(self):
        """cost.json: every step's wall and CPU seconds and peak memory (from logs/), and each
        flight's real-time factor. Machine- and load-dependent; kept out of result.json."""
        steps = {}
        logs = os.path.join(self.dir, "logs")
        for entry in sorted(os.listdir(logs)):
            if entry.endswith(".cost.json"):
                steps[entry[:-len(".cost.json")]] = read_json(os.path.join(logs, entry))
        for name, _, _ in FLIGHTS:
            report = os.path.join(self.dir, "flights", name, "report.json")
            if "sim_" + name in steps and os.path.isfile(report):
                steps["sim_" + name]["real_time_factor"] = read_json(report).get(
                    "real_time_factor")
        return {"world": self.world["id"], "steps": steps}

    def _result(self, error=None, plan=None, flights=None, scenario=None):
        world = {"id": self.world["id"], "kind": self.world["kind"], "seed": self.world["seed"]}
        if scenario is not None:
            world["scenario"] = scenario.get("name", "")
            world["static_boxes"] = len(scenario.get("static_obstacles", []))
            world["people"] = len(scenario.get("dynamic_obstacles", []))
        return {
            "format": RESULT_FORMAT, "version": FORMAT_VERSION, "world": world,
            "tool_version": self.settings["tool_version"],
            "source_commit": self.settings["source_commit"],
            "vantage_sha256": self.settings["vantage_sha256"],
            "max_time_factor": self.settings["max_time_factor"],
            "max_time_s": self.settings["max_time_s"],
            "plan": plan, "flights": flights or {}, "error": error,
        }

    def _fly(self):
        self._make_world()
        paths = self._scenario_paths()
        scenario = read_json(paths["obstacles"])
        world_dir = os.path.join(self.dir, "world")
        map_path = scenario["reference_map"]
        if not os.path.isabs(map_path):
            map_path = os.path.normpath(os.path.join(world_dir, map_path))
        mission = os.path.join(self.dir, "mission.json")
        if not os.path.isfile(mission):
            start = [repr(float(v)) for v in scenario["start"]]
            args = ["plan", map_path, "--start"] + start + ["-q", "-o", mission]
            if self.world["kind"] == "given":
                config = config_for_map(map_path, self.settings["repo_dir"])
                if config:
                    args[2:2] = ["--config", config]
            self._step("plan", args)
        stats = read_json(mission).get("stats", {})
        estimate_s = float(stats.get("flight_time_estimate", 0.0))
        limit_s = self.settings["max_time_s"] or flight_time_limit_s(
            estimate_s, self.settings["max_time_factor"])
        plan = {"viewpoints": stats.get("viewpoints"), "flight_time_estimate_s": estimate_s,
                "predicted_coverage": stats.get("predicted_coverage"), "max_time_s": limit_s}
        flights = {}
        for name, variant, flags in FLIGHTS:
            if variant not in paths:
                continue  # The boxes flights of a world without boxes.
            out = os.path.join(self.dir, "flights", name)
            report_path = os.path.join(out, "report.json")
            if not os.path.isfile(report_path):
                os.makedirs(os.path.dirname(out), exist_ok=True)
                # A flight killed mid-way leaves vantage's staging folder; it is redone.
                for entry in os.listdir(os.path.dirname(out)):
                    if entry.startswith("." + name + ".tmp-"):
                        shutil.rmtree(os.path.join(os.path.dirname(out), entry),
                                      ignore_errors=True)
                # A generated world's seed also seeds the simulator's noise (LiDAR, perception,
                # odometry), so worlds differ in noise too; a given scenario keeps its own.
                seed = [] if self.world["kind"] == "given" else ["--seed", str(self.world["seed"])]
                self._step("sim_" + name, ["sim", mission, "--scenario", paths[variant], "-o", out,
                                           "--max-time", "%g" % limit_s, "-q"] + seed + flags)
            report = read_json(report_path)
            flight = {k: report.get(k) for k in REPORT_KEYS}
            flight["outcome"] = report_outcome(report)
            if report.get("tool_version") != self.settings["report_tool_version"]:
                raise MonteCarloError("%s was written by %s, not %s; remove it or use another "
                                      "--out" % (report_path, report.get("tool_version"),
                                                 self.settings["report_tool_version"]))
            flights[name] = flight
        return self._result(plan=plan, flights=flights, scenario=scenario)


class StepFailed(Exception):
    def __init__(self, step, message):
        super().__init__("%s: %s" % (step, message))
        self.step = step
        self.message = message


def run_settings_key(settings):
    """The settings that change results; a resumed run must use the same."""
    return {k: settings[k] for k in SETTINGS_KEYS}


def cmd_run(args):
    repo_dir = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    vantage = args.vantage or os.path.join(repo_dir, "build", "cli", "vantage")
    if not (os.path.isfile(vantage) and os.access(vantage, os.X_OK)):
        raise MonteCarloError("%s: not an executable; build vantage or pass --vantage" % vantage)
    if args.count < 0 or args.jobs < 1 or not args.max_time_factor > 0 or args.max_time < 0:
        raise MonteCarloError("--count must be >= 0, --jobs >= 1, --max-time-factor > 0 and "
                              "--max-time >= 0")
    shard_k, shard_n = parse_shard(args.shard)
    if args.scenarios:
        worlds = []
        for i, path in enumerate(p for p in args.scenarios.split(",") if p):
            if not os.path.isfile(path):
                raise MonteCarloError("%s: no such scenario" % path)
            name = os.path.splitext(os.path.basename(path))[0]
            if any(w["id"] == "given-" + name for w in worlds):
                raise MonteCarloError("--scenarios: two files are named %s.json; the world id is "
                                      "the file name, so rename one" % name)
            seed = read_json(path).get("seed", 1)
            worlds.append({"index": i, "id": "given-" + name, "kind": "given", "seed": seed,
                           "scenario_path": os.path.abspath(path)})
        spec = {"scenarios": [os.path.abspath(p) for p in args.scenarios.split(",") if p]}
    else:
        kinds = [k for k in args.kinds.split(",") if k]
        for k in kinds:
            if k not in KINDS:
                raise MonteCarloError("--kinds: unknown kind \"%s\" (use %s)" % (k, ",".join(KINDS)))
        worlds = world_list(kinds, args.count, args.seed_start)
        spec = {"kinds": kinds, "count": args.count, "seed_start": args.seed_start}
    version = tool_version(vantage)
    settings = {
        "tool_version": version,
        # report.json's tool_version is "vantage <semver>"; --version may print more.
        "report_tool_version": "vantage " + version.split()[-1],
        "source_commit": source_commit(vantage),
        "max_time_factor": args.max_time_factor,
        "max_time_s": args.max_time or None,
        "repo_dir": repo_dir,
    }
    os.makedirs(os.path.join(args.out, "worlds"), exist_ok=True)
    manifest_path = os.path.join(args.out, "manifest.json")
    binary_sha = file_sha256(vantage)
    settings["vantage_sha256"] = binary_sha
    manifest = {"format": MANIFEST_FORMAT, "version": FORMAT_VERSION, "worlds": spec,
                "shard": [shard_k, shard_n], "settings": run_settings_key(settings),
                "vantage_sha256": binary_sha}
    if os.path.isfile(manifest_path):
        old = read_json(manifest_path)
        if old.get("vantage_sha256") == binary_sha and "settings" in old:
            # The same binary: it keeps the commit it was first run with, even if the tree
            # has moved on since (a commit without a rebuild changes nothing that flies).
            settings["source_commit"] = old["settings"].get("source_commit")
            manifest["settings"] = run_settings_key(settings)
        if (old.get("settings") != manifest["settings"] or old.get("shard") != manifest["shard"]
                or old.get("vantage_sha256") != binary_sha):
            raise MonteCarloError(
                "%s: this folder was run with %s, shard %s; now %s, shard %s (or another vantage "
                "binary). Resume with the same vantage build and --max-time-factor and --shard, "
                "or use another --out" %
                (args.out, json.dumps(old.get("settings"), sort_keys=True), old.get("shard"),
                 json.dumps(manifest["settings"], sort_keys=True), manifest["shard"]))
    write_json_atomically(manifest_path, manifest)

    mine = shard_worlds(worlds, shard_k, shard_n)
    todo = [w for w in mine if not cell_is_done(os.path.join(args.out, "worlds", w["id"]))]
    log = sys.stderr
    print("montecarlo: shard %d/%d: %d worlds, %d done before, %d to fly with %d jobs (%s, %s)" %
          (shard_k, shard_n, len(mine), len(mine) - len(todo), len(todo), args.jobs, version,
           settings["source_commit"]), file=log, flush=True)
    runner = Runner(vantage, args.wall_timeout)

    def on_signal(signum, _frame):
        runner.stop()
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_signal)
    counts = {"flown": 0, "failed": 0, "busy": 0, "done before": 0}
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs)
    try:
        futures = {pool.submit(WorldTask(w, args.out, runner, settings, log).run): w
                   for w in todo}
        for future in concurrent.futures.as_completed(futures):
            status = future.result()
            counts[status] += 1
            print("montecarlo: %s %s" % (futures[future]["id"], status), file=log, flush=True)
    except (KeyboardInterrupt, Interrupted):
        runner.stop()
        pool.shutdown(wait=True, cancel_futures=True)
        print("montecarlo: interrupted; run the same command again to resume", file=log)
        return 130
    except BaseException:
        runner.stop()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    print("montecarlo: %d flown, %d failed (see result.json \"error\"), %d busy in another run" %
          (counts["flown"], counts["failed"], counts["busy"]), file=log)
    return 0


# ---------------------------------------------------------------------------------------------
# Merge.


def expected_world_ids(manifest):
    spec = manifest.get("worlds", {})
    if "scenarios" in spec:
        return ["given-" + os.path.splitext(os.path.basename(p))[0] for p in spec["scenarios"]]
    return [w["id"] for w in world_list(spec.get("kinds", []), spec.get("count", 0),
                                        spec.get("seed_start", 1))]


def same_build(a, b):
    """Whether two (vantage SHA-256, source commit) identities are one build: the same binary,
    or the same clean commit (a build of it on another host)."""
    if a[0] and a[0] == b[0]:
        return True
    commit = a[1]
    return bool(commit) and commit == b[1] and commit != "unknown" and \
        not commit.endswith("-dirty")


def merge_results(sources):
    """Merges [(source name, manifest, [result dicts])] into one results dict. Raises
    MonteCarloError on a world present twice, or on results from different tool versions,
    source commits or settings."""
    by_id = {}
    where = {}
    expected = set()
    settings = None
    settings_from = None
    builds = {}
    for name, manifest, results in sources:
        if manifest is not None:
            expected.update(expected_world_ids(manifest))
        for r in results:
            if r.get("format") != RESULT_FORMAT or r.get("version") != FORMAT_VERSION:
                raise MonteCarloError("%s: %s is not a %s v%d result" %
                                      (name, r.get("world", {}).get("id"), RESULT_FORMAT,
                                       FORMAT_VERSION))
            wid = r["world"]["id"]
            if wid in by_id:
                raise MonteCarloError(
                    "world %s is in both %s and %s: each world must be in exactly one shard "
                    "(did two runs use the same --shard, or overlapping --seed-start/--count?)" %
                    (wid, where[wid], name))
            key = {k: r.get(k) for k in MERGE_STRICT_KEYS}
            if settings is None:
                settings, settings_from = key, "%s (%s)" % (name, wid)
            elif key != settings:
                raise MonteCarloError(
                    "%s (%s) was made with %s but %s with %s: shards must come from the same "
                    "vantage build and settings; re-run the odd shard" %
                    (name, wid, json.dumps(key, sort_keys=True), settings_from,
                     json.dumps(settings, sort_keys=True)))
            build = (r.get("vantage_sha256"), r.get("source_commit"))
            for other, other_from in builds.items():
                if not same_build(build, other):
                    raise MonteCarloError(
                        "%s (%s) was made by vantage %s from commit %s but %s by %s from %s: "
                        "shards must come from the same vantage build (the same binary, or the "
                        "same clean commit); re-run the odd shard" %
                        (name, wid, (build[0] or "?")[:12], build[1], other_from,
                         (other[0] or "?")[:12], other[1]))
            builds.setdefault(build, "%s (%s)" % (name, wid))
            by_id[wid] = r
            where[wid] = name
    worlds = [by_id[k] for k in sorted(by_id, key=lambda i: (by_id[i]["world"]["kind"],
                                                             by_id[i]["world"]["seed"], i))]
    settings = dict(settings or {})
    settings["source_commits"] = sorted({b[1] or "unknown" for b in builds})
    return {"format": RESULTS_FORMAT, "version": FORMAT_VERSION, "settings": settings,
            "missing": sorted(expected - set(by_id)), "worlds": worlds}


def load_run_dir(path):
    if not os.path.isdir(os.path.join(path, "worlds")):
        raise MonteCarloError("%s: not a montecarlo run folder (no worlds/)" % path)
    manifest_path = os.path.join(path, "manifest.json")
    manifest = read_json(manifest_path) if os.path.isfile(manifest_path) else None
    results = []
    for entry in sorted(os.listdir(os.path.join(path, "worlds"))):
        result_path = os.path.join(path, "worlds", entry, "result.json")
        if os.path.isfile(result_path):
            r = read_json(result_path)
            if not r.get("vantage_sha256") and manifest:  # Results of an early version.
                r["vantage_sha256"] = manifest.get("vantage_sha256")
            results.append(r)
    return manifest, results


def cost_summary(costs):
    """Per kind of world: worlds, mean wall and CPU seconds of a whole world (generate, plan,
    three flights) and the largest resident memory of one step, from the cost.json files."""
    by_kind = {}
    for c in costs:
        kind = c["world"].split("-")[0]
        steps = c.get("steps", {}).values()
        k = by_kind.setdefault(kind, {"worlds": 0, "wall_s": 0.0, "cpu_s": 0.0, "max_rss_mb": 0.0})
        k["worlds"] += 1
        k["wall_s"] += sum(st.get("wall_s", 0.0) for st in steps)
        k["cpu_s"] += sum(st.get("cpu_s", 0.0) for st in steps)
        k["max_rss_mb"] = max([k["max_rss_mb"]] + [st.get("max_rss_mb", 0.0) for st in steps])
    lines = []
    for kind in sorted(by_kind):
        k = by_kind[kind]
        lines.append("%s: %d worlds, mean %.0f s wall, %.0f s CPU per world, max RSS %.0f MB" %
                     (kind, k["worlds"], k["wall_s"] / k["worlds"], k["cpu_s"] / k["worlds"],
                      k["max_rss_mb"]))
    return lines


def cmd_merge(args):
    sources = []
    costs = []
    for d in args.dirs:
        manifest, results = load_run_dir(d)
        sources.append((d, manifest, results))
        for r in results:
            cost_path = os.path.join(d, "worlds", r["world"]["id"], "cost.json")
            if os.path.isfile(cost_path):
                costs.append(read_json(cost_path))
    merged = merge_results(sources)
    write_json_atomically(args.output, merged)
    costs_path = os.path.splitext(args.output)[0] + ".costs.json"
    write_json_atomically(costs_path, sorted(costs, key=lambda c: c["world"]))
    print("montecarlo: %s: %d worlds (%d missing); wall-clock costs in %s" %
          (args.output, len(merged["worlds"]), len(merged["missing"]), costs_path),
          file=sys.stderr)
    for line in cost_summary(costs):
        print("montecarlo: cost: " + line, file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------------------------
# Table.


def fmt(value, decimals):
    if value is None:
        return "–"
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    return "%.*f" % (decimals, value)


def summarize(results):
    """The totals of the table (pure: a dict of numbers from the merged results)."""
    flown = [r for r in results["worlds"] if not r.get("error")]
    failed = [r for r in results["worlds"] if r.get("error")]
    n = len(flown)
    s = {"n": n, "failed": len(failed), "missing": len(results.get("missing", []))}
    s["outcomes"] = {o: sum(1 for r in flown if r["flights"]["obstacles"]["outcome"] == o)
                     for o in OUTCOMES}
    s["by_kind"] = {}
    for r in flown:
        s["by_kind"][r["world"]["kind"]] = s["by_kind"].get(r["world"]["kind"], 0) + 1
    collided = s["outcomes"]["collision"]
    s["collision_worlds"] = collided
    s["collision_upper95"] = clopper_pearson_upper(collided, n) if n else None
    s["collisions_static_worlds"] = sum(1 for r in flown if r["flights"]["static"]["collisions"])
    s["collisions_no_adapt_worlds"] = sum(
        1 for r in flown if r["flights"]["no_view_adapt"]["collisions"])
    cov_people = [r["flights"]["obstacles"]["coverage"] for r in flown]
    cov_static = [r["flights"]["static"]["coverage"] for r in flown]
    s["mean_coverage_people"] = math.fsum(cov_people) / n if n else None
    s["mean_coverage_static"] = math.fsum(cov_static) / n if n else None
    ratios = [time_ratio(r) for r in flown]
    ratios = [x for x in ratios if x is not None]
    s["mean_time_ratio"] = math.fsum(ratios) / len(ratios) if ratios else None
    # Flights stopped by the time limit, whatever their outcome (a flight with a contact that
    # also ran out of time counts as a collision in the outcomes, and here too).
    s["time_outs"] = sum(1 for r in flown if r["flights"]["obstacles"].get("timed_out"))
    person = [r["flights"]["obstacles"].get("min_clearance_person_m") for r in flown]
    person = [x for x in person if x is not None]
    s["min_person_clearance_m"] = min(person) if person else None
    s["worlds_person_clearance_below_target"] = sum(
        1 for x in person if x < TARGET_PERSON_CLEARANCE_M)
    obstacle = [r["flights"]["obstacles"].get("min_clearance_box_m") for r in flown]
    obstacle = [x for x in obstacle if x is not None]
    s["min_box_clearance_m"] = min(obstacle) if obstacle else None
    s["unaccounted_viewpoints_worlds"] = sum(1 for r in flown if unaccounted_viewpoints(r))
    obs = lambda r: r["flights"]["obstacles"]
    s["ids"] = {
        "collision": [r["world"]["id"] for r in flown if obs(r)["collisions"]],
        "clearance": [r["world"]["id"] for r in flown
                      if obs(r).get("min_clearance_person_m") is not None
                      and obs(r)["min_clearance_person_m"] < TARGET_PERSON_CLEARANCE_M],
        "coverage_people": [r["world"]["id"] for r in flown
                            if obs(r)["coverage"] < TARGET_COVERAGE_PEOPLE],
        "coverage_static": [r["world"]["id"] for r in flown
                            if r["flights"]["static"]["coverage"] < TARGET_COVERAGE_STATIC],
        "unaccounted": [r["world"]["id"] for r in flown if unaccounted_viewpoints(r)],
        "time_ratio": [r["world"]["id"] for r in flown
                       if time_ratio(r) is not None and time_ratio(r) > TARGET_TIME_RATIO],
        "time_out": [r["world"]["id"] for r in flown if obs(r).get("timed_out")],
        "adapt_losses": [r["world"]["id"] for r in flown if adapt_difference(r) is not None
                         and round(adapt_difference(r), TIE_DECIMALS) < 0],
    }
    s["kinds"] = []
    for kind in sorted(s["by_kind"]):
        rs = [r for r in flown if r["world"]["kind"] == kind]
        ratios_k = [x for x in (time_ratio(r) for r in rs) if x is not None]
        person_k = [obs(r)["min_clearance_person_m"] for r in rs
                    if obs(r).get("min_clearance_person_m") is not None]
        s["kinds"].append({
            "kind": kind, "n": len(rs),
            "outcomes": {o: sum(1 for r in rs if obs(r)["outcome"] == o) for o in OUTCOMES},
            "coverage_people": math.fsum(obs(r)["coverage"] for r in rs) / len(rs),
            "coverage_static": math.fsum(r["flights"]["static"]["coverage"] for r in rs) / len(rs),
            "time_ratio": math.fsum(ratios_k) / len(ratios_k) if ratios_k else None,
            "person_clearance_m": min(person_k) if person_k else None,
        })
    diffs = [d for d in (adapt_difference(r) for r in flown) if d is not None]
    s["boxes_n"] = len(diffs)
    s["adapt_mean"], s["adapt_low"], s["adapt_high"] = mean_t_interval(diffs)
    s["adapt_wins"], s["adapt_ties"], s["adapt_losses"] = wins_ties_losses(diffs)
    diffs = [adapt_difference_people(r) for r in flown if r["world"].get("static_boxes", 0) > 0]
    s["people_boxes_n"] = len(diffs)
    s["adapt_people_mean"], s["adapt_people_low"], s["adapt_people_high"] = mean_t_interval(diffs)
    s["adapt_people_wins"], s["adapt_people_ties"], s["adapt_people_losses"] = wins_ties_losses(
        diffs)
    return s


def time_ratio(r):
    static = r["flights"]["static"]["flight_time_s"]
    people = r["flights"]["obstacles"]["flight_time_s"]
    if not static or people is None:
        return None
    return people / static


def adapt_difference(r):
    """Alg. 2's paired coverage difference: the boxes-only flights (None when not flown)."""
    f = r["flights"]
    if "boxes" not in f or "boxes_no_view_adapt" not in f:
        return None
    return f["boxes"]["coverage"] - f["boxes_no_view_adapt"]["coverage"]


def adapt_difference_people(r):
    """The same difference in the flights with people (giving way adds much noise to it)."""
    return r["flights"]["obstacles"]["coverage"] - r["flights"]["no_view_adapt"]["coverage"]


def unaccounted_viewpoints(r):
    """Viewpoints of the plan neither visited nor skipped with a reason in the obstacles flight
    (a time-out leaves some; the target wants none)."""
    f = r["flights"]["obstacles"]
    total = (r.get("plan") or {}).get("viewpoints") or 0
    without_reason = sum(1 for v in f.get("skipped") or [] if not v.get("reason"))
    return max(0, total - f["viewpoints_visited"] - f["viewpoints_skipped"]) + without_reason


def skipped_summary(flight):
    skipped = flight.get("skipped") or []
    if not skipped:
        return "0"
    counts = {}
    for v in skipped:
        c = skip_reason_category(v.get("reason"))
        counts[c] = counts.get(c, 0) + 1
    return "%d: %s" % (len(skipped), "; ".join(
        "%s ×%d" % (c.replace("|", "/"), counts[c]) for c in sorted(counts)))


def collisions_cell(flight):
    k = flight.get("collisions_by_kind") or {}
    if not flight["collisions"]:
        return "0"
    return "%d (%d/%d/%d)" % (flight["collisions"], k.get("person", 0), k.get("box", 0),
                              k.get("wall", 0))


def worlds_note(ids, limit=10):
    """"; worlds: a, b, c and 4 more" for a target's offending worlds ("" when none)."""
    if not ids:
        return ""
    more = " and %d more" % (len(ids) - limit) if len(ids) > limit else ""
    return "; worlds: " + ", ".join(ids[:limit]) + more


def targets(s):
    """[(target, measured, verdict text)] for the issue's targets. On fewer worlds than the
    issue asks for, every verdict says it is provisional."""
    rows = []
    n_office = s["by_kind"].get("office", 0)
    n_th = s["by_kind"].get("tunnel", 0) + s["by_kind"].get("hall", 0)
    enough = n_office >= TARGET_MIN_WORLDS_OFFICE and n_th >= TARGET_MIN_WORLDS_TUNNEL_HALL

    def verdict(met):
        text = "**met**" if met else "**missed**"
        return text if enough else text + " (provisional: too few worlds)"

    zero = s["collision_worlds"] == 0
    measured = "%d collision worlds of %d (offices %d, tunnels + halls %d); 95 %% upper bound %s" % (
        s["collision_worlds"], s["n"], n_office, n_th, fmt(s["collision_upper95"], 4)) + \
        worlds_note(s["ids"]["collision"])
    if zero and enough:
        v = verdict(True)
    elif not zero:
        v = "**missed**: collisions in %d worlds" % s["collision_worlds"]  # Final on any n.
    else:
        v = "**not shown**: no collision, but fewer worlds than the %d offices and %d tunnels " \
            "and halls the target needs" % (TARGET_MIN_WORLDS_OFFICE, TARGET_MIN_WORLDS_TUNNEL_HALL)
    rows.append(("Zero collisions with people or obstacles (≥ %d offices, ≥ %d tunnels and halls)"
                 % (TARGET_MIN_WORLDS_OFFICE, TARGET_MIN_WORLDS_TUNNEL_HALL), measured, v))
    if s["min_person_clearance_m"] is None:
        rows.append(("Minimum clearance to people ≥ %.1f m" % TARGET_PERSON_CLEARANCE_M,
                     "no world with people", "**not shown**"))
    else:
        ok = s["min_person_clearance_m"] >= TARGET_PERSON_CLEARANCE_M
        rows.append(("Minimum clearance to people ≥ %.1f m beyond the drone's radius" %
                     TARGET_PERSON_CLEARANCE_M,
                     "min %s m; %d worlds below" % (fmt(s["min_person_clearance_m"], 3),
                                                   s["worlds_person_clearance_below_target"]) +
                     worlds_note(s["ids"]["clearance"]),
                     verdict(ok)))
    for label, key, target, ids in (
            ("with people", "mean_coverage_people", TARGET_COVERAGE_PEOPLE,
             s["ids"]["coverage_people"]),
            ("without people (static)", "mean_coverage_static", TARGET_COVERAGE_STATIC,
             s["ids"]["coverage_static"])):
        value = s[key]
        below = "; %d worlds below %.2f" % (len(ids), target) + worlds_note(ids) if ids else ""
        rows.append(("Mean coverage %s ≥ %.2f" % (label, target), fmt(value, 4) + below,
                     verdict(value is not None and value >= target) if value is not None
                     else "**not shown**"))
    rows.append(("Every uncovered viewpoint skipped with a reason",
                 "%d worlds with viewpoints neither visited nor skipped with a reason" %
                 s["unaccounted_viewpoints_worlds"] + worlds_note(s["ids"]["unaccounted"]),
                 verdict(s["unaccounted_viewpoints_worlds"] == 0)))
    ratio = s["mean_time_ratio"]
    rows.append(("Mean flight time with people ≤ %.1f× the static flight" % TARGET_TIME_RATIO,
                 fmt(ratio, 3) + ("; %d worlds above %.1f" % (len(s["ids"]["time_ratio"]),
                                                              TARGET_TIME_RATIO) +
                                  worlds_note(s["ids"]["time_ratio"])
                                  if s["ids"]["time_ratio"] else ""),
                 verdict(ratio is not None and ratio <= TARGET_TIME_RATIO)
                 if ratio is not None else "**not shown**"))
    rows.append(("No mission stopped by the time limit",
                 "%d flights with people stopped by it (of them, outcome time-out: %d)" %
                 (s["time_outs"], s["outcomes"]["time_out"]) + worlds_note(s["ids"]["time_out"]),
                 verdict(s["time_outs"] == 0)))
    if s["boxes_n"] >= 2:
        ok = s["adapt_low"] > 0
        rows.append(("View-angle adaptation beats --no-view-adapt on worlds with boxes (their "
                     "boxes without their people; 95 % interval of the paired coverage "
                     "difference above 0)",
                     "mean %s, 95 %% CI [%s, %s] on %d worlds; %d wins, %d ties, %d losses" %
                     (fmt(s["adapt_mean"], 5), fmt(s["adapt_low"], 5), fmt(s["adapt_high"], 5),
                      s["boxes_n"], s["adapt_wins"], s["adapt_ties"], s["adapt_losses"]) +
                     ("; losses in" + worlds_note(s["ids"]["adapt_losses"])[len(";"):]
                      if s["ids"]["adapt_losses"] else ""),
                     verdict(ok)))
    else:
        rows.append(("View-angle adaptation beats --no-view-adapt on worlds with boxes",
                     "%d worlds flown with their boxes alone" % s["boxes_n"],
                     "**not shown**: an interval needs at least two worlds with boxes"))
    return rows


def render_table(results):
    """The Markdown section (deterministic: sorted worlds, fixed rounding, no timestamps)."""
    s = summarize(results)
    settings = results.get("settings", {})
    lines = []
    add = lines.append
    add("## Monte-Carlo evaluation on generated worlds")
    add("")
    add("Generated by `scripts/montecarlo.py table` from a merged `results.json` (do not edit by "
        "hand; docs/montecarlo.md says what each column means). Build: %s, source %s; flight "
        "time limit %s." %
        (settings.get("tool_version", "?"), ", ".join(settings.get("source_commits", ["?"])),
         "%s s (fixed)" % fmt(settings["max_time_s"], 1) if settings.get("max_time_s") else
         "120 s + %s × the plan's estimate" % fmt(settings.get("max_time_factor"), 1)))
    add("Worlds: %d flown%s%s." % (
        s["n"], ", %d failed (listed below, not counted)" % s["failed"] if s["failed"] else "",
        ", %d expected but missing" % s["missing"] if s["missing"] else ""))
    add("")
    add("### Targets of issue 12")
    add("")
    add("| target | measured | verdict |")
    add("|---|---|---|")
    for t, m, v in targets(s):
        add("| %s | %s | %s |" % (t, m, v))
    add("")
    add("### Totals")
    add("")
    add("| quantity | value |")
    add("|---|---:|")
    for o in OUTCOMES:
        frac = s["outcomes"][o] / s["n"] if s["n"] else None
        add("| outcome %s | %d (%s) |" % (o.replace("_", " "), s["outcomes"][o], fmt(frac, 3)))
    add("| collision rate, exact one-sided 95 %% upper bound | %d/%d, ≤ %s |" %
        (s["collision_worlds"], s["n"], fmt(s["collision_upper95"], 4)))
    add("| worlds with a collision in the static flight | %d |" % s["collisions_static_worlds"])
    add("| worlds with a collision with --no-view-adapt | %d |" % s["collisions_no_adapt_worlds"])
    add("| mean coverage with people | %s |" % fmt(s["mean_coverage_people"], 4))
    add("| mean coverage without people (static) | %s |" % fmt(s["mean_coverage_static"], 4))
    add("| mean flight time ratio (with people / static) | %s |" % fmt(s["mean_time_ratio"], 3))
    add("| minimum clearance to people [m] | %s |" % fmt(s["min_person_clearance_m"], 3))
    add("| minimum clearance to boxes [m] | %s |" % fmt(s["min_box_clearance_m"], 3))
    add("| adapt − no-adapt coverage, boxes without people: mean, 95 %% t-interval | %s [%s, %s] "
        "(n = %d) |" % (fmt(s["adapt_mean"], 5), fmt(s["adapt_low"], 5), fmt(s["adapt_high"], 5),
                        s["boxes_n"]))
    add("| adapt vs no-adapt, boxes without people: wins / ties / losses | %d / %d / %d |" %
        (s["adapt_wins"], s["adapt_ties"], s["adapt_losses"]))
    add("| adapt − no-adapt coverage, boxes and people: mean, 95 %% t-interval | %s [%s, %s] "
        "(n = %d) |" % (fmt(s["adapt_people_mean"], 5), fmt(s["adapt_people_low"], 5),
                        fmt(s["adapt_people_high"], 5), s["people_boxes_n"]))
    add("| adapt vs no-adapt, boxes and people: wins / ties / losses | %d / %d / %d |" %
        (s["adapt_people_wins"], s["adapt_people_ties"], s["adapt_people_losses"]))
    add("")
    add("### By kind")
    add("")
    add("| kind | worlds | completed | with skips | collision | time-out | mean coverage people "
        "| mean coverage static | mean time ratio | min clearance people [m] |")
    add("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k in s["kinds"]:
        add("| %s | %d | %d | %d | %d | %d | %s | %s | %s | %s |" % (
            k["kind"], k["n"], k["outcomes"]["completed"], k["outcomes"]["completed_with_skips"],
            k["outcomes"]["collision"], k["outcomes"]["time_out"], fmt(k["coverage_people"], 4),
            fmt(k["coverage_static"], 4), fmt(k["time_ratio"], 3),
            fmt(k["person_clearance_m"], 3)))
    add("")
    add("### Per world")
    add("")
    add("Coverage *static* is the world without obstacles; *people* the world with its boxes and "
        "people (Vantage as designed); *no-adapt* the same with `--no-view-adapt`; *boxes* and "
        "*boxes no-adapt* the world with its boxes and without its people, with and without "
        "`--no-view-adapt` (worlds with boxes only). Collisions "
        "and clearances are of the flight with people; collisions as total (person/box/wall). "
        "Time ratio = flight time with people / static flight time.")
    add("")
    add("| world | kind | seed | boxes | people | viewpoints | coverage static | coverage people "
        "| coverage no-adapt | coverage boxes | coverage boxes no-adapt | collisions "
        "| min clearance people [m] | min clearance boxes [m] "
        "| min clearance walls [m] | flight static [s] | flight people [s] | time ratio "
        "| give-way [s] | skipped | outcome |")
    add("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:"
        "|---:|---|---|")
    for r in results["worlds"]:
        w = r["world"]
        if r.get("error"):
            add("| %s | %s | %d | | | | failed at %s: %s | | | | | | | | | | | | | | failed |" %
                (w["id"], w["kind"], w["seed"], r["error"]["step"],
                 r["error"]["message"].replace("|", "/")))
            continue
        st, ob, na = (r["flights"][k] for k in ("static", "obstacles", "no_view_adapt"))
        bx, bn = (r["flights"].get(k, {}) for k in ("boxes", "boxes_no_view_adapt"))
        add("| %s | %s | %d | %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s "
            "| %s | %s | %s | %s | %s |" % (
                w["id"], w["kind"], w["seed"], w.get("static_boxes", 0), w.get("people", 0),
                (r.get("plan") or {}).get("viewpoints", "–"), fmt(st["coverage"], 4),
                fmt(ob["coverage"], 4), fmt(na["coverage"], 4), fmt(bx.get("coverage"), 4),
                fmt(bn.get("coverage"), 4), collisions_cell(ob),
                fmt(ob.get("min_clearance_person_m"), 3), fmt(ob.get("min_clearance_box_m"), 3),
                fmt(ob.get("min_clearance_wall_m"), 3), fmt(st["flight_time_s"], 1),
                fmt(ob["flight_time_s"], 1), fmt(time_ratio(r), 3), fmt(ob["give_way_s"], 1),
                skipped_summary(ob), ob["outcome"].replace("_", " ")))
    with_skips = [r for r in results["worlds"]
                  if not r.get("error") and r["flights"]["obstacles"].get("skipped")]
    if with_skips:
        add("")
        add("### Skipped viewpoints (flight with people)")
        add("")
        for r in with_skips:
            items = ["%s: %s" % (v["id"], (v.get("reason") or "no reason given").replace("|", "/"))
                     for v in r["flights"]["obstacles"]["skipped"]]
            add("- %s: %s" % (r["world"]["id"], "; ".join(items)))
    if results.get("missing"):
        add("")
        add("Missing worlds (expected by a shard's manifest, no result): %s." %
            ", ".join(results["missing"]))
    return "\n".join(lines) + "\n"


BEGIN_MARK = "<!-- montecarlo:begin (scripts/montecarlo.py table --section) -->"
END_MARK = "<!-- montecarlo:end -->"


def replace_section(text, section):
    """`text` with the part between the markers replaced by `section` (appended at the end,
    with markers, when there are none)."""
    begin, end = text.find(BEGIN_MARK), text.find(END_MARK)
    block = BEGIN_MARK + "\n" + section + END_MARK
    if begin >= 0 and end > begin:
        return text[:begin] + block + text[end + len(END_MARK):]
    if begin >= 0 or end >= 0:
        raise MonteCarloError("only one of the montecarlo markers is present; fix the file")
    return text.rstrip("\n") + "\n\n" + block + "\n"


def write_text_atomically(path, text):
    tmp = "%s.tmp-%d" % (path, os.getpid())
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def cmd_table(args):
    results = read_json(args.results)
    if results.get("format") != RESULTS_FORMAT:
        raise MonteCarloError("%s: not a merged results file (run montecarlo.py merge)" %
                              args.results)
    section = render_table(results)
    if args.markdown:
        write_text_atomically(args.markdown, "# Results: Monte-Carlo evaluation\n\n" + section)
    if args.section:
        with open(args.section, encoding="utf-8") as f:
            text = f.read()
        write_text_atomically(args.section, replace_section(text, section))
    if not args.markdown and not args.section:
        sys.stdout.write(section)
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="montecarlo.py", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="plan and fly the worlds of one shard")
    run.add_argument("--kinds", default=",".join(KINDS), help="comma-separated (default all)")
    run.add_argument("--count", type=int, default=1, help="worlds per kind (default 1)")
    run.add_argument("--seed-start", type=int, default=1, help="first seed (default 1)")
    run.add_argument("--scenarios", help="comma-separated scenario files to fly instead of "
                     "generated worlds (bundled/shared maps get their samples/ config)")
    run.add_argument("--out", required=True, help="run folder (created; resumed if it exists)")
    run.add_argument("--jobs", type=int, default=2, help="worlds at a time (default 2)")
    run.add_argument("--shard", default="0/1", help="K/N: fly world i when i mod N == K")
    run.add_argument("--vantage", help="the vantage binary (default build/cli/vantage)")
    run.add_argument("--max-time-factor", type=float, default=5.0,
                     help="flight time limit = 120 s + F x the plan's estimate (default 5)")
    run.add_argument("--max-time", type=float, default=0.0,
                     help="a fixed flight time limit [s] instead (smoke tests; default 0 = off)")
    run.add_argument("--wall-timeout", type=float, default=0.0,
                     help="kill a vantage call after this many wall seconds (default 0 = never)")
    run.set_defaults(func=cmd_run)
    merge = sub.add_parser("merge", help="merge run folders (shards) into one results.json")
    merge.add_argument("dirs", nargs="+")
    merge.add_argument("-o", "--output", required=True)
    merge.set_defaults(func=cmd_merge)
    table = sub.add_parser("table", help="write the Markdown table of a results.json")
    table.add_argument("results")
    table.add_argument("--markdown", help="write a whole Markdown file")
    table.add_argument("--section", help="replace the marked section of this Markdown file")
    table.set_defaults(func=cmd_table)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except MonteCarloError as e:
        print("montecarlo: error: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
