#!/usr/bin/python3
"""The report of a campaign database: `hydrosteer campaign report DIR` (docs/campaigns.md).

  campaign_report.py DIR [--out FILE.md] [--threshold METRIC=VALUE ...] [--worst N]

Reads DIR/campaign.sqlite read-only (a campaign still running is read as far as it has
committed: SQLite's WAL gives a reader the last committed state) and writes FILE.md (default
DIR/report.md) and, next to it, the figures <stem>_ecdf, <stem>_failures, <stem>_sensitivity
(.png and .svg):
  - the empirical CDF of every metric per controller (completed runs with a finite value);
  - the failure rate per controller with its Wilson score 95 % interval; a failure is a run
    whose status is not 'completed', or whose value of a --threshold metric exceeds the
    threshold (or is not finite);
  - Spearman's rank correlation of each metric with each sampled parameter, per controller,
    tornado charts of the leading metrics sorted by |rho|;
  - the worst N runs (failures first, then by after-transient RMSE) with their parameters and
    the command that replays each.
Every number in the markdown is a stored value or a statistic computed from the stored values.

Exit codes as the CLI's: 0 ok, 2 invalid input (no or corrupt database, no runs, a bad
threshold): nothing is written then. Each file is written under a temporary name and all are
renamed at the end (the markdown last), so a failed report leaves no partial file and an
earlier report stays whole. Run with Debian's interpreter: /usr/bin/python3.
"""
import argparse
import json
import math
import os
import shlex
import statistics
import sqlite3
import sys
import urllib.parse

import numpy as np

# matplotlib (the slowest import) is loaded once the database has been read (load_matplotlib),
# so a refused database is reported at once.
plt = None
matplotlib = None

EXIT_INVALID_INPUT = 2
STATUSES = ["completed", "diverged", "faulted", "rejected", "oscillating"]
CAMPAIGN_COLUMNS = ["name", "resolved_config", "version", "git_commit", "run_count",
                    "parameter_keys", "metric_names", "controllers", "created_utc",
                    "schema_version"]
# The metrics the tables and the tornado charts lead with (the ECDF grid has every metric).
LEADING_METRICS = ["after_transient_rmse_m", "after_transient_peak_abs_error_m",
                   "after_transient_command_increment_rms_V"]
RANK_METRIC = "after_transient_rmse_m"  # orders the worst runs
CONFIDENCE = 0.95
Z = statistics.NormalDist().inv_cdf(0.5 + CONFIDENCE / 2)  # 1.959963984540054
# An ECDF drawn with more points than this shows the same curve: draw the order statistics at
# this many evenly spaced ranks (the first and last included).
ECDF_POINTS = 1500


class InputError(Exception):
    """A problem with the user's data: reported on one line, exit code 2."""


