"""The graspflow Python module (python/graspflow_py.cc), run by ctest.

A camera looking straight down at a table 50 cm away with a 6 x 6 x 5 cm box
on it, through graphs/paper.yaml: tabletop, one object at the box, results in
frame order, and clear errors for bad input.
"""
import os
import unittest

import numpy as np

import graspflow

SOURCE = os.environ["GRASPFLOW_SOURCE_DIR"]
PAPER = os.path.join(SOURCE, "graphs", "paper.yaml")
W, H, F = 160, 120, 80.0
CX, CY = (W - 1) / 2, (H - 1) / 2
UP = (0.0, 0.0, -9.81)  # at rest the accelerometer reads "up": the camera looks down (+z)


def table_with_box(shift=0.0):
    """Depth (metres) of a table at 0.5 m with a box top at 0.45 m, centred at x = shift."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    depth = np.full((H, W), 0.5, np.float32)
    x = (u - CX) / F * 0.45
    y = (v - CY) / F * 0.45
    depth[(np.abs(x - shift) < 0.03) & (np.abs(y) < 0.03)] = 0.45
    return depth


class PipelineTest(unittest.TestCase):
    def test_a_box_on_a_table(self):
        with graspflow.Pipeline(PAPER) as p:
            self.assertEqual(p.modes, ["tabletop", "doorknob", "pot_handle"])
            r = p.process(table_with_box(), fx=F, fy=F, cx=CX, cy=CY, accel=UP, stamp=0.0)
        self.assertEqual(r["frame"], 0)
        self.assertEqual(r["outcome"], "processed")
        self.assertEqual(r["mode"], "tabletop")
        self.assertEqual(r["plane"]["orientation"], "horizontal")
        self.assertEqual(len(r["objects"]), 1)
        box = r["objects"][0]
        # The box's footprint centre, extruded to the table: (0, 0, 0.475).
        self.assertLess(np.linalg.norm(np.subtract(box["centroid"], (0, 0, 0.475))), 0.01)
        width = np.linalg.norm(np.subtract(box["grasp"][0], box["grasp"][1]))
        self.assertAlmostEqual(width, 0.06, delta=0.012)  # two pixels at 45 cm

    def test_uint16_depth_is_scaled(self):
        depth = table_with_box()
        with graspflow.Pipeline(PAPER) as p:
            a = p.process(depth, fx=F, fy=F, accel=UP)
            b = p.process((depth * 5000).round().astype(np.uint16), fx=F, fy=F, depth_scale=5000, accel=UP)
        self.assertEqual(len(a["objects"]), 1)
        self.assertEqual(len(b["objects"]), 1)
        self.assertLess(np.linalg.norm(np.subtract(a["objects"][0]["centroid"], b["objects"][0]["centroid"])), 0.002)

    def test_results_in_frame_order(self):
        p = graspflow.Pipeline(PAPER, set=["plane.seed=3"], threads=2)
        shifts = [-0.1, -0.05, 0.0, 0.05, 0.1, 0.15]
        for i, s in enumerate(shifts):
            p.push(table_with_box(s), fx=F, fy=F, accel=UP, stamp=0.1 * i)
        results = p.close()
        self.assertEqual([r["frame"] for r in results], list(range(len(shifts))))
        self.assertEqual([r["stamp"] for r in results], [0.1 * i for i in range(len(shifts))])
        for r, s in zip(results, shifts):
            self.assertEqual(r["mode"], "tabletop")
            self.assertEqual(len(r["objects"]), 1)
            self.assertAlmostEqual(r["objects"][0]["centroid"][0], s * 0.475 / 0.45, delta=0.01)
        self.assertEqual(p.close(), [])  # closing twice gives nothing more

    def test_no_gravity_no_mode_and_nan_is_no_depth(self):
        depth = table_with_box()
        depth[:, :20] = np.nan
        with graspflow.Pipeline(PAPER) as p:
            r = p.process(depth, fx=F, fy=F)  # no accelerometer: orientation unknown
        self.assertEqual(r["mode"], "none")
        self.assertEqual(r["outcome"], "gated")

    def test_bad_input_is_a_clear_error(self):
        with graspflow.Pipeline(PAPER) as p:
            with self.assertRaisesRegex(ValueError, "2-D array"):
                p.process(np.zeros((4, 4, 3), np.float32), fx=F, fy=F)
            with self.assertRaisesRegex(ValueError, "dtype uint16"):
                p.process(np.zeros((4, 4), np.int32), fx=F, fy=F)
            with self.assertRaisesRegex(ValueError, "fx, fy"):
                p.process(table_with_box(), fx=0, fy=F)
            with self.assertRaisesRegex(ValueError, "gyro without accel"):
                p.process(table_with_box(), fx=F, fy=F, gyro=(0, 0, 0))
            with self.assertRaisesRegex(ValueError, "accel: 3 numbers"):
                p.process(table_with_box(), fx=F, fy=F, accel=(0, 1))
            with self.assertRaisesRegex(ValueError, "imu_to_camera: .*rotation"):
                p.process(table_with_box(), fx=F, fy=F, accel=UP, imu_to_camera=[0.0] * 9)
            r = p.process(table_with_box(), fx=F, fy=F, accel=UP)  # still usable
            self.assertEqual(r["mode"], "tabletop")
        with self.assertRaises(RuntimeError) as e:
            graspflow.Pipeline("/no/such/graph.yaml")
        self.assertIn("/no/such/graph.yaml", str(e.exception))
        with self.assertRaises(RuntimeError) as e:
            graspflow.Pipeline(PAPER, set=["plane.treshold=0.01"])
        self.assertIn("treshold", str(e.exception))
        p = graspflow.Pipeline(PAPER)
        p.close()
        with self.assertRaisesRegex(RuntimeError, "closed"):
            p.process(table_with_box(), fx=F, fy=F, accel=UP)


if __name__ == "__main__":
    unittest.main()
