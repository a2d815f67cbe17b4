"""Family tables (RESULTS/<family>/table.csv) and prediction CSVs.

Two layouts are read:
- dst's since issue 22: plain CSV, the header on the first line, and `table.json`
  beside it (schemas/table.schema.json, in the spirit of CSVW; `table.csv-metadata.json`,
  the CSVW name, is accepted too) describing the columns, one entry per column
  {name, unit, description, dtype}, CSVW's `tableSchema.columns` accepted too, and
  whether the table is partial ("partial": true, "partial_reason");
- the layout of tables written before it (the committed results/): one `#` line
  describing the units of the columns ("name = definition; ..."), optionally a
  `# partial: ...` line, then the header and the rows.
Where both exist the sidecar wins.
"""
import csv
import hashlib
import importlib.util
import io
import json
import os
import warnings

import numpy as np

# Columns that hold text whatever their values look like (a run id may be all digits).
TEXT_COLUMNS = {"run_id", "family", "protocol", "model", "termination"}

# Old-layout tables only (no table.json): what their units line does not say about
# the columns. New tables take every column's unit and description from table.json,
# written from TableColumnSpecs (sweep/src/table.cpp, docs/workflows.md "Tables");
# python.dst_results (FreshTable) checks that both give the same units.
KNOWN_COLUMNS = {
    "run_id": ("", "first replica's run id (results/runs/<run_id>)"),
    "family": ("", "family name"),
    "protocol": ("", "protocol of the family (docs/workflows.md)"),
    "model": ("", "friction model"),
    "frictional_fraction": ("1", "fraction of frictional disks (binary model)"),
    "D": ("1", "D of the d_family protocol, f_cl/(P d) = D (J/J0)^(-alpha)"),
    "alpha": ("1", "alpha of the d_family protocol"),
    "J0": ("1", "J0 of the d_family protocol"),
    "transient_strain": ("1", "strain discarded before averaging"),
    "measured_time": ("eta0/P (pressure control) or eta0 d/f_cl (volume control)", "time averaged over"),
    "replicas": ("1", "seed replicas averaged in this row"),
    "termination": ("", "worst termination among the row's replicas"),
}


def _parse_units_line(line):
    """{column or pattern: definition} and the general notes of a `#` units line."""
    text = line.lstrip("#").strip()
    definitions, notes = {}, []
    for item in text.split(";"):
        item = item.strip()
        if " = " not in item:
            if item:
                notes.append(item)
            continue
        name, definition = (s.strip() for s in item.split(" = ", 1))
        # The last item ends the line's definitions: "x = ... . A general note."
        if ". " in definition:
            definition, note = definition.split(". ", 1)
            notes.append(note.strip())
        if name == "nan":
            notes.append("nan = " + definition)
            continue
        definitions[name] = definition.rstrip(".")
    return definitions, notes


def _unit_of(definition):
    """`sigma_xy/(eta0*gammadot) in eta0` -> 'eta0'; a definition without ' in ' is a
    ratio, a fraction or a count: dimensionless ('1')."""
    if " in " in definition:
        return definition.split(" in ", 1)[1].strip()
    return "1"


def _legacy_columns(names, definitions):
    columns = {}
    for name in names:
        unit, description = KNOWN_COLUMNS.get(name, (None, ""))
        if name in definitions:
            description = definitions[name]
            unit = _unit_of(description)
        elif name.endswith("_err_converged"):
            base = name[: -len("_err_converged")]
            unit, description = "1", f"1 when the standard error of {base} converged (blocking plateau), else 0"
        elif name.endswith("_err") and name[:-4] in definitions:
            base = name[:-4]
            unit = _unit_of(definitions[base])
            description = definitions.get("*_err", "standard error") + f" of {base}"
        columns[name] = {"name": name, "unit": unit, "description": description,
                         "dtype": "string" if name in TEXT_COLUMNS else None}
    return columns


