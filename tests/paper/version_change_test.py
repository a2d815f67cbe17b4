#!/usr/bin/env python3
"""The physics-version comparison survives the removal of the old records
(scripts/version_change.py, report_checks.version_change_section): the old summaries,
archived from the results folder or from a git commit that still holds them, give the
report's section line for line what the records gave (but for the sentence saying
where they come from); runs that are not
pressure-controlled paper runs, or not finished, are not archived; two old runs of one
state point, one per family sharing it, are each paired within their family."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import report_checks
import version_change

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "version_change.py")


def resolved_yaml(J, seed, version, mode="pressure", warm_from=""):
    version_keys = ("  drained: true\n" if version == 3 else "")
    run_keys = ("  undrained_settle_time: 2000\n  rkc_stages: 16\n  rkc_damping: 2\n" if version == 4 else "")
    return (f"control:\n  J: {J}\n  mode: {mode}\n{version_keys}"
            "friction:\n  model: clm\n  fcl: 1\n  frictional_fraction: 0.5\n"
            f"initial:\n  from: \"{warm_from}\"\n"
            f"run:\n  strain: 5\n{run_keys}"
            f"system:\n  n: 948\n  seed: {seed}\n")


def record(run_id, J, seed, version, phi, termination="completed", family="paper_clm_pd", **kw):
    summary = {"termination": termination}
    for i, q in enumerate(("phi", "eta", "mu", "chi_f")):
        summary[q] = phi if q == "phi" else 10.0 * (i + 1) + phi
        summary[q + "_err"] = 0.001 * (i + 1)
    return {"id": run_id, "physics_version": version, "families": [family],
            "resolved_yaml": resolved_yaml(J, seed, version, **kw), "summary": summary}


def write(results, rec):
    os.makedirs(os.path.join(results, "runs", rec["id"]))
    with open(os.path.join(results, "runs", rec["id"], "record.json"), "w") as f:
        json.dump(rec, f)


def section(results):
    lines, brief = [], []
    report_checks.version_change_section(lines.append, results, brief)
    return lines, brief


class VersionChangeArchive(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.repo = self.dir.name
        self.results = os.path.join(self.repo, "results")
        old = [record("a1", 0.01, 1, 3, 0.70), record("a2", 0.001, 1, 3, 0.75),
               # a1's state point in a second family, warm-started along that family's chain
               record("a3", 0.01, 1, 3, 0.71, warm_from="elsewhere", family="paper_clm_gd"),
               record("a4", 0.01, 2, 3, 0.72, termination="failed"),
               record("a5", 0.01, 3, 3, 0.72, mode="volume"),
               record("a6", 0.01, 4, 3, 0.72, family="accuracy_rkc")]
        new = [record("b1", 0.01, 1, 4, 0.705), record("b2", 0.001, 1, 4, 0.748), record("b3", 0.0001, 1, 4, 0.8),
               record("b4", 0.01, 1, 4, 0.715, warm_from="b9", family="paper_clm_gd")]
        for rec in old + new:
            write(self.results, rec)

    def tearDown(self):
        self.dir.cleanup()

    def remove_old_records(self):
        for name in os.listdir(os.path.join(self.results, "runs")):
            if name.startswith("a"):
                shutil.rmtree(os.path.join(self.results, "runs", name))

    def archive(self, *args):
        subprocess.run([sys.executable, SCRIPT, "--results", self.results, *args], check=True,
                       capture_output=True, cwd=self.repo)
        with open(os.path.join(self.results, "version_change", "v3_to_v4.json")) as f:
            return json.load(f)

    def test_only_finished_pressure_controlled_paper_runs_are_archived(self):
        doc = self.archive()
        self.assertEqual([r["id"] for r in doc["old_summaries"]], ["a1", "a2", "a3"])
        self.assertEqual(doc["old_records_from"], "the results folder")
        self.assertEqual(set(doc["old_summaries"][0]["summary"]),
                         {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err"})

    def test_section_is_the_same_after_the_old_records_go(self):
        before = section(self.results)
        self.archive()
        self.remove_old_records()
        after = section(self.results)
        # Line for line the same, but for the sentence that says where the old
        # summaries come from.
        self.assertIn("the tables, fits and figures stay on version 3", before[0][1])
        self.assertIn("the version-3 records are removed", after[0][1])
        self.assertIn("`version_change/v3_to_v4.json`", after[0][1])
        self.assertEqual(before[0][:1] + before[0][2:], after[0][:1] + after[0][2:])
        self.assertEqual(before[1], after[1])
        table = [line for line in after[0] if line.startswith("| paper_clm")]
        self.assertEqual(len(table), 3, table)  # b3 has no old run
        self.assertTrue(any(line.startswith("| paper_clm_pd") and "0.7000 → 0.7050" in line for line in table), table)
        self.assertTrue(any(line.startswith("| paper_clm_gd") and "0.7100 → 0.7150" in line for line in table), table)

    def test_archive_from_a_commit_equals_the_one_from_the_folder(self):
        from_folder = self.archive()
        git = ["git", "-C", self.repo, "-c", "user.name=t", "-c", "user.email=t@t"]
        subprocess.run(git[:3] + ["init", "-q"], check=True)
        subprocess.run(git + ["add", "results/runs"], check=True)
        subprocess.run(git + ["commit", "-q", "-m", "records"], check=True)
        rev = subprocess.run(git[:3] + ["rev-parse", "HEAD"], check=True, capture_output=True,
                             text=True).stdout.strip()
        self.remove_old_records()
        from_commit = self.archive("--old-commit", rev)
        self.assertEqual(from_commit["old_records_from"], rev)
        self.assertEqual(from_commit["old_summaries"], from_folder["old_summaries"])

    def test_no_old_record_is_an_error(self):
        self.remove_old_records()
        run = subprocess.run([sys.executable, SCRIPT, "--results", self.results], capture_output=True, text=True,
                             cwd=self.repo)
        self.assertNotEqual(run.returncode, 0)
        self.assertIn("no finished pressure-controlled paper record of physics version 3", run.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.results, "version_change")))

    def test_key_drops_the_version_keys_and_the_warm_start(self):
        a = version_change.state_point_key(record("x", 0.01, 1, 3, 0.7, warm_from="somewhere"))
        b = version_change.state_point_key(record("y", 0.01, 1, 4, 0.7))
        self.assertEqual(a[2], b[2])


if __name__ == "__main__":
    unittest.main()