def fmt(value):
    """A number as the report prints it: 4 significant digits, '-' for missing."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.4g}"


def quote_identifier(name):
    return '"' + name.replace('"', '""') + '"'


# ---------------------------------------------------------------------------------- reading --

class Campaign:
    """The campaign row and the stored runs, as numpy columns (NULL -> nan)."""

    def __init__(self, meta, runs, columns):
        self.meta = meta
        self.parameter_keys = meta["parameter_keys"]
        self.metric_names = meta["metric_names"]
        self.controllers = meta["controllers"]
        self.run_index = np.array([r[columns["run_index"]] for r in runs], dtype=np.int64)
        self.sample_index = np.array([r[columns["sample_index"]] for r in runs],
                                     dtype=np.int64)
        self.controller = np.array([r[columns["controller"]] for r in runs], dtype=object)
        self.status = np.array([r[columns["status"]] for r in runs], dtype=object)
        self.message = [r[columns["message"]] or "" for r in runs]
        self.seed = [r[columns["seed"]] for r in runs]

        def real(name):
            k = columns[name]
            return np.array([np.nan if r[k] is None else float(r[k]) for r in runs])

        self.parameters = {key: real(key) for key in self.parameter_keys}
        self.metrics = {name: real(name) for name in self.metric_names}


def _json_list(meta, key, path):
    try:
        value = json.loads(meta[key])
    except (TypeError, ValueError) as error:
        raise InputError(f"{path}: campaign.{key} is not JSON ({error})") from error
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(f"{path}: campaign.{key} is not a JSON array of strings")
    return value


def load_campaign(path):
    """Reads the database at `path` read-only; InputError when it is absent, corrupt, not a
    campaign's, or has no runs."""
    if not os.path.isfile(path):
        raise InputError(f"{path} does not exist (is this a campaign's output directory?)")
    uri = "file:" + urllib.parse.quote(os.path.abspath(path)) + "?mode=ro"
    try:
        db = sqlite3.connect(uri, uri=True)
    except sqlite3.Error as error:
        raise InputError(f"{path}: cannot open the database ({error})") from error
    try:
        # One read transaction: the campaign row and the runs come from the same committed
        # state even while a campaign is still storing runs.
        db.execute("BEGIN")
        tables = {row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE "
                                               "type = 'table'")}
        for table in ("campaign", "runs"):
            if table not in tables:
                raise InputError(f"{path} has no table '{table}' (not a campaign database)")
        cursor = db.execute("SELECT * FROM campaign")
        names = [d[0] for d in cursor.description]
        rows = cursor.fetchall()
        missing = [c for c in CAMPAIGN_COLUMNS if c not in names]
        if missing:
            raise InputError(f"{path}: table campaign lacks the column(s) {', '.join(missing)}")
        if len(rows) != 1:
            raise InputError(f"{path}: table campaign has {len(rows)} rows, expected one")
        meta = dict(zip(names, rows[0]))
        for key in ("parameter_keys", "metric_names", "controllers"):
            meta[key] = _json_list(meta, key, path)

        cursor = db.execute("SELECT * FROM runs ORDER BY run_index")
        columns = {d[0]: k for k, d in enumerate(cursor.description)}
        needed = (["run_index", "sample_index", "controller", "seed", "status", "message",
                   "wall_time_s"] + meta["parameter_keys"] + meta["metric_names"])
        missing = [c for c in needed if c not in columns]
        if missing:
            raise InputError(f"{path}: table runs lacks the column(s) {', '.join(missing)}")
        runs = cursor.fetchall()
        db.rollback()
    except sqlite3.Error as error:
        raise InputError(f"{path}: cannot read the campaign ({error})") from error
    finally:
        db.close()
    if not runs:
        raise InputError(f"{path}: no runs stored yet (campaign '{meta['name']}', "
                         f"{meta['run_count']} planned); nothing to report")
    campaign = Campaign(meta, runs, columns)
    unknown = sorted(set(campaign.status) - set(STATUSES))
    if unknown:
        raise InputError(f"{path}: unknown run status {unknown[0]!r} (valid: "
                         f"{', '.join(STATUSES)})")
    unknown = sorted(set(campaign.controller) - set(campaign.controllers), key=str)
    if unknown:
        raise InputError(f"{path}: run controller {unknown[0]!r} is not one of campaign."
                         f"controllers {campaign.controllers}")
    return campaign


def parse_thresholds(texts, metric_names):
    thresholds = {}
    for text in texts:
        name, sep, value = text.partition("=")
        name = name.strip()
        if not sep:
            raise InputError(f"--threshold {text!r}: expected METRIC=VALUE, e.g. "
                             "after_transient_rmse_m=0.001")
        if name not in metric_names:
            raise InputError(f"--threshold {text!r}: unknown metric {name!r} (valid: "
                             f"{', '.join(metric_names)})")
        try:
            limit = float(value)
        except ValueError:
            limit = math.nan
        if not math.isfinite(limit):
            raise InputError(f"--threshold {text!r}: {value!r} is not a finite number")
        thresholds[name] = limit
    return thresholds


# ------------------------------------------------------------------------------- statistics --

def wilson_interval(failures, n, z=Z):
    """Wilson's score interval of a binomial proportion: (low, high); (nan, nan) for n = 0."""
    if n == 0:
        return math.nan, math.nan
    p = failures / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # The bounds are exactly 0 for no failures and 1 for all: no rounding past them.
    low = 0.0 if failures == 0 else max(0.0, centre - half)
    high = 1.0 if failures == n else min(1.0, centre + half)
    return low, high


