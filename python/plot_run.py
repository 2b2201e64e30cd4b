#!/usr/bin/python3
"""Figures and tables of `hydrosteer simulate` / `hydrosteer run` output directories.

  plot_run.py plot DIR                 DIR/plot.png and DIR/plot.svg: position and reference,
                                       tracking error, command, chamber pressures over time
  plot_run.py compare --out FILE DIR...  a table of every run's summary.json metrics on stdout
                                       and an overlay of the runs' tracking errors in FILE

Called by `hydrosteer plot` and `hydrosteer compare` (docs/cli.md). Reads DIR/trace.mat
(MATLAB v5, the struct `trace`) when present, else DIR/trace.csv (lines starting with '#' are
comments), and DIR/summary.json for the title and the metrics. The metrics are the ones
summary.json carries, printed as they are: nothing is recomputed here.

Exit codes as the CLI's: 0 ok, 2 invalid input (no trace, unreadable files); nothing is
written then. Figures are written to a temporary name and renamed, so a failed call leaves no
partial file. Run with Debian's interpreter: /usr/bin/python3 (numpy, scipy, matplotlib).
"""
import argparse
import json
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.io  # noqa: E402
import scipy.io.matlab  # noqa: E402

EXIT_INVALID_INPUT = 2
# The metrics a reader looks for first (tracking), then every other one in summary.json order.
LEADING_METRICS = ["rms_tracking_error_m", "peak_abs_tracking_error_m"]
# Keys of a metrics window that repeat `metrics` under another name, or only say where the
# window is (summary.json: metrics_windows).
WINDOW_DUPLICATES = {"rmse_m", "peak_abs_error_m", "peak_abs_command_V", "rms_command_V",
                     "samples", "start_s", "end_s"}
TRACE_COLUMNS_NEEDED = ["time_s", "reference_position_m", "position_m"]
# Keys of summary.json's step_response that describe the step rather than the response.
STEP_DESCRIPTION = {"reference", "final_window_s", "settling_band", "step_start_s",
                    "initial_value_m"}


class InputError(Exception):
    """A problem with the user's data: reported on one line, exit code 2."""


def load_summary(run_dir):
    """DIR/summary.json as a dict, or None when the directory has none."""
    path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: not a readable summary.json ({error})") from error


def _load_mat(path):
    with open(path, "rb") as f:
        major, _ = scipy.io.matlab.matfile_version(f)
    if major == 2:
        raise InputError(f"{path} is MATLAB 7.3 (HDF5), which scipy cannot read: rerun without "
                         "--mat73, or write trace.csv too")
    mat = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)
    if "trace" not in mat:
        raise InputError(f"{path} has no struct 'trace'")
    trace = mat["trace"]
    return {name: np.atleast_1d(np.asarray(getattr(trace, name), dtype=float))
            for name in trace._fieldnames}


def _load_csv(path):
    """trace.csv: '#' lines are comments, then one header row, then numbers."""
    with open(path) as f:
        lines = [line for line in f if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path} has no header row")
    names = [n.strip() for n in lines[0].split(",")]
    if len(lines) == 1:
        return {n: np.zeros(0) for n in names}
    try:
        data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    except ValueError as error:
        raise InputError(f"{path}: {error}") from error
    if data.shape[1] != len(names):
        raise InputError(f"{path}: {data.shape[1]} values per row, {len(names)} column names")
    return {n: data[:, k] for k, n in enumerate(names)}


def trace_path(run_dir):
    """The trace file to read: trace.mat when present, else trace.csv, else None."""
    for name in ("trace.mat", "trace.csv"):
        path = os.path.join(run_dir, name)
        if os.path.isfile(path):
            return path
    return None


def _plain(value):
    """A value of a loaded MAT struct as plain Python (dicts, lists, str, float, bool)."""
    if hasattr(value, "_fieldnames"):
        return {name: _plain(getattr(value, name)) for name in value._fieldnames}
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()] if value.ndim else _plain(value.item())
    if isinstance(value, np.generic):
        return value.item()
    return value


