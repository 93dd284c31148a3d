"""Tests of scripts/montecarlo.py: its statistics and bookkeeping as pure functions, and its
orchestration (run, resume, shards, merge, table) on tests/scripts/fake_vantage.py, a test
double of the vantage CLI that writes canned files (no simulation, no network, about a
second). Run: python3 -m unittest discover -s tests/scripts (CTest: montecarlo_script_test).
"""

import importlib.util
import json
import math
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "montecarlo.py")
FAKE = os.path.join(HERE, "fake_vantage.py")

sys.dont_write_bytecode = True  # No __pycache__ in the source tree.
spec = importlib.util.spec_from_file_location("montecarlo", SCRIPT)
mc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mc)


class StatisticsTest(unittest.TestCase):
    def test_clopper_pearson_zero_events_is_the_closed_form(self):
        for n in (1, 10, 100, 200, 300):
            self.assertAlmostEqual(mc.clopper_pearson_upper(0, n), 1 - 0.05 ** (1 / n), places=12)
        # The example: 0 collisions in 200 worlds bounds the rate at about 1.5 %.
        self.assertAlmostEqual(mc.clopper_pearson_upper(0, 200), 0.01487, places=5)
        # About 3/n (the rule of three).
        self.assertLess(abs(mc.clopper_pearson_upper(0, 300) * 300 - 3.0), 0.02)

    def test_clopper_pearson_with_events_solves_the_binomial_tail(self):
        for x, n in ((1, 10), (3, 50), (10, 200), (99, 100)):
            p = mc.clopper_pearson_upper(x, n)
            self.assertAlmostEqual(mc.binomial_cdf(x, n, p), 0.05, places=9)
            self.assertGreater(p, x / n)
        # Published value: 1 event in 10 trials, one-sided 95 % upper bound 0.3942.
        self.assertAlmostEqual(mc.clopper_pearson_upper(1, 10), 0.39416, places=4)
        self.assertEqual(mc.clopper_pearson_upper(5, 5), 1.0)
        with self.assertRaises(ValueError):
            mc.clopper_pearson_upper(0, 0)

    def test_t_quantiles_match_the_tables(self):
        # Two-sided 95 % critical values of Student's t (any statistics table).
        for df, t in ((1, 12.7062), (2, 4.3027), (5, 2.5706), (10, 2.2281), (30, 2.0423),
                      (100, 1.9840), (1000, 1.9623)):
            self.assertAlmostEqual(mc.student_t_quantile(0.975, df), t, places=3)
        self.assertAlmostEqual(mc.student_t_quantile(0.025, 10), -2.2281, places=3)
        self.assertAlmostEqual(mc.student_t_quantile(0.5, 7), 0.0, places=9)
        self.assertAlmostEqual(mc.student_t_cdf(0.0, 3), 0.5, places=12)

    def test_t_interval(self):
        mean, low, high = mc.mean_t_interval([1.0, 2.0, 3.0, 4.0, 5.0])
        half = 2.7764451051977987 * math.sqrt(2.5 / 5)  # t(0.975, 4) * s / sqrt(n)
        self.assertAlmostEqual(mean, 3.0)
        self.assertAlmostEqual(low, 3.0 - half, places=6)
        self.assertAlmostEqual(high, 3.0 + half, places=6)
        self.assertEqual(mc.mean_t_interval([0.5]), (0.5, None, None))
        self.assertEqual(mc.mean_t_interval([]), (None, None, None))

    def test_wins_ties_losses_at_the_table_rounding(self):
        self.assertEqual(mc.wins_ties_losses([0.01, 0.00004, -0.00004, -0.2, 0.0, 0.0002]),
                         (2, 3, 1))


class OutcomeTest(unittest.TestCase):
    def test_exactly_one_outcome_collision_first(self):
        self.assertEqual(mc.classify_outcome(0, False, 0), "completed")
        self.assertEqual(mc.classify_outcome(0, False, 2), "completed_with_skips")
        self.assertEqual(mc.classify_outcome(0, True, 2), "time_out")
        self.assertEqual(mc.classify_outcome(3, True, 2), "collision")

    def test_report_outcome_checks_the_report(self):
        r = {"collisions": 0, "timed_out": True, "viewpoints_skipped": 0, "outcome": "time_out"}
        self.assertEqual(mc.report_outcome(r), "time_out")
        r["outcome"] = "completed"
        with self.assertRaises(mc.MonteCarloError):
            mc.report_outcome(r)
        with self.assertRaises(mc.MonteCarloError):  # A report from before the new fields.
            mc.report_outcome({"collisions": 0, "viewpoints_skipped": 0})

    def test_skip_reason_categories(self):
        self.assertEqual(mc.skip_reason_category("blocked (occupied) and no reachable free pose"),
                         "blocked")
        self.assertEqual(mc.skip_reason_category("no plan after 3 attempts: no guide"),
                         "no plan after 3 attempts")
        self.assertEqual(mc.skip_reason_category(""), "no reason given")