def failure_flags(campaign, thresholds):
    """Per run: (not completed, completed but over a threshold or not finite there)."""
    not_completed = campaign.status != "completed"
    over = np.zeros(len(campaign.status), dtype=bool)
    for name, limit in thresholds.items():
        values = campaign.metrics[name]
        with np.errstate(invalid="ignore"):
            over |= ~(values <= limit)
    return not_completed, over & ~not_completed


def average_ranks(values):
    """Ranks 1..n, tied values sharing the mean of their ranks (as scipy.stats.rankdata)."""
    order = np.argsort(values, kind="mergesort")
    ordered = values[order]
    # Runs of equal values: [start, end) in sorted order; each gets (start + 1 + end) / 2.
    starts = np.flatnonzero(np.r_[True, ordered[1:] != ordered[:-1]])
    ends = np.r_[starts[1:], len(values)]
    ranks = np.empty(len(values))
    ranks[order] = np.repeat((starts + 1 + ends) / 2.0, ends - starts)
    return ranks


def spearman(x, y):
    """Spearman's rho: Pearson's correlation of the average ranks (ties handled); nan when
    either is constant or there are fewer than 3 pairs."""
    if len(x) < 3 or np.all(x == x[0]) or np.all(y == y[0]):
        return math.nan
    rx = average_ranks(x) - (len(x) + 1) / 2.0
    ry = average_ranks(y) - (len(y) + 1) / 2.0
    return float(np.dot(rx, ry) / math.sqrt(np.dot(rx, rx) * np.dot(ry, ry)))


def sensitivity(campaign, controller):
    """{metric: {parameter: (rho, n)}} over the controller's completed runs with a finite
    value of the metric."""
    rows = (campaign.controller == controller) & (campaign.status == "completed")
    result = {}
    for name in campaign.metric_names:
        values = campaign.metrics[name]
        use = rows & np.isfinite(values)
        result[name] = {key: (spearman(campaign.parameters[key][use], values[use]),
                              int(use.sum()))
                        for key in campaign.parameter_keys}
    return result


def leading_metrics(campaign):
    """The LEADING_METRICS the campaign stores, else its first three metrics."""
    return [m for m in LEADING_METRICS if m in campaign.metric_names] or \
        campaign.metric_names[:3]


def ranked(entries):
    """The parameters by |rho| descending, undefined ones last (the tornado's order)."""
    return sorted(entries, key=lambda k: -abs(entries[k][0])
                  if math.isfinite(entries[k][0]) else 1.0)


def noise_level(n):
    """|rho| below this is indistinguishable from 0 at 95 % (rho ~ N(0, 1/(n-1)) when the two
    are independent)."""
    return Z / math.sqrt(n - 1) if n > 1 else math.nan


# --------------------------------------------------------------------------------- figures --

class Outputs:
    """Files written under temporary names, renamed together by commit()."""

    def __init__(self, formats):
        self.formats = formats  # figure formats: "png", and "svg" with --svg
        self.pending = []  # (temporary, final)

    def temporary(self, path):
        tmp = f"{path}.partial"
        self.pending.append((tmp, path))
        return tmp

    def save_figure(self, fig, stem):
        try:
            for ext in self.formats:
                fig.savefig(self.temporary(f"{stem}.{ext}"), format=ext)
        finally:
            plt.close(fig)

    def commit(self):
        for tmp, path in self.pending:
            os.replace(tmp, path)
        self.pending = []

    def discard(self):
        for tmp, _ in self.pending:
            if os.path.exists(tmp):
                os.remove(tmp)


def load_matplotlib():
    global plt, matplotlib
    import matplotlib as mpl
    mpl.use("Agg")
    import matplotlib.pyplot
    import matplotlib.ticker
    matplotlib, plt = mpl, matplotlib.pyplot