def trace_settings(path):
    """The settings the trace file carries (the scenario it was run with): trace.mat's struct
    `settings`, trace.csv's resolved TOML comment; None when the file holds none."""
    try:
        if path.endswith(".mat"):
            mat = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False,
                                   variable_names=["settings"])
            return _plain(mat["settings"]) if "settings" in mat else None
        lines = []
        with open(path) as f:
            for line in f:
                if not line.startswith("#"):
                    break
                lines.append(line[2:] if line.startswith("# ") else line[1:])
        marker = "scenario, as resolved (TOML):\n"
        if marker not in lines:
            return None
        return tomllib.loads("".join(lines[lines.index(marker) + 1:]))
    except (OSError, ValueError, TypeError, NotImplementedError) as error:
        raise InputError(f"{path}: cannot read the settings it was written with ({error})") \
            from error


def first_difference(trace, summary, where=""):
    """The first key (dotted) whose value differs between the trace's settings and
    summary.json's, with both values; None when every key both hold agrees. A key only one of
    them holds is not compared (summary.json also writes the optional tables a file omits)."""
    # MAT has no null and no empty string: JSON's null (a NaN, an absent optional), "" and []
    # all read back as an empty array.
    def empty(v):
        return v is None or (isinstance(v, (list, str, dict)) and len(v) == 0) or \
            (isinstance(v, float) and math.isnan(v))
    if empty(trace) or empty(summary):
        return None if empty(trace) and empty(summary) else (where, trace, summary)
    if isinstance(trace, dict) and isinstance(summary, dict):
        for key in trace:
            if key in summary:
                found = first_difference(trace[key], summary[key], f"{where}.{key}" if where
                                         else key)
                if found:
                    return found
        return None
    if isinstance(trace, list) and isinstance(summary, list):
        if len(trace) != len(summary):
            return where, trace, summary
        for k, (a, b) in enumerate(zip(trace, summary)):
            found = first_difference(a, b, f"{where}[{k}]")
            if found:
                return found
        return None
    if isinstance(summary, list) and len(summary) == 1:  # a MAT 1-vector reads as a scalar
        return first_difference(trace, summary[0], where)
    if isinstance(trace, (int, float)) and isinstance(summary, (int, float)):
        same = (math.isnan(trace) and math.isnan(summary)) or trace == summary or \
            math.isclose(trace, summary, rel_tol=1e-12, abs_tol=0.0)
        return None if same else (where, trace, summary)
    return None if trace == summary else (where, trace, summary)


def check_trace_belongs(run_dir, path, trace, summary):
    """Refuses a trace that another run wrote (a run into DIR with fewer trace files left it
    before hydrosteer removed such files): its settings or its row count differ from
    summary.json's."""
    if summary is None:
        return
    rows = summary.get("run", {}).get("rows")
    found = None
    settings = trace_settings(path)
    if settings is not None and isinstance(summary.get("settings"), dict):
        found = first_difference(settings, summary["settings"])
    if found is None and isinstance(rows, int) and rows != trace["time_s"].size:
        found = ("run.rows", trace["time_s"].size, rows)
    if found:
        key, ours, theirs = found
        raise InputError(f"{path} was written by another run than {run_dir}/summary.json: "
                         f"{key} is {ours!r} in the trace and {theirs!r} in summary.json; run "
                         "simulate into the directory again (its trace files then match)")


def load_trace(run_dir, summary=None):
    """The run's trace as {column name: array}; InputError when DIR has none, or when the
    trace belongs to another run than `summary` (check_trace_belongs)."""
    path = trace_path(run_dir)
    if path is None:
        raise InputError(f"{run_dir} has no trace.mat or trace.csv (was it run with "
                         "--trace none?)")
    try:
        trace = _load_mat(path) if path.endswith(".mat") else _load_csv(path)
    except InputError:
        csv = os.path.join(run_dir, "trace.csv")
        if path.endswith(".mat") and os.path.isfile(csv):
            path = csv
            trace = _load_csv(csv)
        else:
            raise
    except (OSError, ValueError, TypeError) as error:
        raise InputError(f"{path}: cannot read the trace ({error})") from error
    missing = [c for c in TRACE_COLUMNS_NEEDED if c not in trace]
    if missing:
        raise InputError(f"{path} lacks the column(s) {', '.join(missing)}")
    if trace["time_s"].size == 0:
        raise InputError(f"{path} has no samples")
    check_trace_belongs(run_dir, path, trace, summary)
    return trace


