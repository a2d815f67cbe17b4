"""The Python reader (python/dst_results) against the committed results and a tiny run.
    dst_results_test.py DST SOURCE_DIR
"""
import csv
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

DST, SOURCE = sys.argv[1], sys.argv[2]
import dst_results  # noqa: E402  (python/ is on PYTHONPATH: tests/CMakeLists.txt)

TABLE = os.path.join(SOURCE, "results", "paper_binary", "table.csv")
# The layout before issue 22 (a '#' units line, then the header): the first rows of
# results/paper_binary/table.csv as physics version 3's dst wrote it.
OLD_LAYOUT_TABLE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "old_layout_table.csv")
FIT = os.path.join(SOURCE, "results", "fits", "binary.json")
HAVE_PANDAS = importlib.util.find_spec("pandas") is not None

TINY_RUN = """\
system: {n: 40, lx: 8, seed: 3, excluded_layers: 1}  # a band between the walls: the gap is ~6 d
friction: {model: binary, frictional_fraction: 0.5}
control: {mode: pressure, J: 1.0e-2}
run: {strain: 0.3, settle_time: 0, undrained_settle_time: 0, sample_every: 0.01}
output: {snapshot_every: 0.1}
"""


def csv_rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


class CommittedTable(unittest.TestCase):
    def setUp(self):
        self.table = dst_results.load_table(TABLE, pandas=False)
        self.rows = csv_rows(TABLE)

    def test_every_column_and_row_as_arrays(self):
        self.assertEqual(list(self.table), list(self.rows[0]))
        for name in ("eta", "phi", "J", "frictional_fraction"):
            self.assertEqual(self.table[name].dtype, np.float64)
            np.testing.assert_array_equal(self.table[name], [float(r[name]) for r in self.rows])
        self.assertEqual(list(self.table["run_id"]), [r["run_id"] for r in self.rows])
        self.assertEqual(self.table.attrs["columns"]["run_id"]["dtype"], "string")

    def test_committed_tables_are_plain_csv_with_table_json(self):
        for family in ("paper_binary", "paper_clm_pd", "paper_const_phi", "paper_d_family"):
            path = os.path.join(SOURCE, "results", family, "table.csv")
            with open(path) as f:
                self.assertFalse(f.readline().startswith("#"), path)
            self.assertTrue(os.path.exists(os.path.join(os.path.dirname(path), "table.json")), path)

    def test_units_come_from_table_json(self):
        units = self.table.attrs["units"]
        self.assertEqual(units["eta"], "eta0")
        self.assertEqual(units["eta_err"], "eta0")
        self.assertEqual(units["pressure"], "P (pressure control) or f_cl/d (volume control)")
        self.assertEqual(units["phi"], "1")
        self.assertIn("central band", self.table.attrs["columns"]["phi"]["description"])
        self.assertIsNone(self.table.attrs["partial"])
        self.assertIsNone(dst_results.table_partial(TABLE))
        for name in self.table:  # every column has a unit or is text
            self.assertIsNotNone(units[name], name)

    @unittest.skipUnless(HAVE_PANDAS, "python3-pandas not installed")
    def test_a_dataframe_where_pandas_exists(self):
        frame = dst_results.load_table(TABLE)
        self.assertEqual(list(frame.columns), list(self.table))
        np.testing.assert_array_equal(frame["eta"].to_numpy(), self.table["eta"])
        self.assertEqual(frame.attrs["units"]["eta"], "eta0")


class OldLayout(unittest.TestCase):
    """Tables written before issue 22: units in a leading '#' line, then the header."""

    def test_units_come_from_the_units_line(self):
        table = dst_results.load_table(OLD_LAYOUT_TABLE, pandas=False)
        units = table.attrs["units"]
        self.assertEqual(units["eta"], "eta0")
        self.assertEqual(units["phi"], "1")
        self.assertIsNone(table.attrs["partial"])
        np.testing.assert_array_equal(table["eta"], [float(r["eta"]) for r in csv_rows(OLD_LAYOUT_TABLE)])

    def test_a_partial_line_is_reported(self):
        with tempfile.TemporaryDirectory() as d, open(OLD_LAYOUT_TABLE) as f:
            lines = f.readlines()
            path = os.path.join(d, "table.csv")
            with open(path, "w") as out:
                out.writelines([lines[0], "# partial: 3 of 9 runs done (dst make --no-runs)\n"] + lines[1:])
            table = dst_results.load_table(path, pandas=False)
            self.assertEqual(table.attrs["partial"], "3 of 9 runs done (dst make --no-runs)")
            self.assertEqual(dst_results.table_partial(path), "3 of 9 runs done (dst make --no-runs)")
            self.assertEqual(len(table["eta"]), len(lines) - 2)

    def test_same_units_as_the_committed_table_json(self):
        old = dst_results.load_table(OLD_LAYOUT_TABLE, pandas=False).attrs["units"]
        new = dst_results.load_table(TABLE, pandas=False).attrs["units"]
        self.assertEqual(list(old), list(new))
        for name in new:
            self.assertEqual(old[name], new[name], name)