def style():
    plt.rcParams.update({"font.size": 8, "axes.grid": True, "grid.alpha": 0.3,
                         "svg.fonttype": "none", "figure.dpi": 100})


def controller_colours(controllers):
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {c: cycle[k % len(cycle)] for k, c in enumerate(controllers)}


def ecdf_points(values):
    """The ECDF's steps: sorted values and their cumulative shares, thinned to ECDF_POINTS
    evenly spaced ranks for large samples (the curve is the same at the figure's size)."""
    x = np.sort(values)
    n = len(x)
    ranks = np.arange(n) if n <= ECDF_POINTS else np.unique(
        np.linspace(0, n - 1, ECDF_POINTS).round().astype(int))
    return x[ranks], (ranks + 1) / n


def draw_ecdf(campaign, outputs, stem, colours):
    names = campaign.metric_names
    cols = 4 if len(names) > 6 else max(1, min(3, len(names)))
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.0 * rows + 1.1), squeeze=False,
                             sharey=True)
    completed = campaign.status == "completed"
    for ax, name in zip(axes.flat, names):
        values = campaign.metrics[name]
        drawn = False
        for c in campaign.controllers:
            v = values[completed & (campaign.controller == c) & np.isfinite(values)]
            if v.size == 0:
                continue
            x, p = ecdf_points(v)
            ax.step(x, p, where="post", color=colours[c], label=c, lw=1.1)
            drawn = True
        finite = values[completed & np.isfinite(values)]
        ax.set_title(name, fontsize=8)
        if finite.size and finite.min() > 0 and finite.max() / finite.min() > 100:
            # Ticks at decades (labelled 10^k) and unlabelled minor ticks between: a linear
            # locator on a log axis puts its ticks where the log formatter writes no label.
            ax.set_xscale("log")
            ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10, numticks=5))
            ax.xaxis.set_major_formatter(matplotlib.ticker.LogFormatterSciNotation(base=10))
        else:
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
        if not drawn:
            ax.text(0.5, 0.5, "no finite values", ha="center", va="center",
                    transform=ax.transAxes)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    axes[0, 0].set_ylim(0, 1.02)
    axes[0, 0].set_yticks([0, 0.25, 0.5, 0.75, 1])
    for ax in axes[:, 0]:
        ax.set_ylabel("share of runs")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if not handles:
        for ax in axes.flat:
            handles, labels = ax.get_legend_handles_labels()
            if handles:
                break
    height = fig.get_figheight()
    fig.suptitle(f"{campaign.meta['name']}: ECDF of each metric per controller (completed "
                 "runs)", y=1 - 0.08 / height, va="top", fontsize=9)
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1 - 0.3 / height),
               ncol=max(1, len(labels)), frameon=False)
    # A fixed layout: tight_layout costs more than the drawing for this many axes.
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.35 / height, top=1 - 0.75 / height,
                        wspace=0.25, hspace=0.55)
    outputs.save_figure(fig, stem)


def draw_failures(rates, thresholds, outputs, stem, colours, name):
    fig, ax = plt.subplots(figsize=(6.4, 0.5 + 0.45 * len(rates) + 0.6))
    for k, r in enumerate(rates):
        if r["n"] == 0:
            continue
        low, high = r["wilson"]
        ax.errorbar(r["rate"], k, xerr=[[max(0.0, r["rate"] - low)], [max(0.0, high - r["rate"])]], fmt="o",
                    color=colours[r["controller"]], capsize=4)
        ax.annotate(f"{r['failures']}/{r['n']}", (high, k), xytext=(6, 0),
                    textcoords="offset points", va="center")
    ax.set_yticks(range(len(rates)), [r["controller"] for r in rates])
    ax.set_ylim(-0.6, len(rates) - 0.4)
    ax.invert_yaxis()
    highest = max([r["wilson"][1] for r in rates if r["n"]] + [0.0])
    ax.set_xlim(0, min(1.0, max(highest * 1.3, 1e-3)))
    ax.set_xlabel(f"failure rate, Wilson {CONFIDENCE:.0%} interval")
    rule = "status not completed" + "".join(f", {m} > {fmt(v)}" for m, v in thresholds.items())
    ax.set_title(f"{name}: failures ({rule})", fontsize=8)
    fig.tight_layout()
    outputs.save_figure(fig, stem)


