"""Tests of scripts/fault_table.py (docs/reliability.md, "Fault injection in simulation").

FaultTableTest: the reaction labels, seed and row selection, and the table written from canned
cells (no simulation). FaultTableSmokeTest: with the real vantage (VANTAGE_BIN), one small room
flown without a fault and with a LiDAR dropout, then the table.
"""
import argparse
import importlib.util
import json
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_montecarlo import boxes_ply  # noqa: E402  (the same room writer)

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "fault_table.py")


def load():
    spec = importlib.util.spec_from_file_location("fault_table", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def event(t, name, detail):
    return {"type": "event", "t": t, "event": name, "viewpoint": 0, "detail": detail}


def write_cell(ft, work, world, fault, seed, collisions, clearance, coverage, events, faults):
    out = ft.cell_dir(work, world, fault, seed)
    os.makedirs(out)
    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump({"collisions": collisions, "min_clearance_m": clearance, "coverage": coverage,
                   "viewpoints_visited": 3, "viewpoints_skipped": 0, "faults": faults}, f)
    with open(os.path.join(out, "flight_log.jsonl"), "w") as f:
        for e in events:
            f.write(json.dumps(e) + "\n")
        f.write(json.dumps({"type": "summary", "t": 150.0}) + "\n")


class FaultTableTest(unittest.TestCase):
    def setUp(self):
        self.ft = load()

    def test_reaction_names_what_the_executor_did_after_the_fault(self):
        events = [event(10.0, "fallback", "lidar dropout: braking"),  # Before the fault.
                  event(40.5, "fallback", "lidar scan refused: 5760 of 5760 returns"),
                  event(41.0, "fallback", "people guard: track 0 at 1.2 m"),
                  event(41.0, "sensor_dropout", "lidar"),
                  event(41.0, "fallback", "lidar dropout: braking and hovering"),
                  event(70.0, "fallback", "state estimate jumped by 1 m")]  # After the window.
        self.assertEqual(self.ft.reaction(events, 40.0, 60.0, False),
                         "scans refused, brake and hover")
        self.assertEqual(self.ft.reaction(events, 40.0, 60.0, True),
                         "scans refused, people guard, brake and hover")
        self.assertEqual(self.ft.reaction([], 40.0, 60.0, False), "none logged")

    def test_seeds_and_rows_are_selected_by_name(self):
        self.assertEqual(self.ft.parse_seeds("1-3"), [1, 2, 3])
        self.assertEqual(self.ft.parse_seeds("2,5"), [2, 5])
        rows = self.ft.select(self.ft.FAULTS, "none,lidar_dropout_5_s")
        self.assertEqual([r[0] for r in rows], ["none", "lidar dropout 5 s"])
        self.assertEqual(len(self.ft.select(self.ft.FAULTS, "")), len(self.ft.FAULTS))

    def test_the_table_counts_collisions_and_compares_with_the_flight_without_a_fault(self):
        work = tempfile.mkdtemp(prefix="fault_table_")
        try:
            ft = self.ft
            ft.WORLDS = [("room", "m.mission.json", "s.json", None)]
            ft.FAULTS = [("none", None), ("lidar dropout 5 s", "lidar-dropout@40:5"),
                         ("person steps in", "person-steps-in@40")]
            write_cell(ft, work, "room", "none", 1, 0, 0.2, 0.50, [], [])
            write_cell(ft, work, "room", "lidar dropout 5 s", 1, 0, 0.25, 0.45,
                       [event(40.6, "fallback", "lidar dropout: braking")],
                       [{"fault": "lidar-dropout@40:5", "started": True, "detail": "x"}])
            write_cell(ft, work, "room", "person steps in", 1, 1, -0.1, 0.40, [],
                       [{"fault": "person-steps-in@40", "started": True,
                         "detail": "not placed: no free place"}])
            docs = os.path.join(work, "doc.md")
            with open(docs, "w") as f:
                f.write("head\n<!-- faults:begin -->\nold\n<!-- faults:end -->\ntail\n")
            ft.cmd_table(argparse.Namespace(work=work, seeds="1", docs=docs))
            with open(docs) as f:
                text = f.read()
            self.assertTrue(text.startswith("head\n<!-- faults:begin -->\n"))
            self.assertTrue(text.endswith("<!-- faults:end -->\ntail\n"))
            self.assertNotIn("old", text)
            self.assertIn("| lidar dropout 5 s | room | 1 | 0 | 0.250 | 0.450 | -0.050 | 3.0 | "
                          "brake and hover |", text)
            self.assertIn("| person steps in | room | 1 | **1** | -0.100 |", text)
            self.assertIn("(seed 1: not placed: no free place)", text)
            self.assertIn("Cells: 3; with a collision: 1 (person steps in in room).", text)
        finally:
            shutil.rmtree(work)


@unittest.skipUnless(os.environ.get("VANTAGE_BIN"), "set VANTAGE_BIN to the real vantage")
class FaultTableSmokeTest(unittest.TestCase):
    """The grid's plumbing end to end on one small room: plan, two 20 s flights, the table."""

    def test_one_room_two_rows(self):
        ft = load()
        work = tempfile.mkdtemp(prefix="fault_table_smoke_")
        try:
            room = [(-0.2, -0.2, 0, 8.2, 0, 2.5), (-0.2, 6, 0, 8.2, 6.2, 2.5),
                    (-0.2, 0, 0, 0, 6, 2.5), (8, 0, 0, 8.2, 6, 2.5)]
            with open(os.path.join(work, "room.ply"), "w") as f:
                f.write(boxes_ply(room))
            with open(os.path.join(work, "room.json"), "w") as f:
                json.dump({"format": "vantage.scenario", "version": 1, "name": "room",
                           "reference_map": "room.ply", "start": [4.0, 4.0, 1.0],
                           "static_obstacles": [], "dynamic_obstacles": []}, f)
            with open(os.path.join(work, "config.json"), "w") as f:
                f.write("{}")
            ft.WORLDS = [("room", os.path.join(work, "room.ply"), os.path.join(work, "room.json"),
                          os.path.join(work, "config.json"))]
            ft.FAULTS = [("none", None), ("lidar dropout 5 s", "lidar-dropout@5:5")]
            ft.WINDOW_S, ft.FAULT_AT_S = 20, 5
            args = argparse.Namespace(work=work, seeds="1", jobs=2, worlds="", faults="")
            ft.cmd_run(args)
            ft.cmd_run(args)  # Resumes: nothing is flown again.
            docs = os.path.join(work, "doc.md")
            with open(docs, "w") as f:
                f.write("<!-- faults:begin -->\n<!-- faults:end -->\n")
            ft.cmd_table(argparse.Namespace(work=work, seeds="1", docs=docs))
            with open(docs) as f:
                text = f.read()
            self.assertIn("| none | room | 1 | 0 |", text)
            self.assertIn("| lidar dropout 5 s | room | 1 | 0 |", text)
            self.assertIn("brake and hover", text)
            self.assertIn("Cells: 2; with a collision: 0.", text)
        finally:
            shutil.rmtree(work)


if __name__ == "__main__":
    unittest.main()
