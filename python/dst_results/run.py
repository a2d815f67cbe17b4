"""Run files (run.h5, checkpoint.h5) and end states (end_state.h5): the layout is
docs/run-file.md.

Internal units: mean disk diameter d = 1, fluid viscosity eta0 = 1, and P = 1
(pressure control) or f_cl = 1 (volume control). The unit strings below say which.
"""
import importlib.util
import re

import numpy as np

from .table import Table

SCHEMA = "dst.run"
SCHEMA_VERSION = 1
END_STATE_SCHEMA = "dst.end_state"


def _units_for(mode):
    """Unit strings of one control mode: stress, time, velocity."""
    if mode == "volume":
        return {"stress": "f_cl/d", "time": "eta0 d/f_cl", "velocity": "f_cl/eta0", "rate": "f_cl/(eta0 d)"}
    return {"stress": "P", "time": "eta0/P", "velocity": "d P/eta0", "rate": "P/eta0"}


def observable_units(mode):
    """Unit of every /observables element (the sampled series) under a control mode."""
    u = _units_for(mode)
    return {
        "step": "", "time": u["time"], "strain": "1",
        "phi": "1", "eta": "eta0", "mu": "1",
        "sigma_xy": u["stress"], "pressure": u["stress"], "sigma_xx": u["stress"],
        "chi_f": "1", "chi_f_force": "1", "z": "1", "sliding_fraction": "1",
        "mean_overlap": "d", "max_overlap": "d", "velocity_slope": "gammadot",
        "wall_shear_stress": u["stress"], "wall_normal_stress": u["stress"], "gap": "d",
    }


def summary_units(mode):
    """Unit of every /summary attribute (value and its _err) under a control mode."""
    u = _units_for(mode)
    units = {
        "phi": "1", "eta": "eta0", "mu": "1", "chi_f": "1", "chi_f_force": "1", "z": "1",
        "pressure": u["stress"], "sigma_xy": u["stress"],
        "J": "1", "fcl_pd": "1", "rate": "1", "gammadot": u["rate"], "velocity_slope": "gammadot",
        "mean_overlap": "d", "max_overlap": "d", "strain": "1", "transient_strain": "1",
        "measured_time": u["time"], "phi_drift_z": "1", "eta_drift_z": "1", "samples": "", "steps": "",
        "wall_seconds": "s", "cpu_seconds": "s", "dt": u["time"], "transient_detected": "",
        "termination": "", "message": "",
    }
    for name in ("phi", "eta", "mu", "chi_f", "chi_f_force", "z", "pressure", "sigma_xy"):
        units[name + "_err"] = units[name]
        units[name + "_err_converged"] = ""
    return units


