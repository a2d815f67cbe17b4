"""Small helpers of the report (scripts/report.py) shared by its section modules."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import dstfig  # noqa: E402
# The paper's constants and the rule comparing our b values with them (the one the test
# paper.b_exponents applies): python/dst_results/paper.py.
from dst_results import paper, table_partial  # noqa: E402

PAPER_B = paper.B_EXPONENTS


def fmt(entry, digits=3):
    if not isinstance(entry, dict) or entry.get("value") is None:
        return "not determined"
    return f"{entry['value']:.{digits}f} ± {entry['err']:.{digits}f}"


def table_info(path):
    if not os.path.exists(path):
        return None, None
    # table.json says whether the table is partial; a table written before it, its `# partial` line.
    partial = table_partial(path)
    return dstfig.read_table(path), ("partial: " + partial if partial else "complete")


def table_run_ids(path):
    """The run_id column of a family table as text (dstfig.read_csv would read an id
    such as 1234e567… as a number): one id per row, a row's replicas alike."""
    import csv
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [row["run_id"] for row in csv.DictReader(line for line in f if not line.startswith("#"))]


def seeds_per_row(rows):
    """The `replicas` counts of a table's rows, e.g. "2" or "1–2" (a seed still missing)."""
    counts = sorted({int(r["replicas"]) for r in rows if r.get("replicas") == r.get("replicas")})
    if not counts:
        return ""
    return str(counts[0]) if len(counts) == 1 else f"{counts[0]}–{counts[-1]}"


def settings_in_use(records, section, key, unit="", unset=None):
    """What the records say `section.key` was: one value, or each value with its run count.
    A value equal to `unset` (0 = no limit, for instance) is left out."""
    counts = {}
    for r in records:
        v = r["config"].get(section, {}).get(key)
        counts[v] = counts.get(v, 0) + 1
    shown = {v: n for v, n in counts.items() if v is not None and v != unset}
    if len(shown) == 1:
        return f"{next(iter(shown)):g}{unit}"
    return ", ".join(f"{v:g}{unit} ({n} runs)" for v, n in sorted(shown.items()))