def draw_sensitivity(campaign, sens, outputs, stem, colours):
    """A tornado chart per controller (rows) and leading metric (columns): each parameter's
    rho as a bar, sorted by |rho| from the top, every panel with its own labels."""
    metrics = leading_metrics(campaign)
    controllers = campaign.controllers
    keys = campaign.parameter_keys
    label_in = 0.075 * max((len(k) for k in keys), default=1) + 0.15  # 8 pt characters
    panel_in, row_in, title_in = 2.6, 0.26 * len(keys) + 0.45, 0.6
    width = len(metrics) * (label_in + panel_in) + 0.2
    height = 0.75 + (row_in + title_in) * len(controllers)
    fig, axes = plt.subplots(len(controllers), len(metrics), figsize=(width, height),
                             squeeze=False)
    for i, c in enumerate(controllers):
        for j, m in enumerate(metrics):
            ax = axes[i, j]
            entries = sens[c][m]
            ordered = ranked(entries)
            rho = [entries[k][0] for k in ordered]
            y = np.arange(len(ordered))
            ax.barh(y, [r if math.isfinite(r) else 0.0 for r in rho], color=colours[c],
                    height=0.7)
            for yk, r in zip(y, rho):
                if not math.isfinite(r):
                    ax.text(0.02, yk, "undefined", va="center", fontsize=7)
            n = max((e[1] for e in entries.values()), default=0)
            level = noise_level(n)
            if math.isfinite(level):
                for s in (-level, level):
                    ax.axvline(s, color="0.4", ls=":", lw=0.8)
            ax.axvline(0, color="k", lw=0.6)
            ax.set_xlim(-1, 1)
            ax.set_xticks([-1, -0.5, 0, 0.5, 1])
            ax.set_yticks(y, ordered)
            ax.set_ylim(len(ordered) - 0.5, -0.5)
            ax.set_title(f"{c} (n = {n})\n{m}", fontsize=7)
            if i == len(controllers) - 1:
                ax.set_xlabel("Spearman rho")
    fig.suptitle(f"{campaign.meta['name']}: sensitivity, sorted by |rho| (dotted: 95 % "
                 "noise level)", fontsize=9, y=1 - 0.05 / height, va="top")
    # A fixed layout (tight_layout costs more than the drawing): room for the labels left of
    # every panel, and for the titles above each row.
    fig.subplots_adjust(left=label_in / width, right=1 - 0.2 / width, bottom=0.45 / height,
                        top=1 - (title_in + 0.2) / height, wspace=label_in / panel_in,
                        hspace=title_in / row_in)
    outputs.save_figure(fig, stem)


# -------------------------------------------------------------------------------- markdown --

def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return lines


def failure_rates(campaign, not_completed, over):
    rates = []
    for c in campaign.controllers:
        mine = campaign.controller == c
        n = int(mine.sum())
        counts = {s: int((mine & (campaign.status == s)).sum()) for s in STATUSES}
        k_over = int((mine & over).sum())
        failures = int((mine & (not_completed | over)).sum())
        rates.append({"controller": c, "n": n, "counts": counts, "over": k_over,
                      "failures": failures, "rate": failures / n if n else math.nan,
                      "wilson": wilson_interval(failures, n)})
    return rates


def worst_runs(campaign, not_completed, over, count):
    rmse = campaign.metrics.get(RANK_METRIC)
    order = []
    for k in range(len(campaign.run_index)):
        group = 0 if not_completed[k] else 1 if over[k] else 2
        value = rmse[k] if rmse is not None else math.nan
        order.append((group, -value if math.isfinite(value) else -math.inf,
                      int(campaign.run_index[k]), k))
    order.sort()
    return [k for *_, k in order[:count]]


def replay_command(campaign_dir, run_index):
    """The command that reruns one stored run (quoted for a POSIX shell)."""
    out = os.path.join(campaign_dir, f"replay_{run_index}")
    return (f"hydrosteer campaign replay {shlex.quote(campaign_dir)} --run {run_index} --out "
            f"{shlex.quote(out)}")