def _text(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "SO":
        return [_text(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        return v.item()
    return v


def _attrs(obj):
    return {k: _text(v) for k, v in obj.attrs.items()}


def _control_mode(resolved_yaml):
    """'pressure' or 'volume', from the resolved configuration (PyYAML when present)."""
    if importlib.util.find_spec("yaml") is not None:
        import yaml

        config = yaml.safe_load(resolved_yaml) or {}
        return (config.get("control") or {}).get("mode", "pressure")
    block = re.search(r"^control:\n((?:[ \t]+.*\n?)*)", resolved_yaml, re.M)
    found = re.search(r"^\s+mode:\s*(\w+)", block.group(1), re.M) if block else None
    return found.group(1) if found else "pressure"


class Run:
    """One run file, read whole (small: a few MB for the paper's runs).

    series            every sampled observable against step, time and strain: a
                      DataFrame where pandas is installed, else a Table (dict of arrays)
    velocity_profile  relative_height, value (mean v_x per bin over `window`: "measured",
                      the samples after the transient, in a finished run), window_count,
                      count and sum (every sample), v_over_gammadot_h (value / (gammadot *
                      mean gap)), gap, gammadot
    velocity_profile_blocks  step, time, value (K, B) block means, first_sample, sum and
                      count (K, B) per block of 10 samples; None in older files
    snapshots         step, time, strain (nsnap,), position (nsnap, n, 2), angle and
                      frictional_contacts (nsnap, n), diameter and friction_coefficient (n,)
    walls             the wall disks: position, angle, frictional_contacts as above,
                      diameter (nw,), top (nw,) 1 for the top wall
    box               edges [lx, gap] (final), boundary ['periodic', 'none']; for files
                      with a time-dependent box also step, time and edges_value (F, 2):
                      [lx, gap] of each snapshot
    final_state       the /checkpoint group (final positions, velocities...) or None
    summary           /summary attributes; parameters: /parameters (resolved_yaml...)
    units             name -> unit of series columns, summary keys and profile fields
    """

    def __repr__(self):
        return (f"Run({self.path!r}, mode={self.control_mode}, samples={len(self.series['step'])}, "
                f"snapshots={len(self.snapshots['step'])}, termination={self.summary.get('termination')})")


def _series(obs, units, pandas):
    strain = obs["strain"]
    data = {"step": strain["step"][()], "time": strain["time"][()], "strain": strain["value"][()]}
    for name in sorted(obs):
        if name in ("strain", "velocity_profile", "velocity_profile_blocks"):
            continue
        data[name] = obs[name]["value"][()]
    attrs = {"units": {n: units.get(n) for n in data}}
    if pandas:
        import pandas as pd

        frame = pd.DataFrame(data)
        frame.attrs.update(attrs)
        return frame
    table = Table(data)
    table.attrs.update(attrs)
    return table


def _particle_group(g):
    out = {
        "step": g["position/step"][()], "time": g["position/time"][()],
        "position": g["position/value"][()], "angle": g["angle/value"][()],
        "frictional_contacts": g["frictional_contacts/value"][()].astype(np.int64),
        "diameter": g["diameter"][()],
    }
    if "strain" in g["position"]:
        out["strain"] = g["position/strain"][()]
    for optional in ("friction_coefficient", "top"):
        if optional in g:
            out[optional] = g[optional][()]
    return out


def _box(box):
    """The box: edges [lx, gap] at the end, and for files that keep the box as an
    H5MD time series (edges/{step,time,value}: the gap moves under pressure control)
    that series per snapshot as step, time and edges_value (F, 2). Older files
    hold the final box only (edges a dataset)."""
    out = {"dimension": int(box.attrs["dimension"]), "boundary": _text(box.attrs["boundary"])}
    edges = box["edges"]
    if hasattr(edges, "keys"):  # a group: the time-dependent element
        value = edges["value"][()]
        out.update({"step": edges["step"][()], "time": edges["time"][()], "edges_value": value,
                    "edges": value[-1] if len(value) else np.full(2, np.nan)})
    else:
        out["edges"] = edges[()]
    return out


def load_run(path, pandas=None):
    """A run file (run.h5 or checkpoint.h5) as a Run; raises ValueError for a file
    that is not a dst run file."""
    import h5py

    use_pandas = pandas if pandas is not None else importlib.util.find_spec("pandas") is not None
    run = Run()
    run.path = str(path)
    with h5py.File(path, "r") as f:
        schema = _text(f.attrs.get("schema"))
        if schema == END_STATE_SCHEMA:
            raise ValueError(f"{path}: an end state, not a run file: it holds the final state only "
                             "(read it with load_end_state)")
        if schema != SCHEMA:
            raise ValueError(f"{path}: not a dst run file (schema attribute is {schema!r}, not {SCHEMA!r})")
        run.schema_version = int(f.attrs["schema_version"])
        run.h5md = {"version": list(f["h5md"].attrs["version"]), "author": _attrs(f["h5md/author"]),
                    "creator": _attrs(f["h5md/creator"])}
        run.parameters = _attrs(f["parameters"])
        run.parameters["resolved_yaml"] = _text(f["parameters/resolved_yaml"][()])
        run.control_mode = _control_mode(run.parameters["resolved_yaml"])
        obs_units = observable_units(run.control_mode)
        sum_units = summary_units(run.control_mode)
        run.summary = _attrs(f["summary"]) if "summary" in f else {}
        run.series = _series(f["observables"], obs_units, use_pandas)

        snapshots = _particle_group(f["particles/all"])
        walls = _particle_group(f["particles/walls"])
        run.snapshots, run.walls = snapshots, walls
        run.box = _box(f["particles/all/box"])

        prof = f["observables/velocity_profile"]
        profile = {k: prof[k][()] for k in ("relative_height", "value", "count", "sum")}
        # The window value averages (the measured one in a finished run); files made
        # before the blocks averaged every sample, so their count is the window's.
        profile["window"] = _text(prof.attrs.get("window", "all_samples"))
        profile["window_count"] = prof["window_count"][()] if "window_count" in prof else profile["count"]
        # v_x is measured in the frame where the centre line is at rest, so the walls
        # move at about +-gammadot h/2: v / (gammadot h) runs from -1/2 to 1/2.
        gammadot = run.summary.get("gammadot", np.nan)
        gap_series = run.series["gap"]
        gap = float(np.mean(gap_series)) if len(gap_series) else float(run.box["edges"][1])
        profile["gammadot"], profile["gap"] = gammadot, gap
        # Bins no disk visited hold 0 in the file; NaN here, so they cannot pass for a measurement.
        with np.errstate(invalid="ignore", divide="ignore"):
            profile["v_over_gammadot_h"] = np.where(profile["window_count"] > 0, profile["value"] / (gammadot * gap),
                                                    np.nan)
        if "velocity_profile_blocks" in f["observables"]:
            blocks = f["observables/velocity_profile_blocks"]
            run.velocity_profile_blocks = {k: blocks[k][()] for k in ("step", "time", "value", "first_sample", "sum", "count")}
        else:
            run.velocity_profile_blocks = None
        run.velocity_profile = profile

        run.final_state = None
        if "checkpoint" in f:
            cp = f["checkpoint"]
            run.final_state = {k: cp[k][()] for k in cp}
            run.final_state.update(_attrs(cp))

    u = _units_for(run.control_mode)
    run.units = dict(obs_units)
    run.units.update({"summary." + k: v for k, v in sum_units.items()})
    run.units.update({
        "velocity_profile.relative_height": "1", "velocity_profile.value": u["velocity"],
        "velocity_profile.sum": u["velocity"], "velocity_profile.count": "",
        "velocity_profile.v_over_gammadot_h": "gammadot h", "velocity_profile.gap": "d",
        "velocity_profile.gammadot": u["rate"],
        "snapshots.position": "d", "snapshots.angle": "rad", "snapshots.diameter": "d",
        "snapshots.frictional_contacts": "", "snapshots.friction_coefficient": "1",
        "snapshots.time": u["time"], "snapshots.strain": "1", "box.edges": "d",
        "box.edges_value": "d", "box.time": u["time"], "box.step": "",
    })
    return run


class EndState:
    """The final state of a run, as a warm start reads it (docs/run-file.md, "The end
    state"): from an end_state.h5, or from the /checkpoint of a run.h5, the same fields.

    path, schema      the file and its schema ("dst.end_state" or "dst.run")
    parameters        /parameters: resolved_yaml, config_hash, git_describe, seed...
    h5md              the H5MD header: version, author, creator
    control_mode      "pressure" or "volume"
    state             every /checkpoint dataset (x, y, radius, kind, history_i...) and
                      attribute (n_free, lx, y_bottom, strain, dt...)
    units             name -> unit string of each /checkpoint dataset
    """

    def __repr__(self):
        n = len(self.state.get("x", ()))
        return f"EndState({self.path!r}, schema={self.schema}, disks={n}, strain={self.state.get('strain')})"


def load_end_state(path):
    """An end_state.h5, or the final state in a run.h5's /checkpoint, as an EndState;
    raises ValueError for a file that holds neither."""
    import h5py

    end = EndState()
    end.path = str(path)
    with h5py.File(path, "r") as f:
        end.schema = _text(f.attrs.get("schema"))
        if end.schema not in (END_STATE_SCHEMA, SCHEMA):
            raise ValueError(f"{path}: not a dst end state or run file (schema attribute is {end.schema!r})")
        if "checkpoint" not in f:
            raise ValueError(f"{path}: holds no final state (no /checkpoint group: the run did not finish)")
        end.h5md = {"version": list(f["h5md"].attrs["version"]), "author": _attrs(f["h5md/author"]),
                    "creator": _attrs(f["h5md/creator"])}
        end.parameters = _attrs(f["parameters"])
        end.parameters["resolved_yaml"] = _text(f["parameters/resolved_yaml"][()])
        end.control_mode = _control_mode(end.parameters["resolved_yaml"])
        cp = f["checkpoint"]
        end.state = {k: cp[k][()] for k in cp}
        end.units = {k: _text(cp[k].attrs["unit"]) for k in cp if "unit" in cp[k].attrs}
        end.state.update(_attrs(cp))
    return end