class SidecarLayout(unittest.TestCase):
    """The layout of issue 22: header first, units in table.json."""

    def test_header_first_and_units_in_table_json(self):
        rows = csv_rows(TABLE)
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "table.csv")
            with open(path, "w", newline="") as f:
                writer = csv.DictWriter(f, fieldnames=list(rows[0]))
                writer.writeheader()
                writer.writerows(rows)
            columns = [{"name": n, "unit": "eta0" if n == "eta" else "1", "description": f"the {n}",
                        "dtype": {"replicas": "int", "run_id": "string", "family": "string", "protocol": "string",
                                  "model": "string", "termination": "string"}.get(n, "float64")}
                       for n in rows[0]]
            with open(os.path.join(d, "table.json"), "w") as f:
                json.dump({"columns": columns, "partial": "2 of 9 runs done"}, f)
            table = dst_results.load_table(path, pandas=False)
            self.assertEqual(list(table), list(rows[0]))
            self.assertEqual(table.attrs["units"]["eta"], "eta0")
            self.assertEqual(table.attrs["columns"]["phi"]["description"], "the phi")
            self.assertEqual(table["replicas"].dtype, np.int64)
            np.testing.assert_array_equal(table["replicas"], [int(r["replicas"]) for r in rows])
            np.testing.assert_array_equal(table["eta"], [float(r["eta"]) for r in rows])
            self.assertEqual(table.attrs["partial"], "2 of 9 runs done")


FAMILY = """\
family: fam
protocol: const_fcl_pd
base:
  system: {n: 200, lx: 16}
  run: {strain: 3}
values:
  fcl: 0.1
  J: [0.01, 0.02, 0.04]
"""


