#!/usr/bin/env python3
"""The replica plan's picks as a family's extra points (scripts/replica_plan.py,
picks_as_points and points_yaml): each pick gets the next seed unused at its
(J, frictional_fraction) row, the seeds of values counting at every row and those of
the family's points at their own; J and frictional_fraction take the family's own
values; the YAML block reads back as the same points, after the family's own."""
import os
import tempfile
import unittest

import dstfig
import replica_plan

FAMILY = """family: fam
protocol: binary
values:
  J: [0.1, 3.16227766017e-05, 1.0e-05]
  frictional_fraction: [0, 0.7, 1]
  system.seed: [1, 2]
points:
  - {J: 1.0e-05, frictional_fraction: 0.7, system.seed: 3}
"""


def pick(J, group):
    return {"J": J, "group": group}


class SeedAssignment(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.dir.name, "fam.yaml")
        with open(self.path, "w") as f:
            f.write(FAMILY)
        self.family = replica_plan.read_family(self.path)

    def tearDown(self):
        self.dir.cleanup()

    def test_next_unused_seed_per_row_consecutive_for_repeated_picks(self):
        points = replica_plan.picks_as_points(
            [pick(0.1, "0"), pick(1e-05, "0.7"), pick(0.1, "0"), pick(1e-05, "0.7"), pick(1e-7, "1")], self.family)
        self.assertEqual([p["system.seed"] for p in points], [3, 4, 4, 5, 3])
        # values' seeds are used at every row, even a J the product lacks
        self.assertEqual(points[4], {"J": 1e-7, "frictional_fraction": 1.0, "system.seed": 3})

    def test_takes_the_familys_own_values(self):
        # the table prints J and the fit keys groups at fewer digits than the family wrote
        [p] = replica_plan.picks_as_points([pick(3.1622776601700003e-05, "0.7")], self.family)
        self.assertEqual(p["J"], 3.16227766017e-05)
        self.assertEqual(p["frictional_fraction"], 0.7)
        self.assertEqual(p["system.seed"], 3)

    def test_a_group_key_of_six_digits_takes_the_familys_fraction(self):
        with open(self.path, "w") as f:
            f.write(FAMILY.replace("[0, 0.7, 1]", "[0, 0.333333333333, 1]"))
        [p] = replica_plan.picks_as_points([pick(0.1, replica_plan.group_key(0.333333333333))],
                                           replica_plan.read_family(self.path))
        self.assertEqual(p["frictional_fraction"], 0.333333333333)

    def test_a_point_spelt_otherwise_counts_at_its_row(self):
        with open(self.path, "a") as f:
            f.write("  - {J: 1.0e-5, frictional_fraction: 0.70, system.seed: 7}\n")
        [p] = replica_plan.picks_as_points([pick(1e-05, "0.7")], replica_plan.read_family(self.path))
        self.assertEqual(p["system.seed"], 8)

    def test_yaml_block_reads_back_after_the_familys_points(self):
        points = replica_plan.picks_as_points([pick(1e-05, "0.7"), pick(0.1, "0")], self.family)
        text = replica_plan.points_yaml(points, self.family, "fam.yaml", "plan.json")
        self.assertIn("  - {J: 1.0e-05, frictional_fraction: 0.7, system.seed: 4}\n", text)
        self.assertIn("  - {J: 0.1, frictional_fraction: 0, system.seed: 3}\n", text)
        block = dstfig.load_yaml(text)["points"]
        self.assertEqual(block, [{"J": 1e-05, "frictional_fraction": 0.7, "system.seed": 3}] + points)

    def test_a_family_without_seed_values_is_refused(self):
        with open(self.path, "w") as f:
            f.write(FAMILY.replace("  system.seed: [1, 2]\n", "").split("points:")[0])
        with self.assertRaisesRegex(ValueError, "values has no system.seed"):
            replica_plan.read_family(self.path)


if __name__ == "__main__":
    unittest.main()