def _sidecar_path(path):
    # table.json (tables), NAME.csv-metadata.json (CSVW), NAME.csv.json (predictions)
    for candidate in (os.path.splitext(path)[0] + ".json", path + "-metadata.json", path + ".json"):
        if os.path.exists(candidate):
            return candidate
    return None


def _load_sidecar(path):
    """The parsed sidecar of a CSV, or None."""
    sidecar = _sidecar_path(path)
    if sidecar is None:
        return None
    with open(sidecar) as f:
        return json.load(f)


def _sidecar_partial(meta):
    """None: the sidecar says nothing; False: complete; else the reason it is partial."""
    if not isinstance(meta, dict) or "partial" not in meta:
        return None
    partial = meta["partial"]
    if partial is True:  # dst's table.json: a bool and its reason
        return meta.get("partial_reason") or "partial"
    if partial in (False, None):
        return False
    return str(partial)  # a sidecar that gives the reason itself


def _check_sidecar_matches(path, meta):
    """dst's table.json names the SHA-256 of its CSV: a pair torn by a crash between
    the two writes (the next dst make rewrites both) is reported, not silently used."""
    expected = meta.get("table_sha256") if isinstance(meta, dict) else None
    if not expected:
        return True
    with open(path, "rb") as f:
        actual = hashlib.sha256(f.read()).hexdigest()
    if actual != expected:
        warnings.warn(f"{path}: its table.json describes another version of it (table_sha256 differs); "
                      "rerun dst make to rewrite both", stacklevel=3)
        return False
    return True


def _sidecar(path):
    """(columns by name, partial, notes) from a sidecar, or (None, None, [])."""
    meta = _load_sidecar(path)
    if meta is None:
        return None, None, []
    entries = meta
    if isinstance(meta, dict):
        entries = meta.get("columns") or (meta.get("tableSchema") or {}).get("columns") or []
    if isinstance(entries, dict):  # {name: description}, as prediction sidecars have it
        entries = [{"name": n, "description": d} for n, d in entries.items() if isinstance(d, str)]
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        return None, None, []  # a JSON file of that name that does not describe columns
    _check_sidecar_matches(path, meta)
    columns = {}
    for entry in entries:
        name = entry.get("name") or entry.get("titles")
        columns[name] = {"name": name, "unit": entry.get("unit"),
                         "description": entry.get("description", entry.get("dc:description", "")),
                         "dtype": entry.get("dtype", entry.get("datatype"))}
        if isinstance(columns[name]["dtype"], dict):  # CSVW: {"base": "double"}
            columns[name]["dtype"] = columns[name]["dtype"].get("base")
    notes = meta.get("notes", []) if isinstance(meta, dict) else []
    return columns, _sidecar_partial(meta), [n for n in notes if isinstance(n, str)]


def _legacy_partial(path):
    """The reason of a `# partial: ...` line of an old-layout table, or None."""
    with open(path, newline="") as f:
        for line in f:
            if not line.startswith("#"):
                return None
            if line.startswith("# partial"):
                return line.lstrip("# ").split(":", 1)[-1].strip()
    return None


def table_partial(path):
    """Why a dst table is partial ('8 of 10 runs done (dst make --no-runs)'), or None
    when it lists every run of its family: from table.json where there is one, else
    from the `# partial` line of an old-layout table."""
    side = _sidecar_partial(_load_sidecar(path))
    if side is not None:
        return side or None
    return _legacy_partial(path)


_FLOAT_TYPES = {"float", "float64", "double", "number", "decimal"}
_INT_TYPES = {"int", "int64", "integer", "long"}
_BOOL_TYPES = {"bool", "boolean"}


def _kind(dtype, values):
    """'float', 'int', 'bool' or 'string' for a column of text values."""
    if dtype:
        d = str(dtype).lower()
        if d in _FLOAT_TYPES:
            return "float"
        if d in _INT_TYPES:
            return "int"
        if d in _BOOL_TYPES:
            return "bool"
        return "string"
    try:
        for v in values:
            float(v)
    except ValueError:
        return "string"
    return "float"


