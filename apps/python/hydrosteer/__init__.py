"""hydrosteer from Python: load a scenario, run it with any controller, get the trace as numpy.

    import hydrosteer
    result = hydrosteer.run("scenarios/paper_4_2_1_no_disturbance.toml", controller="pid",
                            overrides={"simulation.duration_s": 2.0})
    result.trace["position_m"], result.units["position_m"], result.metrics["nrmse"]

Everything is validated by the C++ loader, the same as the CLI: a bad key raises InputError
with its file:line:column and what would be valid. docs/python.md describes the API.
"""
import functools
import json
import math
import os
import re
import tomllib

from ._hydrosteer import (InputError, Scenario, __version__, builtin_scenarios,
                          controller_types, git_commit)
from . import _hydrosteer as _core

__all__ = ["InputError", "Scenario", "Result", "load", "run", "run_batch", "check", "freqresp",
           "builtin_scenarios", "controller_types", "unit_of", "__version__", "git_commit"]


def load(source, overrides=None):
    """A Scenario from a TOML file path, a built-in name ("nominal", "open_loop"), a dict with
    the keys of a scenario file, or a Scenario; then `overrides` ({"plant.load.mass_kg": 120})
    replace single keys. Raises InputError (a ValueError) with the loader's message."""
    if isinstance(source, Scenario):
        scenario = source
    elif isinstance(source, dict):
        scenario = _core.parse(_toml_text(source), "<dict>", os.getcwd())
    else:
        scenario = _core.load(os.fspath(source))
    if overrides:
        scenario = _with_overrides(scenario, overrides)
    return scenario


def _with_overrides(scenario, overrides):
    """The one place overrides are applied: the scenario's complete TOML (every key, as
    Scenario.to_toml writes it), the dotted keys replaced, parsed again by the loader, so an
    override is validated exactly like a key in a file (unknown keys, bounds, cross-field rules).
    """
    document = tomllib.loads(scenario.to_toml())
    for dotted, value in overrides.items():
        *tables, key = dotted.split(".")
        table = document
        for i, name in enumerate(tables):
            table = table.setdefault(name, {})
            if not isinstance(table, dict):
                raise InputError(f"override '{dotted}': '{'.'.join(tables[:i + 1])}' is a "
                                 "value, not a table")
        table[key] = value
    keys = ", ".join(f"{k}={v!r}" for k, v in overrides.items())
    # The line numbers in an error are those of the generated text; the key path names the key.
    return _core.parse(_toml_text(document), f"<{scenario.source} with {keys}>", os.getcwd())


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)  # shortest round-trip form: the loader reads the same double
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(v)}"
                               for k, v in value.items()) + "}"
    # Anything else (numpy scalars included) as its own TOML-looking text; the loader judges it.
    return _toml_value(value.item()) if hasattr(value, "item") else json.dumps(str(value))


def _toml_text(document, prefix=""):
    """A dict of dicts as TOML text: each table's values, then its sub-tables."""
    lines = []
    for key, value in document.items():
        if not isinstance(value, dict):
            lines.append(f"{json.dumps(str(key))} = {_toml_value(value)}")
    for key, value in document.items():
        if isinstance(value, dict):
            name = f"{prefix}.{json.dumps(str(key))}" if prefix else json.dumps(str(key))
            lines.append(f"\n[{name}]")
            lines.append(_toml_text(value, name))
    return "\n".join(lines)


# Unit of a trace column from its name: SI units are the name's suffix ("pressure1_Pa",
# "e2_m_per_s", "input_gain_m_per_s3_V"); a name without one is dimensionless ("1": the
# saturated flag, fault codes, ratios).
_UNIT = re.compile(r"(?:_(?P<num>m|V|Pa|N|s))?(?:_per_(?P<den>s[23]?|m))?(?:_(?P<per>V))?$")


def unit_of(name):
    """"position_m" -> "m", "reference_jerk_m_per_s3" -> "m/s^3", "saturated" -> "1"."""
    match = _UNIT.search(name)
    num, den, per = match.group("num"), match.group("den"), match.group("per")
    if not (num or den):
        return "1"
    text = num or "1"
    if den:
        text += "/" + den.replace("2", "^2").replace("3", "^3")
    if per:
        text += "/" + per
    return text


