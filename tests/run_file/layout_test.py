"""run.h5 holds exactly what docs/run-file.md documents: every dataset of its
"Datasets" table with the documented shape and H5MD `unit` attribute (the unit
column read through "The unit attribute" table of the run's control mode), every
attribute of its "Attributes" table, and nothing the tables leave out; no numeric
dataset without a unit. The end_state.h5 beside it holds exactly what its table
("The end state") says: those root attributes, and under each group listed the
objects, attributes and values of run.h5. Checked on a run made here under each
control mode.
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
RUN = """\
system: {{n: {n}, lx: 8, seed: 5, excluded_layers: 1}}
friction: {{model: binary, frictional_fraction: 0.5}}
control: {control}
run: {{strain: 0.3, settle_time: 0, undrained_settle_time: 0, sample_every: 0.01}}
output: {{snapshot_every: 0.1}}
"""
CONTROLS = {"pressure": "{mode: pressure, J: 1.0e-2}", "volume": "{mode: volume, phi: 0.76, rate: 1.0e-2}"}


def section_rows(text, title):
    """The table rows (lists of cells) of one '## title' section."""
    body = text.split("## " + title + "\n", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in body.splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[1:]  # the header


def documented_datasets(text):
    """path -> (shape symbols, unit column)"""
    out = {}
    for cells in section_rows(text, "Datasets"):
        path = cells[0].strip("`")
        shape = tuple(s.strip() for s in cells[1].strip("()").split(",") if s.strip())
        out[path] = (shape, cells[2])
    return out


def optional_datasets(text):
    """Datasets documented as present "only in" some runs (e.g. /checkpoint/id, in
    runs large enough to re-sort their disks): checked when present."""
    return {cells[0].strip("`") for cells in section_rows(text, "Datasets") if cells[3].startswith("only in")}


def documented_unit_strings(text):
    """control mode -> {unit column entry -> `unit` attribute (None: no attribute)}"""
    out = {"pressure": {}, "volume": {}}
    for cells in section_rows(text, "The unit attribute"):
        for mode, cell in zip(("pressure", "volume"), cells[1:3]):
            out[mode][cells[0]] = cell.strip("`") if cell.startswith("`") else None
    return out


def walk_datasets(group, prefix=""):
    """Every dataset path, hard links included (h5py's visititems sees a linked
    object once)."""
    import h5py

    for name in group:
        obj = group[name]
        path = prefix + "/" + name
        if isinstance(obj, h5py.Dataset):
            yield path, obj
        else:
            yield from walk_datasets(obj, path)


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


END_STATE_SECTION = "The end state (end_state.h5)"


def documented_end_state(text):
    """(root attribute -> documented meaning, groups copied from run.h5)"""
    root, groups = {}, []
    for cells in section_rows(text, END_STATE_SECTION):
        obj, attribute = cells[0].strip("`"), cells[1].strip("`")
        if attribute:
            root[attribute] = cells[2]
        else:
            groups.append(obj)
    return root, groups


def decoded(value):
    return value.decode() if isinstance(value, bytes) else value


def same_value(a, b):
    import numpy

    return numpy.array_equal(numpy.asarray(a), numpy.asarray(b))


def check_end_state(folder, mode, end_state_doc, failures):
    """end_state.h5 against its table and against the run.h5 beside it."""
    root_doc, groups = end_state_doc
    with h5py.File(os.path.join(folder, "run.h5"), "r") as run, \
            h5py.File(os.path.join(folder, "end_state.h5"), "r") as end:
        if set(end.attrs) != set(root_doc):
            failures.append(f"{mode}: end_state.h5 root attributes {sorted(end.attrs)}, documented {sorted(root_doc)}")
        if decoded(end.attrs.get("schema")) != "dst.end_state" or end.attrs.get("schema_version") != 1:
            failures.append(f"{mode}: end_state.h5 schema {end.attrs.get('schema')!r} "
                            f"version {end.attrs.get('schema_version')!r}")
        if set(end) != {g.strip("/") for g in groups}:
            failures.append(f"{mode}: end_state.h5 holds {sorted(end)}, documented {groups}")
        for group in groups:
            names_end, names_run = [], []
            end[group].visit(names_end.append)
            run[group].visit(names_run.append)
            if sorted(names_end) != sorted(names_run):
                failures.append(f"{mode}: end_state.h5 {group} holds {sorted(set(names_end) ^ set(names_run))} "
                                "where run.h5 does not, or the other way")
                continue
            for name in [""] + names_end:
                path = group + ("/" + name if name else "")
                e, r = end[path], run[path]
                if set(e.attrs) != set(r.attrs):
                    failures.append(f"{mode}: end_state.h5 {path}: attributes {sorted(e.attrs)}, run.h5 {sorted(r.attrs)}")
                    continue
                for key in r.attrs:
                    if not same_value(decoded(e.attrs[key]), decoded(r.attrs[key])):
                        failures.append(f"{mode}: end_state.h5 {path} @{key} differs from run.h5's")
                if isinstance(r, h5py.Dataset):
                    if e.shape != r.shape or e.dtype != r.dtype or not same_value(e[()], r[()]):
                        failures.append(f"{mode}: end_state.h5 {path}: not run.h5's values")
                    if path.startswith("/checkpoint") and e.size > 0 and not (e.compression == "gzip" and e.shuffle):
                        failures.append(f"{mode}: end_state.h5 {path}: not shuffled and deflated")


def check_run(dst, work, mode, datasets, optional, attributes, unit_strings, end_state_doc, failures):
    folder = os.path.join(work, mode)
    os.makedirs(folder)
    with open(os.path.join(folder, "run.yaml"), "w") as f:
        f.write(RUN.format(n=N, control=CONTROLS[mode]))
    subprocess.run([dst, "run", os.path.join(folder, "run.yaml"), "-o", os.path.join(folder, "out"), "-q"],
                   check=True, stdout=subprocess.DEVNULL)
    units = unit_strings[mode]
    with h5py.File(os.path.join(folder, "out", "run.h5"), "r") as f:
        cp = f["checkpoint"].attrs
        W = int(cp["n_bottom"] + cp["n_top"])
        symbols = {"N": N, "W": W, "M": N + W, "F": 4, "B": 20,
                   "S": f["observables/strain/step"].shape[0], "C": f["checkpoint/history_i"].shape[0]}
        # one velocity-profile block per samples_per_block samples, the last one partial
        per_block = int(f["observables/velocity_profile_blocks"].attrs["samples_per_block"])
        symbols["K"] = -(-symbols["S"] // per_block)
        # 0.3 strain sampled every 0.01 from strain 0 (the last sample may fall either side of 0.3)
        if not 30 <= symbols["S"] <= 31:
            failures.append(f"{mode}: {symbols['S']} samples, expected 30 or 31")
        for path, (shape, unit_column) in datasets.items():
            if path not in f:
                if path not in optional:
                    failures.append(f"{mode}: {path}: documented, not in the file")
                continue
            if not isinstance(f[path], h5py.Dataset):
                failures.append(f"{mode}: {path}: documented as a dataset, is a group")
                continue
            want = tuple(symbols[s] if s in symbols else int(s) for s in shape)
            if f[path].shape != want:
                failures.append(f"{mode}: {path}: shape {f[path].shape}, documented {shape} = {want}")
            if unit_column not in units:
                failures.append(f"{path}: unit column '{unit_column}' is not in 'The unit attribute' table")
                continue
            unit = f[path].attrs.get("unit")
            unit = unit.decode() if isinstance(unit, bytes) else unit
            if unit != units[unit_column]:
                failures.append(f"{mode}: {path}: unit attribute {unit!r}, documented {units[unit_column]!r}")
        found_datasets, found_attributes = [], set()
        for path, obj in walk_datasets(f):
            found_datasets.append(path)
            if obj.dtype.kind in "iuf" and "unit" not in obj.attrs:
                failures.append(f"{mode}: {path}: a numeric dataset without a unit attribute")

        def visit(name, obj):
            for a in obj.attrs:
                found_attributes.add(("/" + name, a))

        f.visititems(visit)
        for a in f.attrs:
            found_attributes.add(("/", a))
        # the unit attributes are checked above, against the Datasets table
        found_attributes = {(obj, a) for obj, a in found_attributes if a != "unit"}
        for path in found_datasets:
            if path not in datasets:
                failures.append(f"{mode}: {path}: in the file, not documented in docs/run-file.md")
        for obj, name in sorted(attributes - found_attributes):
            failures.append(f"{mode}: {obj} @{name}: documented, not in the file")
        for obj, name in sorted(found_attributes - attributes):
            failures.append(f"{mode}: {obj} @{name}: in the file, not documented in docs/run-file.md")
        # the box follows the snapshots: its step and time are the positions' (hard links)
        for group in ("all", "walls"):
            box, position = f[f"particles/{group}/box/edges"], f[f"particles/{group}/position"]
            if box["step"].id != position["step"].id or box["time"].id != position["time"].id:
                failures.append(f"{mode}: {group}: box/edges step and time are not the positions' (hard links)")
        gaps = f["particles/all/box/edges/value"][:, 1]
        final_gap = cp["y_top"] - cp["y_bottom"]
        if gaps[-1] != final_gap:
            failures.append(f"{mode}: the last box row's gap {gaps[-1]} is not the final gap {final_gap}")
        moves = len(set(gaps.tolist())) > 1
        if moves != (mode == "pressure"):
            failures.append(f"{mode}: box gaps {gaps.tolist()}: the gap should move under pressure control only")
        author = f["h5md/author"].attrs["name"]
        author = author.decode() if isinstance(author, bytes) else author
        if author != "Layout Test Author":
            failures.append(f"{mode}: /h5md/author name {author!r}, not DST_AUTHOR")
    check_end_state(os.path.join(folder, "out"), mode, end_state_doc, failures)


def main():
    with open(DOC) as f:
        text = f.read()
    datasets = documented_datasets(text)
    optional = optional_datasets(text)
    attributes = documented_attributes(text)
    unit_strings = documented_unit_strings(text)
    end_state_doc = documented_end_state(text)
    assert len(end_state_doc[0]) == 3 and len(end_state_doc[1]) == 3, "the end state's table did not parse"
    assert len(datasets) > 90 and len(attributes) > 60, "the doc's tables did not parse"
    assert len(unit_strings["pressure"]) >= 8, "the doc's unit table did not parse"
    os.environ["DST_AUTHOR"] = "Layout Test Author"
    failures = []
    with tempfile.TemporaryDirectory() as work:
        for mode in CONTROLS:
            check_run(DST, work, mode, datasets, optional, attributes, unit_strings, end_state_doc, failures)
    for line in failures:
        print("FAIL:", line)
    if failures:
        sys.exit(1)
    print(f"run.h5 layout, both control modes: {len(datasets)} datasets with their units and "
          f"{len(attributes)} attributes as documented; end_state.h5 holds {', '.join(end_state_doc[1])} of it")


if __name__ == "__main__":
    main()