def write_markdown(campaign, args, thresholds, figures, rates, sens, worst, flags):
    meta = campaign.meta
    stored = len(campaign.run_index)
    counts = {s: int((campaign.status == s).sum()) for s in STATUSES}
    lines = [f"# Campaign report: {meta['name']}", ""]
    lines.append(f"Campaign `{meta['name']}`, hydrosteer {meta['version']} (commit "
                 f"`{meta['git_commit']}`), created {meta['created_utc']}, database schema "
                 f"{meta['schema_version']}.")
    status_text = ", ".join(f"{counts[s]} {s}" for s in STATUSES)
    lines.append(f"Runs stored: {stored} of {meta['run_count']} ({status_text}); controllers: "
                 f"{', '.join(campaign.controllers)}; sampled parameters: "
                 f"{', '.join(campaign.parameter_keys) or 'none'}.")
    if stored < meta["run_count"]:
        lines.append(f"The campaign is incomplete: {meta['run_count'] - stored} runs are not "
                     "stored (still running, interrupted, or to be resumed).")
    lines.append("")
    for caption, file in figures:
        lines.append(f"![{caption}]({file})")
        lines.append("")

    lines += ["## Runs per controller and status", ""]
    lines += table(["controller", "stored"] + STATUSES,
                   [[r["controller"], r["n"]] + [r["counts"][s] for s in STATUSES]
                    for r in rates])
    lines.append("")

    lines += ["## Failure rates", ""]
    rule = ["a status other than `completed`"]
    rule += [f"`{m}` > {fmt(v)} (or not finite)" for m, v in thresholds.items()]
    lines.append(f"A failure is a run with {' or '.join(rule)}. The interval is Wilson's score "
                 f"interval at {CONFIDENCE:.0%} (z = {Z:.4f}).")
    lines.append("")
    lines += table(["controller", "runs", "not completed", "over threshold", "failures",
                    "failure rate", "Wilson low", "Wilson high"],
                   [[r["controller"], r["n"], r["n"] - r["counts"]["completed"], r["over"],
                     r["failures"], fmt(r["rate"]), fmt(r["wilson"][0]), fmt(r["wilson"][1])]
                    for r in rates])
    lines.append("")

    lines += ["## Distributions of the leading metrics (completed runs)", ""]
    rows = []
    completed = campaign.status == "completed"
    for m in leading_metrics(campaign):
        for c in campaign.controllers:
            v = campaign.metrics[m][completed & (campaign.controller == c)]
            finite = v[np.isfinite(v)]
            if finite.size:
                q = np.quantile(finite, [0.5, 0.95])
                rows.append([m, c, finite.size, v.size - finite.size, fmt(finite.min()),
                             fmt(q[0]), fmt(q[1]), fmt(finite.max())])
            else:
                rows.append([m, c, 0, v.size, "-", "-", "-", "-"])
    lines += table(["metric", "controller", "n", "not finite", "min", "median", "p95", "max"],
                   rows)
    lines.append("")

    lines += ["## Sensitivity: Spearman rank correlation", ""]
    if not campaign.parameter_keys:
        lines += ["The campaign samples no parameters.", ""]
    for c in campaign.controllers:
        ns = [next(iter(sens[c][m].values()))[1] if campaign.parameter_keys else 0
              for m in campaign.metric_names]
        if not campaign.parameter_keys:
            break
        n = max(ns) if ns else 0
        lines.append(f"### {c}")
        lines.append("")
        lines.append(f"Over {n} completed runs (fewer where a metric is not finite); |rho| < "
                     f"{fmt(noise_level(n))} is indistinguishable from 0 at 95 %; '-' where "
                     "a parameter or the metric is constant.")
        lines.append("")
        for m in leading_metrics(campaign):
            order = ranked(sens[c][m])
            lines.append(f"- `{m}`, by |rho| (the tornado's order): " + ", ".join(
                f"`{k}` {fmt(sens[c][m][k][0])}" for k in order))
        lines.append("")
        lines += table(["metric", "n"] + [f"`{k}`" for k in campaign.parameter_keys],
                       [[m, sens[c][m][campaign.parameter_keys[0]][1]] +
                        [fmt(sens[c][m][k][0]) for k in campaign.parameter_keys]
                        for m in campaign.metric_names])
        lines.append("")

    not_completed, over = flags
    lines += [f"## The {len(worst)} worst runs", ""]
    lines.append(f"Failures first (not completed, then over a threshold), then by `{RANK_METRIC}`"
                 " descending.")
    lines.append("")
    header = (["rank", "run", "sample", "controller", "status", "seed"] +
              [f"`{m}`" for m in leading_metrics(campaign)] +
              [f"`{k}`" for k in campaign.parameter_keys] + ["message"])
    rows = []
    for rank, k in enumerate(worst, start=1):
        status = campaign.status[k] + (" (over threshold)" if over[k] else "")
        message = campaign.message[k].replace("|", "\\|").replace("\n", " ")
        rows.append([rank, int(campaign.run_index[k]), int(campaign.sample_index[k]),
                     campaign.controller[k], status, campaign.seed[k]] +
                    [fmt(campaign.metrics[m][k]) for m in leading_metrics(campaign)] +
                    [fmt(campaign.parameters[key][k]) for key in campaign.parameter_keys] +
                    [message])
    lines += table(header, rows)
    lines.append("")
    lines.append("Replay commands:")
    lines.append("")
    lines.append("```")
    lines += [replay_command(args.dir, int(campaign.run_index[k])) for k in worst]
    lines.append("```")
    lines.append("")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------ main --

