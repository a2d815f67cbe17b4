"""Unit tests of the figure helpers that compute something (scripts/figures/dstfig.py)."""
import math
import os
import unittest

import dstfig  # noqa: E402  (scripts/figures is on PYTHONPATH: tests/CMakeLists.txt)


def binary_rows(J, pairs):
    return [{"J": J, "chi_f": c, "chi_f_force": f} for c, f in pairs]


class EquivalentBinaryChi(unittest.TestCase):
    def test_a_binary_run_maps_onto_its_own_chi_f(self):
        rows = binary_rows(0.01, [(0.04, 0.05), (0.16, 0.2), (0.37, 0.45), (0.65, 0.75)])
        for r in rows:
            self.assertAlmostEqual(dstfig.equivalent_binary_chi(rows, 0.01, r["chi_f_force"]), r["chi_f"])

    def test_interpolates_between_rows_and_the_exact_ends(self):
        rows = binary_rows(0.01, [(0.2, 0.4), (0.6, 0.8)])
        self.assertAlmostEqual(dstfig.equivalent_binary_chi(rows, 0.01, 0.6), 0.4)   # halfway 0.4 -> 0.8
        self.assertAlmostEqual(dstfig.equivalent_binary_chi(rows, 0.01, 0.2), 0.1)   # halfway to (0, 0)
        self.assertAlmostEqual(dstfig.equivalent_binary_chi(rows, 0.01, 0.9), 0.8)   # halfway to (1, 1)
        self.assertEqual(dstfig.equivalent_binary_chi(rows, 0.01, 1.0), 1.0)
        self.assertEqual(dstfig.equivalent_binary_chi(rows, 0.01, 0.0), 0.0)

    def test_only_rows_at_the_same_J_count(self):
        rows = binary_rows(0.01, [(0.5, 0.5)]) + binary_rows(0.001, [(0.5, 0.9)])
        self.assertAlmostEqual(dstfig.equivalent_binary_chi(rows, 0.001, 0.9), 0.5)
        self.assertAlmostEqual(dstfig.equivalent_binary_chi(rows, 0.01 * (1 + 1e-9), 0.5), 0.5)
        self.assertTrue(math.isnan(dstfig.equivalent_binary_chi(rows, 0.003, 0.5)))

    def test_unknown_chi_f_force_gives_nan(self):
        rows = binary_rows(0.01, [(0.5, math.nan)])
        self.assertTrue(math.isnan(dstfig.equivalent_binary_chi(rows, 0.01, 0.5)))
        self.assertTrue(math.isnan(dstfig.equivalent_binary_chi(binary_rows(0.01, [(0.5, 0.6)]), 0.01, math.nan)))

    def test_a_non_monotonic_binary_relation_is_refused(self):
        rows = binary_rows(0.01, [(0.2, 0.5), (0.6, 0.4)])
        with self.assertRaises(ValueError):
            dstfig.equivalent_binary_chi(rows, 0.01, 0.45)


class Eq4Residual(unittest.TestCase):
    FIT = {"laws": {"phic": {"form": "combination", "frictional": 0.80, "frictionless": 0.85, "b": 2.0},
                    "k": {"form": "combination", "frictional": 1.0, "frictionless": 0.1, "b": 0.5},
                    "m": {"form": "combination", "frictional": 2.0, "frictionless": 2.0, "b": 1.0}}}

    def test_zero_on_the_law_and_the_log_ratio_off_it(self):
        row = {"phi": 0.78, "eta": dstfig.eta_model(self.FIT, 0.78, 0.5), "eta_err": 0.0, "phi_err": 0.0, "chi_f": 0.5}
        res, run_sigma, laws_sigma = dstfig.eq4_residual(self.FIT, None, row, 0.5)
        self.assertAlmostEqual(res, 0.0)
        self.assertEqual(run_sigma, 0.0)
        self.assertTrue(math.isnan(laws_sigma))
        res, _, _ = dstfig.eq4_residual(self.FIT, None, dict(row, eta=row["eta"] * math.e), 0.5)
        self.assertAlmostEqual(res, 1.0)

    def test_sigma_combines_run_and_laws_where_the_laws_are_bounded(self):
        self.assertAlmostEqual(dstfig.residual_sigma((0.1, 0.3, 0.4)), 0.5)
        self.assertEqual(dstfig.residual_sigma((0.1, 0.3, math.inf)), 0.3)
        self.assertEqual(dstfig.residual_sigma((0.1, 0.3, math.nan)), 0.3)

    def test_past_jamming_is_minus_infinity(self):
        row = {"phi": 0.83, "eta": 100.0, "eta_err": 1.0, "phi_err": 0.001, "chi_f": 1.0}
        self.assertEqual(dstfig.eq4_residual(self.FIT, None, row, 1.0)[0], -math.inf)


if __name__ == "__main__":
    unittest.main()