def _read(path):
    """(header names, rows as lists of text, column metadata, partial, notes)."""
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    definitions, notes, partial = {}, [], None
    body_start = 0
    while body_start < len(lines) and lines[body_start].startswith("#"):
        line = lines[body_start]
        if line.startswith("# partial"):
            partial = line.lstrip("# ").split(":", 1)[-1].strip()
        else:
            d, n = _parse_units_line(line)
            definitions.update(d)
            notes += n
        body_start += 1
    records = list(csv.reader(io.StringIO("\n".join(lines[body_start:]))))
    if not records:
        raise ValueError(f"{path}: no header line")
    names, rows = records[0], [r for r in records[1:] if r]
    columns = _legacy_columns(names, definitions)
    side_columns, side_partial, side_notes = _sidecar(path)
    notes += [n for n in side_notes if n not in notes]
    if side_columns:
        for name in names:
            if name in side_columns:
                entry = side_columns[name]
                # A sidecar that says less (no unit, no dtype) keeps what the units line said.
                columns[name] = {k: (entry[k] if entry.get(k) not in (None, "") else columns[name][k])
                                 for k in ("name", "unit", "description", "dtype")}
    if side_partial is not None:
        partial = side_partial or None
    # A `partial` column (layout where each row says whether its family was complete).
    if partial is None and "partial" in names:
        k = names.index("partial")
        if any(r[k].strip().lower() in ("1", "true", "yes") for r in rows):
            partial = "some rows come from a partial family"
    for r in rows:
        if len(r) != len(names):
            raise ValueError(f"{path}: a row has {len(r)} fields, the header {len(names)}")
    return names, rows, columns, partial, notes


def _convert(kind, values):
    if kind == "float":
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    if kind == "int":
        return np.array([int(float(v)) for v in values], dtype=np.int64)
    if kind == "bool":
        return np.array([v.strip().lower() in ("1", "true", "yes") for v in values], dtype=bool)
    return np.array(values, dtype=str)


class Table(dict):
    """Columns as numpy arrays (name -> array), with `attrs` as a DataFrame has:
    attrs["units"] (name -> unit, '1' dimensionless, '' text, None unknown),
    attrs["columns"] (name -> {name, unit, description, dtype}), attrs["partial"]
    (None when the family was complete), attrs["notes"], attrs["path"]."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.attrs = {}


def load_table(path, pandas=None):
    """A dst table (or prediction CSV) with units attached: a pandas DataFrame where
    pandas is installed (pandas=None) or asked for (pandas=True), else a Table (dict
    of numpy arrays). Both carry .attrs["units"], .attrs["columns"], .attrs["partial"]."""
    names, rows, columns, partial, notes = _read(path)
    data = {}
    for k, name in enumerate(names):
        values = [r[k] for r in rows]
        kind = _kind(columns[name]["dtype"], values)
        columns[name]["dtype"] = {"float": "float64", "int": "int64", "bool": "bool", "string": "string"}[kind]
        data[name] = _convert(kind, values)
    attrs = {"units": {n: columns[n]["unit"] for n in names}, "columns": columns, "partial": partial,
             "notes": notes, "path": os.fspath(path)}
    use_pandas = pandas if pandas is not None else importlib.util.find_spec("pandas") is not None
    if use_pandas:
        import pandas as pd

        frame = pd.DataFrame({n: (data[n].astype(object) if data[n].dtype.kind == "U" else data[n]) for n in names},
                             columns=names)
        frame.attrs.update(attrs)
        return frame
    table = Table((n, data[n]) for n in names)
    table.attrs.update(attrs)
    return table


def read_rows(path):
    """The rows of a dst CSV as dicts (csv.DictReader), every value that parses as a
    float as that float, the rest as text; `#` lines skipped. [] for a missing path.
    This is what the figure scripts read (scripts/figures/dstfig.py)."""
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = []
    for raw in csv.DictReader(lines):
        row = {}
        for k, v in raw.items():
            try:
                row[k] = float(v)
            except (TypeError, ValueError):
                row[k] = v
        rows.append(row)
    return rows
