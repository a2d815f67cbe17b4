"""Fits (FIT.json, written by `dst fit`): every fitted parameter with its interval.

A FIT.json holds its parameters as {"value": v, "err": sigma} objects at any depth
(top-level combination-law parameters, per-group fits, `joint`, `two_stage`,
`chi_f_model`, `phi_model`, knots of interpolated laws); docs/fitting.md says what
each means. load_fit collects all of them under slash-separated paths.
"""
import json
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Parameter:
    value: float  # None where the fit could not determine it
    err: float    # one-sigma standard error (from the fit's covariance)

    def interval(self, z=1.0):
        """(value - z err, value + z err); z = 1.96 for 95 %. (nan, nan) if undetermined."""
        if self.value is None or self.err is None:
            return (math.nan, math.nan)
        return (self.value - z * self.err, self.value + z * self.err)

    @property
    def low(self):
        return self.interval()[0]

    @property
    def high(self):
        return self.interval()[1]


class Fit:
    """parameters: path -> Parameter ("phic_f", "b_k", "groups/0.2/phic",
    "joint/phic/b", "phi_model/kprime_law/knots/0"...); groups: one dict of
    Parameters per group of a per-group fit, with the group's label under "group";
    raw: the whole JSON (kind, determined, inputs, covariances...)."""

    def __init__(self, path, raw):
        self.path, self.raw = str(path), raw
        self.kind = raw.get("kind")
        self.determined = raw.get("determined")
        self.parameters = {}
        self.groups = []
        _collect(raw, "", self.parameters)
        for g in raw.get("groups") or []:
            entry = {"group": g.get("group")}
            _collect(g, "", entry)
            self.groups.append(entry)

    def __getitem__(self, name):
        return self.parameters[name]

    def __repr__(self):
        return f"Fit({self.path!r}, kind={self.kind}, {len(self.parameters)} parameters)"


def _is_parameter(x):
    return isinstance(x, dict) and "value" in x and "err" in x


def _collect(node, prefix, out):
    if _is_parameter(node):
        out[prefix] = Parameter(node["value"], node["err"])
        return
    if isinstance(node, dict):
        for key, child in node.items():
            _collect(child, f"{prefix}/{key}" if prefix else key, out)
    elif isinstance(node, list):
        for k, child in enumerate(node):
            label = child.get("group", k) if isinstance(child, dict) else k
            _collect(child, f"{prefix}/{label}", out)


def load_fit(path):
    """A FIT.json as a Fit."""
    with open(path) as f:
        return Fit(path, json.load(f))