def run_label(run_dir, summary):
    """'scenario, controller' from summary.json (the directory's name without one)."""
    if summary is None:
        return os.path.basename(os.path.normpath(run_dir)), "?"
    scenario = summary.get("scenario", {}).get("name", "?")
    controller = summary.get("run", {}).get("controller", "?")
    return scenario, controller


def save_atomically(fig, paths):
    """Writes every path (format from its extension) to a temporary name, then renames all."""
    partial = []
    try:
        for path in paths:
            ext = os.path.splitext(path)[1].lstrip(".").lower()
            tmp = f"{path}.partial"
            partial.append(tmp)
            fig.savefig(tmp, format=ext)
        for tmp, path in zip(partial, paths):
            os.replace(tmp, path)
    finally:
        for tmp in partial:
            if os.path.exists(tmp):
                os.remove(tmp)
        plt.close(fig)


def style():
    plt.rcParams.update({
        "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 9, "legend.fontsize": 7,
        "xtick.labelsize": 7, "ytick.labelsize": 7, "axes.grid": True, "grid.linewidth": 0.4,
        "grid.alpha": 0.5, "lines.linewidth": 0.9, "figure.dpi": 150, "savefig.dpi": 150,
        "savefig.bbox": "tight", "legend.frameon": False,
        "svg.fonttype": "none",  # text stays text in the SVG: searchable, smaller
    })


def plot(run_dir):
    summary = load_summary(run_dir)
    trace = load_trace(run_dir, summary)
    scenario, controller = run_label(run_dir, summary)
    t = trace["time_s"]
    fig, axes = plt.subplots(4, 1, figsize=(7.0, 7.0), sharex=True,
                             gridspec_kw={"height_ratios": [1.2, 1, 1, 1]})
    # Legends sit to the right of the axes (bbox_to_anchor beyond x = 1): they never cover data.
    outside = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}
    ax = axes[0]
    ax.plot(t, 1e3 * trace["reference_position_m"], "k-", lw=1.2, label="reference $r$")
    ax.plot(t, 1e3 * trace["position_m"], "-", color="#d62728", label="position $x_p$")
    ax.set_ylabel("position (mm)")
    ax.legend(**outside)
    ax = axes[1]
    ax.plot(t, 1e3 * (trace["position_m"] - trace["reference_position_m"]), "-",
            color="#d62728", label="$e = x_p - r$")
    ax.set_ylabel("tracking error (mm)")
    ax.legend(**outside)
    ax = axes[2]
    if "command_V" in trace:
        ax.plot(t, trace["command_V"], "-", color="#1f77b4", label="command $u$")
    if "applied_voltage_V" in trace:
        ax.plot(t, trace["applied_voltage_V"], ":", color="k", lw=0.8,
                label="applied (D/A, limits)")
    if "saturated" in trace and np.any(trace["saturated"] > 0):
        fraction = float(np.mean(trace["saturated"] > 0))
        ax.fill_between(t, 0, 1, where=trace["saturated"] > 0, color="#ff7f0e", alpha=0.25,
                        lw=0, transform=ax.get_xaxis_transform(),
                        label=f"saturated ({100 * fraction:.1f} % of samples)")
    ax.set_ylabel("command (V)")
    ax.legend(**outside)
    ax = axes[3]
    for key, style_, label in [("pressure1_Pa", "-", "$p_1$ (chamber 1)"),
                               ("pressure2_Pa", "--", "$p_2$ (chamber 2)")]:
        if key in trace:
            ax.plot(t, 1e-6 * trace[key], style_, label=label)
    ax.set_ylabel("pressure (MPa)")
    ax.set_xlabel("time (s)")
    ax.legend(**outside)
    status = ""
    if summary is not None and not summary.get("run", {}).get("ok", True):
        status = f" - {summary['run'].get('status', 'failed')}: {summary['run'].get('message', '')}"
    axes[0].set_title(f"{scenario}, controller {controller}{status}")
    fig.align_ylabels(axes)
    paths = [os.path.join(run_dir, "plot.png"), os.path.join(run_dir, "plot.svg")]
    save_atomically(fig, paths)
    for p in paths:
        print(p)


