"""hydrosteer from Python: load a scenario, run it with any controller, get the trace as numpy;
and every pipeline of the command line (simulate, check_gains, tune, reproduce, campaign,
run_realtime), the same library functions the CLI calls, writing the same files.

    import hydrosteer
    result = hydrosteer.run("scenarios/paper_4_2_1_no_disturbance.toml", controller="pid",
                            overrides={"simulation.duration_s": 2.0})
    result.trace["position_m"], result.units["position_m"], result.metrics["nrmse"]
    hydrosteer.run_realtime("nominal", out="out/run", duration_s=1.0)   # `hydrosteer run`

Everything is validated by the C++ loader, the same as the CLI: a bad key raises InputError
with its file:line:column and what would be valid; an output that cannot be written raises
OutputError (an OSError). docs/python.md describes the API.
"""
import difflib
import functools
import inspect
import json
import math
import os
import re
import tomllib

from ._hydrosteer import (InputError, OutputError, Scenario, __version__, builtin_scenarios,
                          controller_types, git_commit)
from . import _hydrosteer as _core

__all__ = ["InputError", "OutputError", "Scenario", "Result", "load", "run", "run_batch", "check", "freqresp",
           "simulate", "check_gains", "tune", "reproduce", "export_scenarios", "campaign",
           "campaign_replay", "campaign_report", "run_realtime", "identify", "validate_model",
           "excite", "EXIT_CODES",
           "builtin_scenarios", "controller_types", "unit_of", "__version__", "git_commit"]

# The command line's exit codes (app::ExitCode), by name: every pipeline's result has one.
EXIT_CODES = _core.exit_codes()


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
    if _override_items(overrides):
        scenario = _with_overrides(scenario, overrides)
    return scenario


def _override_items(overrides):
    """The (dotted key, value) pairs of `overrides`, a dict: the one check of what overrides
    may be (a list of "KEY=VALUE" texts, as --set takes, is a TypeError that says so)."""
    if overrides is None:
        return []
    if not hasattr(overrides, "items"):
        raise TypeError(f"overrides must be a dict of dotted keys to values, such as "
                        f"{{\"plant.load.mass_kg\": 120}}; got {type(overrides).__name__} "
                        f"{overrides!r:.80}")
    return list(overrides.items())


def _with_overrides(scenario, overrides):
    """The one place overrides are applied: the scenario's complete TOML (every key, as
    Scenario.to_toml writes it), the dotted keys replaced, parsed again by the loader, so an
    override is validated exactly like a key in a file (unknown keys, bounds, cross-field rules).
    """
    items = _override_items(overrides)
    document = tomllib.loads(scenario.to_toml())
    for dotted, value in items:
        *tables, key = dotted.split(".")
        table = document
        for i, name in enumerate(tables):
            table = table.setdefault(name, {})
            if not isinstance(table, dict):
                raise InputError(f"override '{dotted}': '{'.'.join(tables[:i + 1])}' is a "
                                 "value, not a table")
        table[key] = value
    keys = ", ".join(f"{k}={v!r}" for k, v in items)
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
        self.warnings = record.warnings        # a list, as summary["warnings"]; [] if none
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
    requests = [_request(**_run_arguments(i, r)) if isinstance(r, dict) else _request(r)
                for i, r in enumerate(runs)]
    return [Result(record) for record in _core.run_batch(requests, threads)]


def _run_arguments(index, arguments):
    """runs[index] of run_batch, checked against run()'s parameters (a TypeError naming the
    entry and run()'s arguments, not a private function)."""
    names = list(inspect.signature(run).parameters)
    unknown = [k for k in arguments if k not in names]
    if unknown:
        hints = [f"'{k}' (did you mean '{near[0]}'?)" if (near := difflib.get_close_matches(
            k, names, n=1)) else f"'{k}'" for k in unknown]
        raise TypeError(f"run_batch(): runs[{index}] has unknown argument(s) "
                        f"{', '.join(hints)}; run() takes {', '.join(names)}")
    if "scenario" not in arguments:
        raise TypeError(f"run_batch(): runs[{index}] has no 'scenario'; run() takes "
                        f"{', '.join(names)}")
    return arguments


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