def flown(wid, outcome, timed_out):
    people = {"outcome": outcome, "timed_out": timed_out, "coverage": 0.99,
              "collisions": 1 if outcome == "collision" else 0, "flight_time_s": 200.0,
              "viewpoints_skipped": 0, "viewpoints_visited": 10, "skipped": [],
              "min_clearance_person_m": 0.5, "min_clearance_box_m": 0.5}
    r = result(wid)
    r["plan"] = {"viewpoints": 10}
    r["flights"] = {"obstacles": people,
                    "static": {"coverage": 1.0, "collisions": 0, "flight_time_s": 100.0},
                    "no_view_adapt": {"coverage": 0.99, "collisions": 0}}
    return r


class TimeOutTest(unittest.TestCase):
    def test_a_flight_stopped_by_its_limit_counts_whatever_its_outcome(self):
        results = {"worlds": [flown("office-000001", "collision", True),
                              flown("office-000002", "time_out", True),
                              flown("office-000003", "completed", False)]}
        s = mc.summarize(results)
        self.assertEqual(s["outcomes"]["time_out"], 1)  # Outcomes sum to one per world...
        self.assertEqual(s["time_outs"], 2)  # ... but the target counts every stopped flight.
        self.assertEqual(s["ids"]["time_out"], ["office-000001", "office-000002"])