def report(args):
    campaign = load_campaign(os.path.join(args.dir, "campaign.sqlite"))
    thresholds = parse_thresholds(args.threshold, campaign.metric_names)
    out = args.out or os.path.join(args.dir, "report.md")
    out_dir = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(out_dir):
        raise InputError(f"--out {out}: directory {out_dir} does not exist")
    stem = os.path.splitext(out)[0]
    base = os.path.basename(stem)

    not_completed, over = failure_flags(campaign, thresholds)
    rates = failure_rates(campaign, not_completed, over)
    sens = {c: sensitivity(campaign, c) for c in campaign.controllers}
    worst = worst_runs(campaign, not_completed, over, args.worst)

    load_matplotlib()
    style()
    colours = controller_colours(campaign.controllers)
    outputs = Outputs(["png", "svg"] if args.svg else ["png"])
    figures = []
    try:
        draw_ecdf(campaign, outputs, f"{stem}_ecdf", colours)
        figures.append(("ECDF of each metric per controller", f"{base}_ecdf.png"))
        draw_failures(rates, thresholds, outputs, f"{stem}_failures", colours,
                      campaign.meta["name"])
        figures.append(("Failure rate per controller, Wilson 95 % interval",
                        f"{base}_failures.png"))
        if campaign.parameter_keys:
            draw_sensitivity(campaign, sens, outputs, f"{stem}_sensitivity", colours)
            figures.append(("Spearman rank correlation of the leading metrics with each "
                            "parameter", f"{base}_sensitivity.png"))
        text = write_markdown(campaign, args, thresholds, figures, rates, sens, worst,
                              (not_completed, over))
        with open(outputs.temporary(out), "w") as f:
            f.write(text)
        outputs.commit()  # the markdown is last: its figures exist when it does
    finally:
        outputs.discard()
    print(out)
    for _, file in figures:
        print(os.path.join(os.path.dirname(out), file))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dir")
    parser.add_argument("--out")
    parser.add_argument("--threshold", action="append", default=[])
    parser.add_argument("--worst", type=int, default=10)
    parser.add_argument("--svg", action="store_true")
    args = parser.parse_args(argv)
    try:
        if args.worst < 0:
            raise InputError(f"--worst {args.worst}: must be >= 0")
        report(args)
    except InputError as error:
        print(f"hydrosteer campaign report: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    except OSError as error:
        print(f"hydrosteer campaign report: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
