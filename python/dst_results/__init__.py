"""Readers of what dst writes, with the units attached.

    from dst_results import load_table, load_run, load_fit
    table = load_table("results/paper_binary/table.csv")   # DataFrame, or dict of arrays
    table.attrs["units"]["eta"]                              # 'eta0'
    run = load_run("results/runs/<id>/run.h5")
    run.velocity_profile["v_over_gammadot_h"]                # v_x / (gammadot h) per height bin
    end = load_end_state("results/runs/<id>/end_state.h5")  # a committed final state
    end.state["x"], end.units["x"]                           # positions, 'd'
    fit = load_fit("results/fits/binary.json")
    fit.parameters["phic_f"].interval()                      # (low, high), one sigma

Needs numpy (and h5py for run files and end states); pandas is used where installed. The layout
of run.h5 is docs/run-file.md; the table columns are docs/workflows.md ("Tables").
"""
from .fit import Fit, Parameter, load_fit
from .run import EndState, Run, load_end_state, load_run
from .table import Table, load_table, read_rows, table_partial

__all__ = ["EndState", "Fit", "Parameter", "Run", "Table", "load_end_state", "load_fit", "load_run", "load_table", "read_rows", "table_partial"]