class Result:
    """One run: status, the trace (name -> numpy array, one row per control instant, SI units
    in `units`), the metrics (every metric metrics.json knows, whole run and after the
    transient), the preflight's feasibility and the summary.json document."""

    def __init__(self, record):
        self._record = record
        self.status = record.status            # "completed", "diverged", ...
        self.ok = record.ok
        self.message = record.message          # how it ended, as `simulate` prints it
        self.stop_time_s = record.stop_time_s
        self.controller = record.controller    # "pid", "abc", "absmc_do", ..., "open_loop"
        self.warnings = record.warnings        # e.g. an infeasible reference; "" if none
        self.transient_s = record.transient_s

    @functools.cached_property
    def trace(self):
        return self._record.columns()

    @functools.cached_property
    def units(self):
        return {name: unit_of(name) for name in self.trace}

    @functools.cached_property
    def metrics(self):
        return self._record.metrics()

    @functools.cached_property
    def metrics_after_transient(self):
        return self._record.metrics_after_transient()

    @functools.cached_property
    def feasibility(self):
        return self._record.feasibility()

    @functools.cached_property
    def summary(self):
        """The same document `simulate` writes as summary.json."""
        return json.loads(self._record.summary_json())

    @functools.cached_property
    def step_response(self):
        """For a smooth_step reference: rise time (10-90 %), overshoot, 2 % settling time,
        steady-state error ... (summary.json's step_response, analysis/step_response.hpp);
        None for any other reference."""
        return self.summary.get("step_response")

    def __repr__(self):
        return (f"<hydrosteer.Result {self.controller} {self.status}: "
                f"rmse {self.metrics['rmse_m']:.4g} m>")


def _gains_arguments(gains, controller):
    if gains is None:
        return "", ""
    if isinstance(gains, dict):
        if controller and "type" not in gains and "controllers" not in gains:
            gains = {"type": controller, **gains}  # run(controller="pid", gains={...})
        return json.dumps(gains), ""
    return "", os.fspath(gains)


def _request(scenario, controller=None, gains=None, overrides=None):
    gains_json, gains_file = _gains_arguments(gains, controller)
    return _core.RunRequest(load(scenario, overrides), controller or "", gains_json, gains_file)


def run(scenario, controller=None, gains=None, overrides=None):
    """Runs `scenario` (anything load() takes) once, with its own controller or `controller`
    (a type name, controller_types()) and `gains`: a dict ({"type": "pid", ...} or a gains
    document) or the path of a gains JSON file (`hydrosteer tune`'s). Gains not given keep their
    defaults. Returns a Result; a failed run (diverged) is a Result with ok False."""
    return Result(_core.run(_request(scenario, controller, gains, overrides)))


def run_batch(runs, threads=0):
    """Runs many in parallel on the library's thread pool (analysis::run_batch), the GIL
    released: `runs` is a list of scenarios or of dicts of run()'s arguments. threads=0: one per
    core. Results in the order of `runs`."""
    requests = [_request(**r) if isinstance(r, dict) else _request(r) for r in runs]
    return [Result(record) for record in _core.run_batch(requests, threads)]


def check(scenario, overrides=None):
    """The feasibility of the scenario's reference for its plant, as `hydrosteer check`
    assesses it: {"assessed", "feasible", "findings": [...], utilisations and capabilities}."""
    return _core.check(load(scenario, overrides))


def freqresp(source, what="closed-loop", amplitudes=(0.05,), *, controller=None, overrides=None,
             from_Hz=None, to_Hz=None, points=40, excitation="stepped-sine", noise=False,
             refine=True, threads=0):
    """The frequency response of a scenario, as `hydrosteer freqresp` measures it
    (docs/frequency-response.md), without files.

    `what`: "valve", "actuator", "closed-loop" or "disturbance"; `amplitudes`: fractions of the
    rated input (valve range, half stroke, stall force), one curve each; `from_Hz`/`to_Hz`:
    the range (None: the kind's default); `controller`: a type whose paper gains replace the
    scenario's. Returns a dict: "curves" (one per amplitude) and "linearised" (the linearised
    loop at rest, or None), each with numpy arrays "frequency_Hz", "gain", "gain_dB",
    "phase_deg", "distortion", "coherence", "settled" and a "features" dict ("minus_3dB_Hz",
    "minus_90deg_Hz", "resonance_peak_dB", "peak_Hz", ...); "amplitude_effects", "notes", and
    "json" (freqresp.json's text). Raises InputError for a bad request or scenario."""
    scenario = load(source, overrides)
    nan = float("nan")
    return _core.freqresp(scenario, what, [float(a) for a in amplitudes],
                          nan if from_Hz is None else float(from_Hz),
                          nan if to_Hz is None else float(to_Hz), int(points), excitation,
                          controller or "", bool(noise), bool(refine), int(threads))
