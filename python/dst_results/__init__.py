"""Readers of what dst writes, with the units attached.

    from dst_results import load_table, load_run, load_fit
    table = load_table("results/paper_binary/table.csv")   # DataFrame, or dict of arrays
    table.attrs["units"]["eta"]                              # 'eta0'
    run = load_run("results/runs/<id>/run.h5")
    run.velocity_profile["v_over_gammadot_h"]                # v_x / (gammadot h) per height bin
    fit = load_fit("results/fits/binary.json")
    fit.parameters["phic_f"].interval()                      # (low, high), one sigma

Needs numpy (and h5py for run files); pandas is used where installed. The layout
of run.h5 is docs/run-file.md; the table columns are docs/workflows.md ("Tables").
"""
from .fit import Fit, Parameter, load_fit
from .run import Run, load_run
from .table import Table, load_table, read_rows, table_partial

__all__ = ["Fit", "Parameter", "Run", "Table", "load_fit", "load_run", "load_table", "read_rows", "table_partial"]