def run_metrics(summary):
    """A run's whole-run metrics: summary.json's `metrics`, then the whole-run window's other
    numbers (NRMSE, IAE, saturated fraction, command-increment RMS, ...) from
    `metrics_windows.whole_run`; the window's duplicates of `metrics` under other names
    (rmse_m, peak_abs_error_m, samples, start_s, end_s) are left out; then, for a step
    reference, `step_response`'s metrics prefixed step_ (step_rise_time_s, ...)."""
    metrics = dict((summary or {}).get("metrics", {}))
    window = ((summary or {}).get("metrics_windows") or {}).get("whole_run") or {}
    for key, value in window.items():
        if key not in metrics and key not in WINDOW_DUPLICATES:
            metrics[key] = value
    # A step reference's response metrics (rise time, overshoot, settling, steady-state error).
    step = (summary or {}).get("step_response") or {}
    for key, value in step.items():
        if key not in STEP_DESCRIPTION:
            metrics[f"step_{key}" if not key.startswith("step_") else key] = value
    return metrics


def metric_names(summaries):
    """Every metric key of the runs: the tracking ones first, then in order of appearance."""
    names = []
    for s in summaries:
        for key in run_metrics(s):
            if key not in names:
                names.append(key)
    return [k for k in LEADING_METRICS if k in names] + [k for k in names
                                                         if k not in LEADING_METRICS]


def format_value(value):
    if isinstance(value, bool) or value is None:
        return "n/a" if value is None else str(value).lower()
    if isinstance(value, (int, float)):
        return f"{value:.4g}" if math.isfinite(value) else str(value)
    return str(value)


def table(run_dirs, summaries):
    """Rows of text cells: run, scenario, controller, status, then every metric."""
    names = metric_names(summaries)
    header = ["run", "scenario", "controller", "status"] + names
    rows = [header]
    for run_dir, s in zip(run_dirs, summaries):
        scenario, controller = run_label(run_dir, s)
        metrics = run_metrics(s)
        rows.append([run_dir, scenario, controller, s.get("run", {}).get("status", "?")]
                    + [format_value(metrics[k]) if k in metrics else "-" for k in names])
    return rows


def print_table(rows):
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    for i, row in enumerate(rows):
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
        if i == 0:
            print("  ".join("-" * w for w in widths))


def compare(run_dirs, out):
    out_dir = os.path.dirname(out) or "."
    if not os.path.isdir(out_dir):
        raise InputError(f"--out {out}: the directory {out_dir} does not exist")
    ext = os.path.splitext(out)[1].lstrip(".").lower()
    if ext not in ("png", "svg", "pdf"):
        raise InputError(f"--out {out}: unknown figure format '{ext}' (use .png, .svg or .pdf)")
    summaries = []
    for d in run_dirs:
        s = load_summary(d)
        if s is None:
            raise InputError(f"{d} has no summary.json (not a simulate/run output directory)")
        summaries.append(s)
    traces = {}
    for d, s in zip(run_dirs, summaries):
        if trace_path(d) is not None:
            traces[d] = load_trace(d, s)
    fig, ax = plt.subplots(figsize=(7.0, 3.2))
    for d, s in zip(run_dirs, summaries):
        if d not in traces:
            continue
        tr = traces[d]
        scenario, controller = run_label(d, s)
        ax.plot(tr["time_s"], 1e3 * (tr["position_m"] - tr["reference_position_m"]),
                label=f"{d}: {scenario}, {controller}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tracking error $x_p - r$ (mm)")
    ax.set_title("Tracking errors")
    # Below the axes, one entry per line: long directory names never cover the curves.
    if traces:
        ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.18), ncol=1, borderaxespad=0.0)
    print_table(table(run_dirs, summaries))
    for d, s in zip(run_dirs, summaries):
        for w in s.get("warnings", []) or []:
            print(f"warning: {d}: {w}")
    without = [d for d in run_dirs if d not in traces]
    if without:
        print("not in the figure (no trace): " + ", ".join(without))
    if not traces:
        plt.close(fig)
        raise InputError("none of the directories has a trace.mat or trace.csv: no figure")
    save_atomically(fig, [out])
    print(f"wrote {out}")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plot")
    p.add_argument("dir")
    c = sub.add_parser("compare")
    c.add_argument("--out", default="compare.png")
    c.add_argument("dirs", nargs="+")
    args = parser.parse_args(argv)
    style()
    prog = f"hydrosteer {args.command}"
    try:
        if args.command == "plot":
            plot(args.dir)
        else:
            compare(args.dirs, args.out)
    except InputError as error:
        print(f"{prog}: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