class ShardTest(unittest.TestCase):
    def test_round_robin_covers_every_world_once(self):
        worlds = mc.world_list(["office", "tunnel", "hall"], 7, 1)
        self.assertEqual(len(worlds), 21)
        self.assertEqual(worlds[0]["id"], "office-000001")
        self.assertEqual(worlds[7]["id"], "tunnel-000001")
        for n in (1, 2, 4, 10, 30):
            seen = []
            for k in range(n):
                seen += [w["id"] for w in mc.shard_worlds(worlds, k, n)]
            self.assertEqual(sorted(seen), sorted(w["id"] for w in worlds))
        self.assertEqual([w["index"] for w in mc.shard_worlds(worlds, 2, 10)], [2, 12])

    def test_parse_shard(self):
        self.assertEqual(mc.parse_shard("3/10"), (3, 10))
        for bad in ("10/10", "1", "-1/3", "a/b", "0/0"):
            with self.assertRaises(mc.MonteCarloError):
                mc.parse_shard(bad)

    def test_static_variant_and_time_limit(self):
        s = {"name": "x", "static_obstacles": [1], "dynamic_obstacles": [2], "start": [0, 0, 1]}
        v = mc.static_variant(s)
        self.assertEqual((v["static_obstacles"], v["dynamic_obstacles"]), ([], []))
        self.assertEqual(s["static_obstacles"], [1])  # The original is untouched.
        self.assertEqual(mc.flight_time_limit_s(100.0, 5.0), 620.0)

    def test_section_between_markers(self):
        text = "# Results\n\nold\n"
        once = mc.replace_section(text, "table 1\n")
        self.assertIn(mc.BEGIN_MARK + "\ntable 1\n" + mc.END_MARK, once)
        twice = mc.replace_section(once, "table 2\n")
        self.assertNotIn("table 1", twice)
        self.assertTrue(twice.startswith("# Results\n\nold\n"))


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def text_of(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def result(wid, kind="office", seed=1, version="vantage 0.1.0"):
    return {"format": mc.RESULT_FORMAT, "version": mc.FORMAT_VERSION,
            "world": {"id": wid, "kind": kind, "seed": seed}, "tool_version": version,
            "source_commit": "abc", "max_time_factor": 5.0, "max_time_s": None, "error": None}


class MergeTest(unittest.TestCase):
    def test_merge_sorts_and_lists_missing_worlds(self):
        manifest = {"worlds": {"kinds": ["office"], "count": 3, "seed_start": 1}}
        merged = mc.merge_results([("a", manifest, [result("office-000003", seed=3)]),
                                   ("b", manifest, [result("office-000001")])])
        self.assertEqual([r["world"]["id"] for r in merged["worlds"]],
                         ["office-000001", "office-000003"])
        self.assertEqual(merged["missing"], ["office-000002"])

    def test_merge_refuses_duplicates(self):
        with self.assertRaisesRegex(mc.MonteCarloError, "office-000001 is in both a and b"):
            mc.merge_results([("a", None, [result("office-000001")]),
                              ("b", None, [result("office-000001")])])

    def test_same_build(self):
        self.assertTrue(mc.same_build(("s1", "c1"), ("s1", "c2")))  # One binary, tree moved on.
        self.assertTrue(mc.same_build(("s1", "c1"), ("s2", "c1")))  # One commit, two hosts.
        self.assertFalse(mc.same_build(("s1", "c1-dirty"), ("s2", "c1-dirty")))
        self.assertFalse(mc.same_build(("s1", "unknown"), ("s2", "unknown")))
        self.assertFalse(mc.same_build(("s1", "c1"), ("s2", "c2")))

    def test_merge_refuses_another_build(self):
        a, b = result("office-000001"), result("office-000002", seed=2)
        a["vantage_sha256"], b["vantage_sha256"] = "s1", "s2"
        b["source_commit"] = "def"
        with self.assertRaisesRegex(mc.MonteCarloError, "same vantage build"):
            mc.merge_results([("a", None, [a]), ("b", None, [b])])
        b["source_commit"] = "abc"  # The same commit built elsewhere merges.
        merged = mc.merge_results([("a", None, [a]), ("b", None, [b])])
        self.assertEqual(merged["settings"]["source_commits"], ["abc"])

    def test_merge_refuses_mixed_versions(self):
        with self.assertRaisesRegex(mc.MonteCarloError, "same vantage build"):
            mc.merge_results([("a", None, [result("office-000001")]),
                              ("b", None, [result("office-000002", seed=2,
                                                  version="vantage 0.2.0")])])


class OrchestrationTest(unittest.TestCase):
    """run / resume / shards / merge / table on the fake vantage (a test double)."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="montecarlo_test_")
        self.fake = os.path.join(self.tmp, "vantage")
        shutil.copy(FAKE, self.fake)
        os.chmod(self.fake, os.stat(self.fake).st_mode | stat.S_IXUSR)
        self.log = os.path.join(self.tmp, "calls.txt")
        self.env = dict(os.environ, FAKE_VANTAGE_LOG=self.log)
        self.env.pop("FAKE_VANTAGE_KILL_SIM", None)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def script(self, *args, env=None):
        return subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True,
                              text=True, env=env or self.env, timeout=120)

    def run_shard(self, out, shard, count=2, kinds="office,tunnel", env=None, jobs="2"):
        return self.script("run", "--kinds", kinds, "--count", str(count), "--seed-start", "4",
                           "--out", out, "--jobs", jobs, "--shard", shard, "--vantage",
                           self.fake, env=env)

    def calls(self):
        with open(self.log) as f:
            return [l.strip() for l in f]

    def test_interrupted_run_resumes_without_redoing_finished_cells(self):
        out = os.path.join(self.tmp, "run")
        # office-000004 has boxes (five flights): dies in the second world's 2nd flight.
        env = dict(self.env, FAKE_VANTAGE_KILL_SIM="7")
        r = self.run_shard(out, "0/1", env=env, jobs="1")
        self.assertEqual(r.returncode, 130, r.stderr)
        done = [w for w in os.listdir(os.path.join(out, "worlds"))
                if os.path.exists(os.path.join(out, "worlds", w, "result.json"))]
        self.assertEqual(done, ["office-000004"])
        # The unfinished world has its plan and first flight, but no result.
        partial = os.path.join(out, "worlds", "office-000005")
        self.assertTrue(os.path.exists(os.path.join(partial, "flights", "static", "report.json")))
        self.assertFalse(os.path.exists(os.path.join(partial, "result.json")))
        before = self.calls()
        r = self.run_shard(out, "0/1", jobs="1")
        self.assertEqual(r.returncode, 0, r.stderr)
        after = self.calls()[len(before):]
        # office-000004 is not touched again; office-000005 only flies its missing flights,
        # among them the boxes-only pair (it has boxes).
        self.assertEqual(after.count("plan"), 2)  # The two tunnels.
        self.assertEqual(after[:4], ["sim obstacles", "sim no_view_adapt", "sim boxes",
                                     "sim boxes_no_view_adapt"])
        self.assertNotIn("generate office 4", after)
        self.assertNotIn("generate office 5", after)
        # The resumed world's cost still lists the steps of the first run.
        cost = load(os.path.join(partial, "cost.json"))
        self.assertEqual(sorted(cost["steps"]), ["generate", "plan", "sim_boxes",
                                                 "sim_boxes_no_view_adapt", "sim_no_view_adapt",
                                                 "sim_obstacles", "sim_static"])
        self.assertEqual(cost["steps"]["sim_static"]["real_time_factor"], 10.0)
        # A third run has nothing to do.
        r = self.run_shard(out, "0/1")
        self.assertEqual(r.returncode, 0)
        self.assertIn("4 done before, 0 to fly", r.stderr)

    def test_shards_merge_and_table(self):
        a, b = os.path.join(self.tmp, "s0"), os.path.join(self.tmp, "s1")
        self.assertEqual(self.run_shard(a, "0/2", count=3, kinds="office,hall").returncode, 0)
        self.assertEqual(self.run_shard(b, "1/2", count=3, kinds="office,hall").returncode, 0)
        ids_a = sorted(os.listdir(os.path.join(a, "worlds")))
        ids_b = sorted(os.listdir(os.path.join(b, "worlds")))
        self.assertEqual(ids_a, ["hall-000005", "office-000004", "office-000006"])
        self.assertEqual(ids_b, ["hall-000004", "hall-000006", "office-000005"])
        # The generator's static.json is flown when it exists; otherwise a derived copy.
        self.assertFalse(os.path.exists(os.path.join(a, "worlds", "office-000004",
                                                     "static.scenario.json")))
        derived = load(os.path.join(b, "worlds", "office-000005", "static.scenario.json"))
        self.assertEqual((derived["static_obstacles"], derived["dynamic_obstacles"]), ([], []))
        self.assertTrue(os.path.isfile(derived["reference_map"]))
        results = os.path.join(self.tmp, "results.json")
        r = self.script("merge", a, b, "-o", results)
        self.assertEqual(r.returncode, 0, r.stderr)
        merged = load(results)
        self.assertEqual(len(merged["worlds"]), 6)
        self.assertEqual(merged["missing"], [])
        w = merged["worlds"][0]["flights"]["obstacles"]
        self.assertEqual(w["outcome"], "completed_with_skips")
        self.assertNotIn("real_time_factor", w)  # Wall-clock values stay out of results.json.
        # Every flight got the limit from the plan's estimate: 120 s + 5 x 100 s.
        report = load((os.path.join(a, "worlds", "office-000004", "flights", "static",
                                             "report.json")))
        self.assertEqual(report["max_time_s_seen"], 620.0)
        md = os.path.join(self.tmp, "table.md")
        self.assertEqual(self.script("table", results, "--markdown", md).returncode, 0)
        text = text_of(md)
        self.assertIn("| office-000005 | office | 5 |", text)
        self.assertIn("| outcome collision | 2 (0.333) |", text)  # Seed 5 collides (canned).
        self.assertIn("2/6, ≤ 0.", text)
        self.assertIn("**missed**: collisions in 2 worlds", text)
        self.assertIn("- office-000004: 4: leg timed out", text)
        # Alg. 2's paired test uses the boxes-only flights of the four worlds with boxes
        # (seeds 4 and 5); seed 6 has none and flies neither.
        self.assertIn("| adapt vs no-adapt, boxes without people: wins / ties / losses "
                      "| 4 / 0 / 0 |", text)
        self.assertIn("| adapt vs no-adapt, boxes and people: wins / ties / losses | 4 / 0 / 0 |",
                      text)
        self.assertIn("on 4 worlds; 4 wins, 0 ties, 0 losses | **met**", text)
        self.assertFalse(os.path.exists(os.path.join(a, "worlds", "office-000006", "flights",
                                                     "boxes")))
        boxes = load(os.path.join(b, "worlds", "office-000005", "boxes.scenario.json"))
        self.assertEqual(boxes["dynamic_obstacles"], [])
        self.assertEqual(len(boxes["static_obstacles"]), 2)
        # Deterministic: the same results give the same bytes.
        md2 = os.path.join(self.tmp, "table2.md")
        self.script("table", results, "--markdown", md2)
        self.assertEqual(text_of(md2), text)
        # Merging a shard twice is refused with a clear error and no output.
        again = os.path.join(self.tmp, "again.json")
        r = self.script("merge", a, b, a, "-o", again)
        self.assertEqual(r.returncode, 2)
        self.assertIn("montecarlo: error: world", r.stderr)
        self.assertFalse(os.path.exists(again))

    def test_failed_world_is_final_and_listed(self):
        out = os.path.join(self.tmp, "fail")
        r = self.script("run", "--kinds", "hall", "--count", "1", "--seed-start", "13", "--out",
                        out, "--vantage", self.fake)
        self.assertEqual(r.returncode, 0, r.stderr)
        res = load((os.path.join(out, "worlds", "hall-000013", "result.json")))
        self.assertEqual(res["error"]["step"], "generate")
        self.assertIn("made-up generator failure", res["error"]["message"])

    def test_resume_refuses_another_build(self):
        out = os.path.join(self.tmp, "v")
        self.assertEqual(self.run_shard(out, "0/1", count=1, kinds="office").returncode, 0)
        env = dict(self.env, FAKE_VANTAGE_VERSION="vantage 0.2.0")
        r = self.run_shard(out, "0/1", count=1, kinds="office", env=env)
        self.assertEqual(r.returncode, 2)
        self.assertIn("same vantage build", r.stderr)
        # Another binary with the same version (a rebuild) is refused too.
        with open(self.fake, "a") as f:
            f.write("# rebuilt\n")
        r = self.run_shard(out, "0/1", count=1, kinds="office")
        self.assertEqual(r.returncode, 2)
        self.assertIn("another vantage binary", r.stderr)


def boxes_ply(boxes):
    """ASCII PLY of axis-aligned boxes (x0, y0, z0, x1, y1, z1), faces wound outwards."""
    faces = ((0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4), (2, 6, 3),
             (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5))
    verts, tris = [], []
    for b in boxes:
        base = len(verts)
        for i in range(8):
            verts.append("%g %g %g" % (b[3] if i & 1 else b[0], b[4] if i & 2 else b[1],
                                       b[5] if i & 4 else b[2]))
        tris += ["3 %d %d %d" % (base + t[0], base + t[1], base + t[2]) for t in faces]
    return ("ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
            "end_header\n" % (len(verts), len(tris)) + "\n".join(verts + tris) + "\n")


@unittest.skipUnless(os.environ.get("VANTAGE_BIN"), "set VANTAGE_BIN to the real vantage")
class SmokeTest(unittest.TestCase):
    """End to end with the real vantage (CTest: montecarlo_smoke_test): one small room with a
    box and a walking person, planned and flown three times with a 20 s time limit. Checks the
    plumbing (files, fields, outcome rule, resume), not the flight stack's results."""

    def test_one_room_end_to_end(self):
        tmp = tempfile.mkdtemp(prefix="montecarlo_smoke_")
        try:
            room = [(-0.2, -0.2, 0, 8.2, 0, 2.5), (-0.2, 6, 0, 8.2, 6.2, 2.5),
                    (-0.2, 0, 0, 0, 6, 2.5), (8, 0, 0, 8.2, 6, 2.5)]
            with open(os.path.join(tmp, "room.ply"), "w") as f:
                f.write(boxes_ply(room))
            scenario = {"format": "vantage.scenario", "version": 1, "name": "smoke_room",
                        "reference_map": "room.ply", "start": [4.0, 4.0, 1.0],
                        "static_obstacles": [{"center": [2.5, 0.5, 0.6], "size": [0.8, 0.6, 1.2],
                                              "yaw": 0.0}],
                        "dynamic_obstacles": [{"size": [0.5, 0.5, 1.8], "speed": 0.5,
                                               "waypoints": [[1.5, 2.5, 0.0], [6.5, 2.5, 0.0]],
                                               "loop": False}]}
            path = os.path.join(tmp, "smoke_room.json")
            with open(path, "w") as f:
                json.dump(scenario, f)
            out = os.path.join(tmp, "run")
            args = [sys.executable, SCRIPT, "run", "--scenarios", path, "--out", out,
                    "--max-time", "20", "--vantage", os.environ["VANTAGE_BIN"]]
            r = subprocess.run(args, capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr)
            res = load(os.path.join(out, "worlds", "given-smoke_room", "result.json"))
            self.assertIsNone(res["error"])
            self.assertEqual(res["plan"]["max_time_s"], 20.0)
            self.assertEqual(res["world"]["static_boxes"], 1)
            self.assertEqual(res["world"]["people"], 1)
            for name in ("static", "obstacles", "no_view_adapt"):
                f = res["flights"][name]
                self.assertEqual(f["outcome"], mc.classify_outcome(
                    f["collisions"], f["timed_out"], f["viewpoints_skipped"]))
                self.assertLessEqual(f["flight_time_s"], 20.1)
                self.assertTrue(0.0 <= f["coverage"] <= 1.0)
            # The static flight has no people and no boxes to measure.
            self.assertIsNone(res["flights"]["static"]["min_clearance_person_m"])
            self.assertIsNotNone(res["flights"]["obstacles"]["min_clearance_person_m"])
            # Resuming finds the world done.
            r = subprocess.run(args, capture_output=True, text=True, timeout=60)
            self.assertIn("1 done before, 0 to fly", r.stderr)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