# --- the pipelines: the library functions the CLI's commands call ------------------------------
# Each takes the command's options as keyword arguments, with the command's defaults, writes what
# the command writes, and returns a dict of its result with "exit_code" (EXIT_CODES). Invalid
# input raises InputError and an output that cannot be written OutputError, before anything is
# written; a run that fails is a result with a non-zero exit_code.

def _assignments(overrides):
    """{"plant.load.mass_kg": 120} -> ["plant.load.mass_kg=120"]: the overrides as `--set` takes
    them (the C++ override reader, io::parse_override, validates them as a file's keys)."""
    return [f"{key}={_toml_value(value)}" for key, value in _override_items(overrides)]


def _path(value):
    return "" if value is None else os.fspath(value)


def _script_dir():
    """python/*.py as installed next to this package (<prefix>/share/hydrosteer/python) or as the
    build tree mirrors it (<build>/share/hydrosteer/python); "" if neither is there."""
    here = os.path.dirname(os.path.abspath(__file__))
    for up in (("..", ".."), ("..", "..", "..", "..")):
        candidate = os.path.normpath(os.path.join(here, *up, "share", "hydrosteer", "python"))
        if os.path.isfile(os.path.join(candidate, "make_report.py")):
            return candidate
    return ""


def simulate(config=None, out="out/simulate", controller=None, gains=None, overrides=None,
             trace="mat", mat73=False):
    """`hydrosteer simulate`: runs the scenario (a file or built-in name; None: the paper's main
    result) and writes out/summary.json and the trace files `trace` names (none, csv, mat, all).
    Returns {"exit_code", "status", "files", "warnings", "text"} (text: what the CLI prints)."""
    return _core.simulate(_path(config), _assignments(overrides), controller or "", _path(gains),
                          os.fspath(out), trace, mat73)


def check_gains(config=None, controller=None, gains=None, overrides=None,
                disturbance_rate_bound=None, min_gain_margin_dB=None,
                min_delay_margin_periods=None, operating_points=None, campaign=None,
                **absmc_do_gains):
    """`hydrosteer check gains`: the gain certificate of the scenario's controller (None: the
    paper's ABSMC-DO on 4.2.1). ABSMC-DO gains are replaced by name (k1=250, eps=0.8; the names
    of `absmc_do_gain_names()`); the margins and operating points not given keep the CLI's
    defaults. Returns {"exit_code", "result" (PASS, FAIL, NOT CHECKED),
    "lines": [{"condition", "verdict", "detail", "assumption"}], "text" (what the CLI prints),
    ...}. With campaign (a campaign file, e.g. the uncertainty set U) also the sampled-loop
    analysis at each rig of its sample: "unstable_rigs", "gain_margin_dB" and
    "delay_margin_periods" (min, median, max over the stable rigs); stability only."""
    known = _core.absmc_do_gain_names()
    unknown = sorted(set(absmc_do_gains) - set(known))
    if unknown:
        raise TypeError(f"check_gains() got unknown arguments {unknown}; ABSMC-DO gains: {known}")
    ordered = [(name, float(absmc_do_gains[name])) for name in known if name in absmc_do_gains]
    return _core.check_gains(_path(config), _assignments(overrides), controller or "",
                             _path(gains), ordered, disturbance_rate_bound, min_gain_margin_dB,
                             min_delay_margin_periods, operating_points, _path(campaign))


def absmc_do_gain_names():
    """The ABSMC-DO gains check_gains replaces by name, in the order `check gains` lists them."""
    return _core.absmc_do_gain_names()