def dst_make(folder, *extra, crash_if=None):
    """`dst make fam.yaml` in folder with the fake runner (FAKE_RUNNER_CRASH_IF: runs to kill)."""
    env = dict(os.environ, DST_RUNNER=os.path.abspath(os.path.join(SOURCE, "tests", "fake_runner", "fake_dst_run.py")))
    if crash_if:
        env["FAKE_RUNNER_CRASH_IF"] = crash_if
    return subprocess.run([DST, "make", "fam.yaml", "--results", "res", *extra], cwd=folder, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


class FreshTable(unittest.TestCase):
    """A table `dst make` writes now (issue 22): standard readers need no option, and
    load_table takes the units and the partial state from table.json. The runs are the
    fake runner's (tests/fake_runner), which writes records without simulating."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        with open(os.path.join(cls.work.name, "fam.yaml"), "w") as f:
            f.write(FAMILY)
        out = dst_make(cls.work.name)
        assert out.returncode == 0, out.stdout
        cls.path = os.path.join(cls.work.name, "res", "fam", "table.csv")
        # The column names as the header spells them (a table before issue 22 hid it
        # on the line after a '#' line, and had no table.json).
        with open(cls.path, newline="") as f:
            cls.names = next(r for r in csv.reader(f) if not r[0].startswith("#"))
        meta_path = os.path.join(cls.work.name, "res", "fam", "table.json")
        cls.meta = json.load(open(meta_path)) if os.path.exists(meta_path) else {"columns": []}

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_table_json_names_the_header_in_order(self):
        self.assertEqual([c["name"] for c in self.meta["columns"]], self.names)

    def test_csv_dictreader_needs_no_option(self):
        with open(self.path, newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 3)
        self.assertEqual(list(rows[0]), self.names)
        self.assertEqual(self.names[:4], ["run_id", "family", "protocol", "model"])
        self.assertEqual([float(r["J"]) for r in rows], [0.01, 0.02, 0.04])

    def test_numpy_genfromtxt_names_true(self):
        data = np.genfromtxt(self.path, delimiter=",", names=True, dtype=None, encoding="utf-8")
        self.assertEqual(list(data.dtype.names), self.names)
        self.assertEqual(len(data), 3)
        np.testing.assert_array_equal(data["J"], [0.01, 0.02, 0.04])

    @unittest.skipUnless(HAVE_PANDAS, "python3-pandas not installed")
    def test_pandas_read_csv(self):
        import pandas as pd

        frame = pd.read_csv(self.path)
        self.assertEqual(list(frame.columns), self.names)
        np.testing.assert_array_equal(frame["J"].to_numpy(), [0.01, 0.02, 0.04])
        self.assertEqual(frame["run_id"].dtype, object)

    def test_load_table_takes_units_and_types_from_table_json(self):
        table = dst_results.load_table(self.path, pandas=False)
        self.assertEqual(list(table), self.names)
        for entry in self.meta["columns"]:
            column = table.attrs["columns"][entry["name"]]
            self.assertEqual(column["unit"], entry["unit"], entry["name"])
            self.assertEqual(column["description"], entry["description"], entry["name"])
        self.assertEqual(table.attrs["units"]["eta"], "eta0")
        self.assertEqual(table["replicas"].dtype, np.int64)
        self.assertEqual(table["run_id"].dtype.kind, "U")
        self.assertIsNone(table.attrs["partial"])
        self.assertIsNone(dst_results.table_partial(self.path))
        self.assertIn("nan = not applicable to this protocol", table.attrs["notes"])

    def test_same_units_as_the_old_layout(self):
        # A table of the old layout and a fresh one agree on what each column is.
        old = dst_results.load_table(OLD_LAYOUT_TABLE, pandas=False).attrs["units"]
        new = dst_results.load_table(self.path, pandas=False).attrs["units"]
        self.assertEqual(list(old), list(new))
        for name in new:
            self.assertEqual(old[name], new[name], name)

    def test_a_torn_pair_is_reported(self):
        with tempfile.TemporaryDirectory() as d:
            for name in ("table.csv", "table.json"):
                with open(os.path.join(os.path.dirname(self.path), name)) as src, \
                        open(os.path.join(d, name), "w") as dst:
                    dst.write(src.read())
            with open(os.path.join(d, "table.csv"), "a") as f:
                f.write(open(self.path).read().splitlines()[1] + "\n")  # a row table.json does not know
            with self.assertWarnsRegex(UserWarning, "table_sha256"):
                dst_results.load_table(os.path.join(d, "table.csv"), pandas=False)

    def test_partial_round_trips(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "fam.yaml"), "w") as f:
                f.write(FAMILY)
            out = dst_make(d, "-k", crash_if="J: 0.02")
            self.assertNotEqual(out.returncode, 0, out.stdout)
            out = dst_make(d, "--no-runs")
            self.assertEqual(out.returncode, 0, out.stdout)
            path = os.path.join(d, "res", "fam", "table.csv")
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
            self.assertEqual([float(r["J"]) for r in rows], [0.01, 0.04])
            table = dst_results.load_table(path, pandas=False)
            self.assertEqual(table.attrs["partial"], "2 of 3 runs done (dst make --no-runs)")
            self.assertEqual(dst_results.table_partial(path), "2 of 3 runs done (dst make --no-runs)")
            out = dst_make(d)
            self.assertEqual(out.returncode, 0, out.stdout)
            self.assertIsNone(dst_results.load_table(path, pandas=False).attrs["partial"])
            self.assertIsNone(dst_results.table_partial(path))


class CommittedFit(unittest.TestCase):
    def test_parameters_with_intervals(self):
        fit = dst_results.load_fit(FIT)
        with open(FIT) as f:
            raw = json.load(f)
        self.assertEqual(fit.kind, raw["kind"])
        for name in ("phic_f", "phic_nf", "b_phic", "k_f", "m_nf"):
            p = fit.parameters[name]
            self.assertEqual((p.value, p.err), (raw[name]["value"], raw[name]["err"]))
            self.assertEqual(p.interval(), (p.value - p.err, p.value + p.err))
            self.assertAlmostEqual(p.interval(1.96)[1] - p.value, 1.96 * p.err)
        self.assertEqual(len(fit.groups), len(raw["groups"]))
        for group, raw_group in zip(fit.groups, raw["groups"]):
            self.assertEqual(group["group"], raw_group["group"])
            self.assertEqual(group["phic"].value, raw_group["phic"]["value"])
            self.assertEqual(fit.parameters[f"groups/{raw_group['group']}/m"].err, raw_group["m"]["err"])
        self.assertEqual(fit.parameters["joint/phic/b"].value, raw["joint"]["phic"]["b"]["value"])


class TinyRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        config = os.path.join(cls.work.name, "run.yaml")
        with open(config, "w") as f:
            f.write(TINY_RUN)
        subprocess.run([DST, "run", config, "-o", os.path.join(cls.work.name, "out"), "-q"], check=True,
                       stdout=subprocess.DEVNULL)
        cls.path = os.path.join(cls.work.name, "out", "run.h5")
        cls.loaded = dst_results.load_run(cls.path, pandas=False)

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_time_series_with_units(self):
        import h5py

        series = self.loaded.series
        with h5py.File(self.path, "r") as f:
            n = f["observables/strain/value"].shape[0]
            np.testing.assert_array_equal(series["eta"], f["observables/eta/value"][()])
        self.assertGreater(n, 10)
        for name in ("step", "time", "strain", "phi", "eta", "pressure", "chi_f", "gap"):
            self.assertEqual(len(series[name]), n, name)
            self.assertIsNotNone(series.attrs["units"][name], name)
        self.assertEqual(series.attrs["units"]["pressure"], "P")
        self.assertEqual(series.attrs["units"]["time"], "eta0/P")
        self.assertTrue(np.all(np.diff(series["strain"]) > 0))

    def test_snapshots_and_walls(self):
        s = self.loaded.snapshots
        frames = len(s["step"])
        self.assertGreaterEqual(frames, 2)
        self.assertEqual(s["position"].shape, (frames, 40, 2))
        self.assertEqual(s["angle"].shape, (frames, 40))
        self.assertEqual(s["diameter"].shape, (40,))
        self.assertEqual(s["friction_coefficient"].shape, (40,))
        self.assertEqual(self.loaded.walls["position"].shape[0], frames)
        self.assertEqual(self.loaded.box["edges"][0], 8.0)
        # the last frame is the final state, which the checkpoint group holds too
        np.testing.assert_array_equal(s["position"][-1, :, 0], self.loaded.final_state["x"][:40])

    def test_box_is_a_time_series_of_the_snapshots(self):
        box, s, final = self.loaded.box, self.loaded.snapshots, self.loaded.final_state
        np.testing.assert_array_equal(box["step"], s["step"])
        np.testing.assert_array_equal(box["time"], s["time"])
        self.assertEqual(box["edges_value"].shape, (len(s["step"]), 2))
        self.assertTrue(np.all(box["edges_value"][:, 0] == 8.0))
        np.testing.assert_array_equal(box["edges"], box["edges_value"][-1])
        self.assertEqual(box["edges"][1], final["y_top"] - final["y_bottom"])
        self.assertGreater(len(set(box["edges_value"][:, 1].tolist())), 1)  # pressure control: the gap moves

    def test_a_file_with_the_older_fixed_box_still_loads(self):
        import h5py
        import shutil

        old = os.path.join(self.work.name, "old_box.h5")
        shutil.copy(self.path, old)
        final_box = self.loaded.box["edges"]
        with h5py.File(old, "r+") as f:
            for group in ("all", "walls"):
                del f[f"particles/{group}/box/edges"]
                f[f"particles/{group}/box/edges"] = final_box
        box = dst_results.load_run(old, pandas=False).box
        np.testing.assert_array_equal(box["edges"], final_box)
        self.assertNotIn("edges_value", box)

    def test_summary_and_velocity_profile(self):
        self.assertEqual(self.loaded.summary["termination"], "completed")
        self.assertEqual(self.loaded.summary["gammadot"], 0.01)
        self.assertEqual(self.loaded.units["summary.eta"], "eta0")
        p = self.loaded.velocity_profile
        self.assertEqual(len(p["relative_height"]), 20)
        visited = p["count"] > 0
        self.assertTrue(np.all(np.isnan(p["v_over_gammadot_h"][~visited])))
        v = p["v_over_gammadot_h"][visited]
        # a sheared layer: slower than the walls (+-1/2), lower bins moving backwards
        self.assertTrue(np.all(np.abs(v) < 0.6))
        self.assertLess(v[0], 0.0)
        self.assertGreater(v[-1], 0.0)
        np.testing.assert_allclose(p["v_over_gammadot_h"][visited],
                                   p["value"][visited] / (0.01 * np.mean(self.loaded.series["gap"])))

    def test_velocity_profile_is_the_measured_windows_from_its_blocks(self):
        # value averages the blocks that start at or after the transient cut, and the
        # blocks together are the every-sample sums.
        p, blocks = self.loaded.velocity_profile, self.loaded.velocity_profile_blocks
        self.assertEqual(p["window"], "measured")
        self.assertIsNotNone(blocks)
        np.testing.assert_array_equal(blocks["count"].sum(axis=0), p["count"])
        np.testing.assert_allclose(blocks["sum"].sum(axis=0), p["sum"], rtol=1e-12, atol=1e-12)
        strain = self.loaded.series["strain"]
        cut = int(np.searchsorted(strain, self.loaded.summary["transient_strain"]))
        inside = blocks["first_sample"] >= cut
        self.assertTrue(inside.any())
        window_count = blocks["count"][inside].sum(axis=0)
        np.testing.assert_array_equal(p["window_count"], window_count)
        with np.errstate(invalid="ignore", divide="ignore"):
            expect = np.where(window_count > 0, blocks["sum"][inside].sum(axis=0) / window_count, 0.0)
        np.testing.assert_allclose(p["value"], expect, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(blocks["step"], self.loaded.series["step"][blocks["first_sample"]])

    def test_not_a_run_file(self):
        with tempfile.NamedTemporaryFile(suffix=".h5") as f:
            import h5py

            with h5py.File(f.name, "w") as h:
                h.attrs["schema"] = "something.else"
            with self.assertRaisesRegex(ValueError, "not a dst run file"):
                dst_results.load_run(f.name)


class EndStates(unittest.TestCase):
    """load_end_state: a committed end_state.h5, and the tiny run's own end state
    against its run.h5's /checkpoint (the same fields, the same values)."""

    def test_the_committed_end_states_end_their_records(self):
        runs = os.path.join(SOURCE, "results", "runs")
        ids = sorted(i for i in os.listdir(runs) if os.path.exists(os.path.join(runs, i, "end_state.h5")))
        self.assertTrue(ids, "no committed end_state.h5")
        for run_id in ids:
            with self.subTest(run=run_id):
                folder = os.path.join(runs, run_id)
                end = dst_results.load_end_state(os.path.join(folder, "end_state.h5"))
                with open(os.path.join(folder, "record.json")) as f:
                    summary = json.load(f)["summary"]
                self.assertEqual(end.schema, "dst.end_state")
                # The state a warm start takes is where the record's run ended: the same
                # seed, step count and strain, to the bit. (The record names its source by
                # id, the file by the path on the machine that ran it, so resolved_yaml and
                # the config hash differ; some files were written by a bitwise re-run of
                # the same run under a later code version, docs/run-file.md.)
                self.assertEqual(end.parameters["seed"], summary["seed"])
                self.assertEqual(end.state["step"], summary["steps"])
                self.assertEqual(end.state["strain"], summary["strain"])
                disks = end.state["n_free"] + end.state["n_bottom"] + end.state["n_top"]
                for name in ("x", "y", "radius", "kind"):
                    self.assertEqual(len(end.state[name]), disks, name)
                self.assertEqual(end.units["x"], "d")
                self.assertEqual(len(end.state["history_i"]), len(end.state["history_xi_x"]))
        with self.assertRaisesRegex(ValueError, "an end state, not a run file"):
            dst_results.load_run(os.path.join(runs, ids[0], "end_state.h5"))

    def test_the_end_state_is_the_run_files_final_state(self):
        with tempfile.TemporaryDirectory() as work:
            config = os.path.join(work, "run.yaml")
            with open(config, "w") as f:
                f.write(TINY_RUN)
            subprocess.run([DST, "run", config, "-o", os.path.join(work, "out"), "-q"], check=True,
                           stdout=subprocess.DEVNULL)
            from_end = dst_results.load_end_state(os.path.join(work, "out", "end_state.h5"))
            from_run = dst_results.load_end_state(os.path.join(work, "out", "run.h5"))
            final = dst_results.load_run(os.path.join(work, "out", "run.h5"), pandas=False).final_state
        self.assertEqual(from_run.schema, "dst.run")
        self.assertEqual(sorted(from_end.state), sorted(from_run.state))
        for name, value in from_run.state.items():
            np.testing.assert_array_equal(from_end.state[name], value, err_msg=name)
            np.testing.assert_array_equal(final[name], value, err_msg=name)
        self.assertEqual(from_end.units, from_run.units)
        self.assertEqual(from_end.parameters["resolved_yaml"], from_run.parameters["resolved_yaml"])


class FigureScriptsReadThroughIt(unittest.TestCase):
    def test_dstfig_read_csv_is_read_rows(self):
        import dstfig  # scripts/figures is on PYTHONPATH too

        rows = dstfig.read_csv(TABLE)
        self.assertEqual(repr(rows), repr(dst_results.read_rows(TABLE)))  # repr: nan == nan
        self.assertEqual([r["eta"] for r in rows], [float(r["eta"]) for r in csv_rows(TABLE)])
        self.assertIsInstance(rows[0]["run_id"], str)
        self.assertEqual(dstfig.read_csv(os.path.join(SOURCE, "no such table.csv")), [])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
