"""Unit tests of report sections that turn numbers into verdicts: the RMS-pull bound of
the error-bar check (against tabulated chi-square quantiles), the Euler accuracy
section (signed differences, failed runs, the dt conclusion) and the lowest-J
section's reading of the records' blocking needs."""
import math
import os
import tempfile
import json
import unittest

import report_accuracy
import report_lowest_j
from report_checks import rms_pull_bound


class RmsPullBound(unittest.TestCase):
    def test_matches_tabulated_chi_square_quantiles(self):
        # chi2_{1-alpha}(n) from standard tables (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.4)
        for n, alpha, quantile in ((6, 0.05, 12.592), (16, 0.05, 26.296), (10, 0.01, 23.209), (30, 0.05, 43.773)):
            self.assertAlmostEqual(rms_pull_bound(n, alpha), math.sqrt(quantile / n), delta=0.01 * math.sqrt(quantile / n))

    def test_more_runs_allow_less(self):
        self.assertGreater(rms_pull_bound(6, 0.05), rms_pull_bound(16, 0.05))
        self.assertGreater(rms_pull_bound(16, 0.05 / 3), rms_pull_bound(16, 0.05))


def point(setting, value, verdict, d_eta=0.01, d_phi=0.001):
    return {"family": "accuracy_x", "setting": setting, "value": value, "run_id": "0" * 16, "cpu_seconds": 10.0,
            "eta_rel_error": abs(d_eta), "eta_rel_error_err": 0.02, "phi_abs_error": abs(d_phi),
            "phi_abs_error_err": 0.001, "eta_rel_delta": d_eta, "phi_delta": d_phi, "replicas": 1,
            "verdict": verdict, "within_tolerance": verdict == "within"}


class EulerAccuracySection(unittest.TestCase):
    def summary(self):
        return {"schema": "dst.accuracy_summary", "schema_version": 1, "git_describe": "abc",
                "tolerances": {"eta_rel": 0.05, "phi_abs": 0.002}, "physics_versions": [4],
                "reference": {"run_id": "1" * 16, "replicas": 2, "eta": 100.0, "eta_err": 1.0, "phi": 0.8,
                              "phi_err": 0.001, "cpu_seconds": 100.0, "dt_factor": 0.1, "strain": 3},
                "regime": {"J": 1e-4, "fcl": 0.1, "phi_reference": 0.8},
                "points": [point("dt_factor", 0.2, "within"), point("dt_factor", 0.6, "outside", d_phi=-0.006),
                           point("strain", 2, "unresolved", d_eta=-0.1)],
                "failed": [{"id": "2" * 16, "dt_factor": 1.0, "kn": 2000, "reason": "blow_up: during compaction"}]}

    def test_tables_signed_differences_and_failures(self):
        with tempfile.TemporaryDirectory() as R:
            os.makedirs(os.path.join(R, "accuracy_near_jamming"))
            json.dump(self.summary(), open(os.path.join(R, "accuracy_near_jamming", "summary.json"), "w"))
            out, brief = [], []
            report_accuracy.euler_accuracy_section(out.append, R, brief)
        text = "\n".join(out)
        self.assertIn("| dt_factor | 0.6 | 1 | 10 | +1.0 ± 2.0 | -0.0060 ± 0.0010 | outside |", text)
        self.assertIn("| strain | 2 | 1 | 10 | -10.0 ± 2.0 |", text)
        self.assertIn("failed: blow_up: during compaction", text)
        self.assertIn("2 seeds", text)
        self.assertIn("dt_factor 0.2: none outside the tolerances; outside: 0.6; failed (stopped before measuring): 1",
                      text)
        self.assertEqual(len(brief), 1)

    def test_no_chart_says_so(self):
        with tempfile.TemporaryDirectory() as R:
            out = []
            report_accuracy.euler_accuracy_section(out.append, R, [])
        self.assertIn("No Euler accuracy chart yet", "\n".join(out))




def low_j_run(converged, blocking, samples=1000, strain=10.0, transient=0.0, J=1e-5):
    summary = {"phi_err_converged": 1 if converged else 0, "samples": samples, "strain": strain,
               "transient_strain": transient, "measured_time": (strain - transient) / J}
    return {"summary": summary, "blocking": {"phi": blocking} if blocking else {}}


class LowestJBlockingNeeds(unittest.TestCase):
    def test_strain_needed_from_the_record(self):
        # 1000 samples over 10 strain: 0.01 strain a sample; a plateau at blocks of 128
        # counts from 16 << 8 = 4096 samples, 40.96 strain
        run = low_j_run(False, {"converged": False, "plateau_found": True, "plateau_block_size": 128,
                                "samples_needed": 4096})
        need = report_lowest_j.strain_needed(run, "phi")
        self.assertAlmostEqual(need["strain"], 40.96)
        self.assertAlmostEqual(need["block_strain"], 1.28)
        self.assertFalse(need["lower_bound"])
        self.assertIsNone(report_lowest_j.strain_needed(low_j_run(False, None), "phi"))

    def test_sentence_counts_only_open_runs_with_needs(self):
        open_a = low_j_run(False, {"converged": False, "plateau_found": True, "plateau_block_size": 128,
                                   "samples_needed": 4096})
        open_b = low_j_run(False, {"converged": False, "plateau_found": False, "plateau_block_size": 256,
                                   "samples_needed": 8192})
        old = low_j_run(False, None)  # a record of an older dst make
        done = low_j_run(True, {"converged": True, "plateau_found": True, "plateau_block_size": 4,
                                "samples_needed": 128})
        text = report_lowest_j.blocking_needs_text(1e-5, [open_a, open_b, old, done], cpu_per_strain=100.0)
        self.assertIn("kept by 2 of the 3 runs", text)
        self.assertIn("range 41–81.9", text)
        self.assertIn("1 still rising at their last level", text)
        # (40.96 - 10) + (81.92 - 10) = 102.88 strain, at 100 CPU s a strain
        self.assertIn("103 strain more", text)
        self.assertIn("2.86 CPU h", text)
        self.assertEqual(report_lowest_j.blocking_needs_text(1e-5, [old, done], 100.0), "")


if __name__ == "__main__":
    unittest.main()
