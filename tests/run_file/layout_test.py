"""run.h5 holds exactly what docs/run-file.md documents: every dataset of its
"Datasets" table with the documented shape, every attribute of its "Attributes"
table, and nothing the tables leave out. Checked on a run made here.
    layout_test.py DST SOURCE_DIR
"""
import os
import re
import subprocess
import sys
import tempfile

import h5py

DST, SOURCE = sys.argv[1], sys.argv[2]
DOC = os.path.join(SOURCE, "docs", "run-file.md")
N = 40
RUN = f"""\
system: {{n: {N}, lx: 8, seed: 5, excluded_layers: 1}}
friction: {{model: binary, frictional_fraction: 0.5}}
control: {{mode: pressure, J: 1.0e-2}}
run: {{strain: 0.3, settle_time: 0, undrained_settle_time: 0, sample_every: 0.01}}
output: {{snapshot_every: 0.1}}
"""


def section_rows(text, title):
    """The table rows (lists of cells) of one '## title' section."""
    body = text.split("## " + title + "\n", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in body.splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[1:]  # the header


def documented_datasets(text):
    out = {}
    for cells in section_rows(text, "Datasets"):
        path = cells[0].strip("`")
        shape = tuple(s.strip() for s in cells[1].strip("()").split(",") if s.strip())
        out[path] = shape
    return out


def documented_attributes(text):
    out = set()
    for cells in section_rows(text, "Attributes"):
        obj = cells[0].strip("`")
        names = re.findall(r"`([^`]+)`", cells[1])
        for name in names:
            out.add((obj, name))
            if "NAME_err" in cells[3]:
                out.add((obj, name + "_err"))
                out.add((obj, name + "_err_converged"))
    return out


def main():
    with open(DOC) as f:
        text = f.read()
    datasets = documented_datasets(text)
    attributes = documented_attributes(text)
    assert len(datasets) > 90 and len(attributes) > 60, "the doc's tables did not parse"
    failures = []
    with tempfile.TemporaryDirectory() as work:
        with open(os.path.join(work, "run.yaml"), "w") as f:
            f.write(RUN)
        subprocess.run([DST, "run", os.path.join(work, "run.yaml"), "-o", os.path.join(work, "out"), "-q"],
                       check=True, stdout=subprocess.DEVNULL)
        with h5py.File(os.path.join(work, "out", "run.h5"), "r") as f:
            cp = f["checkpoint"].attrs
            W = int(cp["n_bottom"] + cp["n_top"])
            symbols = {"N": N, "W": W, "M": N + W, "F": 4, "B": 20,
                       "S": f["observables/strain/step"].shape[0], "C": f["checkpoint/history_i"].shape[0]}
            # 0.3 strain sampled every 0.01 from strain 0 (the last sample may fall either side of 0.3)
            if not 30 <= symbols["S"] <= 31:
                failures.append(f"{symbols['S']} samples, expected 30 or 31")
            for path, shape in datasets.items():
                if path not in f:
                    failures.append(f"{path}: documented, not in the file")
                    continue
                if not isinstance(f[path], h5py.Dataset):
                    failures.append(f"{path}: documented as a dataset, is a group")
                    continue
                want = tuple(symbols[s] if s in symbols else int(s) for s in shape)
                if f[path].shape != want:
                    failures.append(f"{path}: shape {f[path].shape}, documented {shape} = {want}")
            found_datasets, found_attributes = [], set()

            def visit(name, obj):
                if isinstance(obj, h5py.Dataset):
                    found_datasets.append("/" + name)
                for a in obj.attrs:
                    found_attributes.add(("/" + name, a))

            f.visititems(visit)
            for a in f.attrs:
                found_attributes.add(("/", a))
            for path in found_datasets:
                if path not in datasets:
                    failures.append(f"{path}: in the file, not documented in docs/run-file.md")
            for obj, name in sorted(attributes - found_attributes):
                failures.append(f"{obj} @{name}: documented, not in the file")
            for obj, name in sorted(found_attributes - attributes):
                failures.append(f"{obj} @{name}: in the file, not documented in docs/run-file.md")
    for line in failures:
        print("FAIL:", line)
    if failures:
        sys.exit(1)
    print(f"run.h5 layout: {len(datasets)} datasets and {len(attributes)} attributes as documented")


if __name__ == "__main__":
    main()