def tune(out="out/tune/gains.json", evaluations=300, seed=1, threads=0, duration_s=6.0,
         campaign=None, statistic=None, config=None, controller=None, progress=None):
    """`hydrosteer tune`: PID, ABC and ABSMC-DO tuned with the same budget on the nominal
    scenario (or, with a campaign file, its controllers on its samples for `statistic`: "mean"
    (the default), "p95" or "max"; refused without a campaign); writes the gains file `out`.
    progress(stage, done, total) is called from the tuning threads.
    Returns {"exit_code", "gains_file", "controllers": [{"label", "type", "start_cost",
    "best_cost", "evaluations", "clamped"}]}: start_cost is the cost of the starting gains
    clamped into the search box, and "clamped" lists the gains that were ({"key", "value",
    "clamped"}; empty: start_cost is the starting gains' own). With config (a scenario file or
    built-in name) and controller (a type such as "pid" or "arc-leso") one law is
    tuned on that scenario; controller with a campaign tunes only the campaign's controllers of
    that type."""
    return _core.tune(os.fspath(out), evaluations, seed, threads, duration_s, _path(campaign),
                      statistic or "", os.fspath(config) if config is not None else "",
                      controller or "", progress)


def reproduce(out="out/reproduce", gains=None, cutting_load=None, evaluations=None, seed=1,
              threads=0, quick=False, report=False, python="/usr/bin/python3", python_dir=None,
              uncertainty=None, compare_uncertainty=True, progress=None):
    """`hydrosteer reproduce`: the paper's Section 4 end to end; writes out/metrics.json,
    gains_tuned.json, traces/ and inputs/, and with report=True the figures and out/report.md
    (python/make_report.py, found next to this package unless python_dir says where).
    The comparison over the uncertainty set U (compare_uncertainty) reads `uncertainty`, by
    default the shipped scenarios/campaigns/realistic_uncertainty.toml beside the scripts.
    Returns {"exit_code", "metrics", "report", "runs", "failed_runs"}."""
    scripts = _path(python_dir) or (_script_dir() if report else "")
    if uncertainty is None and compare_uncertainty:
        uncertainty = os.path.join(os.path.dirname(_path(python_dir) or _script_dir()),
                                   "scenarios", "campaigns", "realistic_uncertainty.toml")
    return _core.reproduce(os.fspath(out), _path(gains), _path(cutting_load), evaluations, seed,
                           threads, quick, report, python, scripts, _path(uncertainty),
                           compare_uncertainty, progress)


def export_scenarios(directory):
    """`hydrosteer reproduce --export-scenarios DIR`: the paper's scenarios as TOML files."""
    _core.export_scenarios(os.fspath(directory))


def campaign(config=None, out=None, runs=None, threads=0, batch=0, resume=False, progress=None):
    """`hydrosteer campaign`: runs (resume=True: continues) the campaign into out/campaign.sqlite.
    progress(stored, total, stored_now, elapsed_s) after each stored batch. Returns
    {"exit_code", "name", "runs", "stored_now", "stored_total", "interrupted", "database", ...}."""
    return _core.campaign(_path(config), _path(out), runs, threads, batch, resume, progress)


def campaign_replay(directory, run, out, trace="all"):
    """`hydrosteer campaign replay`: one stored run again, its trace and summary.json written as
    simulate writes them; {"identical": True} when its metrics equal the stored ones bit for
    bit."""
    return _core.campaign_replay(os.fspath(directory), run, os.fspath(out), trace)


def campaign_report(directory, out=None, thresholds=None, worst=10, svg=False,
                    python="/usr/bin/python3", python_dir=None):
    """`hydrosteer campaign report`: report.md and its figures (python/campaign_report.py).
    thresholds: {"after_transient_rmse_m": 0.001, ...}."""
    texts = [f"{metric}={value!r}" for metric, value in (thresholds or {}).items()]
    return _core.campaign_report(os.fspath(directory), _path(out), texts, worst, svg, python,
                                 _path(python_dir) or _script_dir())


def _free_texts(free):
    """{"plant.load.mass_kg": (60, 140), "plant.fluid.bulk_modulus_Pa": None} -> the `--free`
    texts ["plant.load.mass_kg=60:140", "plant.fluid.bulk_modulus_Pa"] (None: the key's default
    interval); a list of keys frees each with its default interval."""
    if free is None:
        return []
    if not isinstance(free, dict):
        return [str(key) for key in free]
    texts = []
    for key, bounds in free.items():
        if bounds is None:
            texts.append(str(key))
        else:
            lo, hi = bounds
            texts.append(f"{key}={float(lo)!r}:{float(hi)!r}")
    return texts


def _with_document(result):
    result["document"] = json.loads(result["document"]) if result["document"] else None
    return result


def identify(log, rig, out="out/identify", overrides=None, free=None, threads=2, figures=True,
             python="/usr/bin/python3", python_dir=None):
    """`hydrosteer identify`: estimates the rig file's [identify.free] parameters (plus `free`,
    as --free) from `log`; writes out/identified.toml, identification.json, fit.csv and (figures)
    fit.png/.svg. Returns {"exit_code", "document" (identification.json as a dict, None when
    nothing was written), "warnings", "files", "text" (what the CLI prints)}."""
    scripts = _path(python_dir) or (_script_dir() if figures else "")
    return _with_document(_core.identify(os.fspath(log), os.fspath(rig), os.fspath(out),
                                         _assignments(overrides), _free_texts(free), threads,
                                         figures, python, scripts))


def validate_model(model, log, out="out/validate", overrides=None, figures=True,
                   python="/usr/bin/python3", python_dir=None):
    """`hydrosteer identify validate`: replays `log`'s experiment on `model` (identify's
    identified.toml); writes out/validation.json, validation.csv and (figures)
    validation.png/.svg. Returns {"exit_code", "document" (validation.json as a dict: "signals"
    with fit_percent per signal), "warnings", "files", "text"}."""
    scripts = _path(python_dir) or (_script_dir() if figures else "")
    return _with_document(_core.validate_model(os.fspath(model), os.fspath(log), os.fspath(out),
                                               _assignments(overrides), figures, python,
                                               scripts))


def excite(rig, out="excitation.toml", duration_s=30.0, overrides=None, lines=24,
           min_frequency_Hz=0.0, max_frequency_Hz=0.0, seed=1, utilisation=0.8):
    """`hydrosteer excite`: an identification experiment for the rig, written as the scenario
    `out` (its reference beside it). Returns {"exit_code", "crest_factor", "peak_m", "rms_m",
    "peak_command_V", "files", "text", "warnings"}."""
    return _core.excite(os.fspath(rig), os.fspath(out), _assignments(overrides), duration_s,
                        lines, min_frequency_Hz, max_frequency_Hz, seed, utilisation)


def run_realtime(config=None, out="out/run", controller=None, backend="sim", duration_s=None,
                 overrides=None, faults=(), overrun_policy=None, connect=None, key=None,
                 hil_mode="free", rig=None, socket=None, mat73=False, panel=None,
                 panel_allow_remote=False, panel_wait_s=0.0, panel_token_file=None):
    """`hydrosteer run`: the scenario's controller (None: "nominal") in the fixed-rate
    real-time loop against a backend (sim, hil, comedi), supervised and logged; writes
    out/trace.csv, trace.mat, summary.json (as simulate), rt_stats.json, rt_trace.csv and
    rt_log.bin. duration_s None: the scenario's; 0: until stopped (SIGINT stops the loop cleanly
    while it runs). faults: `--fault` texts ("sensor_nan:channel=position,start_s=2"). Returns
    {"exit_code", "ticks_run", "overruns", "records_lost", "stop_reason", "files", "text", ...}.
    panel: "127.0.0.1:PORT" serves the live browser panel while it runs (`--panel`; its token
    goes to panel_token_file, default out/panel.token, mode 0600, while the run lasts);
    panel_wait_s: wait that long for a browser before the loop starts."""
    return _core.run_realtime(_path(config), _assignments(overrides), os.fspath(out),
                              controller or "", backend,
                              -1.0 if duration_s is None else float(duration_s), list(faults),
                              overrun_policy or "", connect or "", _path(key), hil_mode,
                              _path(rig), _path(socket), mat73, panel or "",
                              bool(panel_allow_remote), float(panel_wait_s),
                              _path(panel_token_file))
