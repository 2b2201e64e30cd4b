#!/usr/bin/python3
"""Draws the figures and writes report.md for `hydrosteer reproduce --out DIR`.

Reads DIR/metrics.json (every number of the reproduction) and the traces under DIR/traces,
writes DIR/figures/*.png and *.svg and DIR/report.md. All statements in the report about
agreement with the paper are computed here from the numbers; none is fixed text.

Run with Debian's interpreter: /usr/bin/python3 python/make_report.py DIR
(`hydrosteer reproduce` adds --hydrosteer-version and --commit, recorded in the report when
metrics.json does not carry them).
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
import scipy.io  # noqa: E402

CONTROLLERS = ["PID", "ABC", "ABSMC-DO"]
# Tables and statements use the metrics after the transient window (the start from rest on a
# moving reference), the window the tuning cost uses too; metrics.json also has the whole run.
WINDOW = "after_transient"
COLOURS = {"PID": "#1f77b4", "ABC": "#2ca02c", "ABSMC-DO": "#d62728", "ARC-LESO": "#9467bd"}
STYLES = {"PID": "-", "ABC": "--", "ABSMC-DO": "-.", "ARC-LESO": ":"}
FREQRESP_RIGS = {"paper": "the paper's rig (4.2.1)", "realistic": "the realistic rig (4.2.1)"}
TABLE2_SCENARIOS = [
    "paper_4_2_1_no_disturbance",
    "paper_4_2_2_uncertain_parameters",
    "paper_4_2_3_external_disturbance",
]
PROTOTYPE = "paper_4_2_4_prototype"
# Legends go right of the axes, never over the curves.
OUTSIDE_RIGHT = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}
SCENARIO_TITLES = {
    "paper_4_2_1_no_disturbance": "no disturbance",
    "paper_4_2_2_uncertain_parameters": "+20 kg",
    "paper_4_2_3_external_disturbance": "external force",
    PROTOTYPE: "prototype",
}


def paper_style():
    plt.rcParams.update({
        "font.family": "serif",
        "font.size": 8,
        "axes.labelsize": 8,
        "axes.titlesize": 8,
        "legend.fontsize": 7,
        "xtick.labelsize": 7,
        "ytick.labelsize": 7,
        "axes.grid": True,
        "grid.linewidth": 0.4,
        "grid.alpha": 0.5,
        "lines.linewidth": 0.9,
        "axes.linewidth": 0.6,
        "figure.dpi": 150,
        "savefig.dpi": 200,
        "savefig.bbox": "tight",
        "legend.frameon": False,
    })


def save(fig, out_dir, name):
    paths = []
    for ext in ("png", "svg"):
        path = os.path.join(out_dir, "figures", f"{name}.{ext}")
        fig.savefig(path)
        paths.append(path)
    plt.close(fig)
    return f"figures/{name}.png"


def load_trace(out_dir, stem):
    mat = scipy.io.loadmat(os.path.join(out_dir, "traces", stem + ".mat"), squeeze_me=True,
                           struct_as_record=False)
    return mat["trace"]


def load_disturbance(out_dir, stem):
    data = np.loadtxt(os.path.join(out_dir, "traces", stem + "_compound_disturbance.csv"),
                      delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1]


def mm(x):
    return "n/a" if x is None or not math.isfinite(x) else f"{1e3 * x:.3g}"


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


class Report:
    def __init__(self, out_dir, version="", commit=""):
        self.dir = out_dir
        self.args_version, self.args_commit = version, commit
        with open(os.path.join(out_dir, "metrics.json")) as f:
            self.m = json.load(f)
        os.makedirs(os.path.join(out_dir, "figures"), exist_ok=True)
        self.runs = {(r["scenario"], r["controller"], r["gains_source"]): r for r in self.m["runs"]}
        self.lines = []

    def run(self, scenario, controller, source="tuned"):
        return self.runs.get((scenario, controller, source))

    def w(self, text=""):
        self.lines.append(text)

    # --- figures ------------------------------------------------------------------------------

    def error_figure(self, scenario, name, title, force_window=None):
        fig, axes = plt.subplots(2, 1, figsize=(6.0, 3.6), sharex=True,
                                 gridspec_kw={"height_ratios": [1, 1.4]})
        for c in CONTROLLERS:
            r = self.run(scenario, c)
            if r is None:
                continue
            t = load_trace(self.dir, r["trace"])
            e = 1e3 * (t.position_m - t.reference_position_m)
            axes[1].plot(t.time_s, e, STYLES[c], color=COLOURS[c], label=c)
            if c == CONTROLLERS[0]:
                axes[0].plot(t.time_s, 1e3 * t.reference_position_m, "k-", lw=1.2,
                             label="reference")
            axes[0].plot(t.time_s, 1e3 * t.position_m, STYLES[c], color=COLOURS[c], label=c)
        axes[0].set_ylabel("position (mm)")
        # One legend, right of the axes (the panels share styles): it covers no data.
        axes[0].legend(**OUTSIDE_RIGHT)
        axes[1].set_ylabel("tracking error $x_p - r$ (mm)")
        axes[1].set_xlabel("time (s)")
        if force_window:
            end = axes[1].get_xlim()[1]
            for ax in axes:
                ax.axvspan(force_window[0], min(force_window[1], end), color="0.85", alpha=0.5,
                           lw=0)
        axes[0].set_title(title)
        return save(fig, self.dir, name)

    def abc_estimates_figure(self, scenario="paper_4_2_1_no_disturbance"):
        r = self.run(scenario, "ABC")
        if r is None:
            return None
        t = load_trace(self.dir, r["trace"])
        signals = [("controller_theta2_estimate_per_s2", r"$\hat\theta_2$ (1/s$^2$)"),
                   ("controller_theta3_estimate_per_s", r"$\hat\theta_3$ (1/s)"),
                   ("controller_disturbance_estimate_m_per_s3", r"$\hat d$ (m/s$^3$)"),
                   ("controller_input_gain_ratio_estimate", r"$\hat b$ (1)")]
        fig, axes = plt.subplots(2, 2, figsize=(6.0, 3.6), sharex=True)
        for ax, (key, label) in zip(axes.flat, signals):
            ax.plot(t.time_s, getattr(t, key), "k-")
            ax.set_ylabel(label)
        for ax in axes[1]:
            ax.set_xlabel("time (s)")
        fig.suptitle("ABC parameter estimates, no disturbance (cf. paper Fig. 7)", fontsize=8)
        fig.tight_layout()
        return save(fig, self.dir, "fig7_abc_parameter_estimates")

    def observer_figure(self):
        fig, axes = plt.subplots(2, 1, figsize=(6.0, 3.6), sharex=True)
        for ax, scenario in zip(axes, ["paper_4_2_1_no_disturbance",
                                       "paper_4_2_3_external_disturbance"]):
            r = self.run(scenario, "ABSMC-DO")
            if r is None:
                continue
            t = load_trace(self.dir, r["trace"])
            td, d = load_disturbance(self.dir, r["trace"])
            ax.plot(td, d, "-", color="0.65", lw=0.5, label="true $D$ (from the plant state)")
            # D contains (g - g0) u, which moves with every command step; its slow part is
            # what an observer of bandwidth ~ beta can follow.
            window = max(1, int(round(0.02 / (td[1] - td[0]))))
            slow = np.convolve(d, np.ones(window) / window, mode="same")
            ax.plot(td, slow, "k-", lw=1.0, label="true $D$, 20 ms moving average")
            ax.plot(t.time_s, t.controller_z2_m_per_s3, "--", color=COLOURS["ABSMC-DO"],
                    lw=1.0, label="$z_2$, tuned gains")
            rp = self.run(scenario, "ABSMC-DO", "paper")
            if rp is not None:
                tp = load_trace(self.dir, rp["trace"])
                ax.plot(tp.time_s, tp.controller_z2_m_per_s3, ":", color="#9467bd", lw=1.0,
                        label="$z_2$, paper's gains")
            ax.set_ylabel("$D$ (m/s$^3$)")
            ax.set_title("ABSMC-DO, " + SCENARIO_TITLES[scenario])
            lo, hi = np.percentile(d, [0.5, 99.5])
            pad = 0.3 * (hi - lo + 1e-9)
            ax.set_ylim(lo - pad, hi + pad)
        axes[1].set_xlabel("time (s)")
        # One legend for both panels, below them: four entries do not fit inside a panel.
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=6)
        fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
        return save(fig, self.dir, "fig_observer_disturbance_estimate")

    def prototype_figure(self):
        fig, axes = plt.subplots(2, 1, figsize=(6.0, 3.6), sharex=True,
                                 gridspec_kw={"height_ratios": [1.4, 1]})
        force = None
        for c in CONTROLLERS:
            r = self.run(PROTOTYPE, c)
            if r is None:
                continue
            t = load_trace(self.dir, r["trace"])
            if force is None:
                axes[0].plot(t.time_s, 1e3 * t.reference_position_m, "k-", lw=1.2,
                             label="reference")
                force = (t.time_s, t.external_force_N)
            axes[0].plot(t.time_s, 1e3 * t.position_m, STYLES[c], color=COLOURS[c], label=c)
        axes[0].set_ylabel("position (mm)")
        axes[0].legend(**OUTSIDE_RIGHT)
        axes[0].set_title("Prototype test with synthesised cutting load (cf. paper Fig. 11)")
        if force is not None:
            axes[1].plot(force[0], 1e-3 * force[1], "k-")
        axes[1].set_ylabel("cutting load $F_L$ (kN)")
        axes[1].set_xlabel("time (s)")
        return save(fig, self.dir, "fig11_prototype")

    def sensitivity_figure(self):
        effects = self.m["sensitivity"]["effects"]
        names = [e["key"] for e in effects]
        fig, ax = plt.subplots(figsize=(6.5, 2.8))
        width = 0.26
        x = np.arange(len(names))
        for i, c in enumerate(CONTROLLERS):
            values = []
            for e in effects:
                cells = [k for k in e["cells"] if k["controller"] == c
                         and k["scenario"] == TABLE2_SCENARIOS[0]]
                v = cells[0]["rmse_m"] if cells and cells[0]["status"] == "completed" else None
                values.append(1e3 * v if v else np.nan)
            ax.bar(x + (i - 1) * width, values, width, color=COLOURS[c], label=c)
            paper = self.m["paper"]["table2"][i]["scenarios"][0]["rmse_m"] * 1e3
            ax.axhline(paper, color=COLOURS[c], ls=":", lw=0.9)
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xticklabels(names, rotation=25, ha="right")
        ax.set_ylabel("RMSE, no disturbance (mm)")
        ax.set_title("Sensitivity to unmodelled rig effects (dotted: paper Table 2)")
        ax.legend(**OUTSIDE_RIGHT)
        return save(fig, self.dir, "fig_sensitivity")

    def freqresp_figure(self, rig):
        """Tracking gain and phase, and the compliance, of every controller on one rig."""
        sweeps = [w for w in (self.m.get("frequency_response") or {}).get("sweeps", [])
                  if w["rig"] == rig]
        if not sweeps:
            return None
        fig, axes = plt.subplots(3, 1, figsize=(6.0, 5.6), sharex=True)
        for w in sweeps:
            c = w["controller"]
            kw = {"color": COLOURS.get(c, "k"), "ls": STYLES.get(c, "-"), "label": c}
            tracking = [p for p in w["closed_loop"]["curves"][0]["points"]
                        if p["gain_dB"] is not None]
            f = [p["frequency_Hz"] for p in tracking]
            axes[0].semilogx(f, [p["gain_dB"] for p in tracking], **kw)
            axes[1].semilogx(f, [p["phase_deg"] for p in tracking], **kw)
            feat = w["closed_loop"]["curves"][0]["features"]
            if feat["minus_3dB_Hz"] is not None:
                axes[0].plot([feat["minus_3dB_Hz"]], [feat["low_frequency_gain_dB"] - 3.0], "o",
                             color=kw["color"], ms=3.5, fillstyle="none")
            if feat["minus_90deg_Hz"] is not None:
                axes[1].plot([feat["minus_90deg_Hz"]], [-90.0], "D", color=kw["color"], ms=3.5,
                             fillstyle="none")
            compliance = [p for p in w["disturbance"]["curves"][0]["points"] if p["gain"]]
            axes[2].loglog([p["frequency_Hz"] for p in compliance],
                           [1e9 * p["gain"] for p in compliance], **kw)
        axes[0].set_ylabel("tracking gain (dB)")
        axes[1].set_ylabel("tracking phase (deg)")
        axes[1].axhline(-90.0, color="0.6", lw=0.5)
        axes[2].set_ylabel("compliance (um/kN)")
        axes[2].set_xlabel("frequency (Hz)")
        axes[2].xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda x, _: f"{x:g}"))
        axes[0].set_title(f"Frequency response on {FREQRESP_RIGS.get(rig, rig)} (circles: -3 dB, "
                          "diamonds: -90 deg)")
        axes[0].legend(**OUTSIDE_RIGHT)
        return save(fig, self.dir, f"fig_freqresp_{rig}")

    def tuning_figure(self):
        fig, ax = plt.subplots(figsize=(4.5, 2.6))
        any_curve = False
        for c in self.m["controllers"]:
            if c["gains_source"] != "tuned" or "tuning" not in c:
                continue
            h = np.array(c["tuning"]["cost_history_m"])
            ax.plot(np.arange(1, len(h) + 1), 1e3 * np.minimum.accumulate(h), STYLES[c["label"]],
                    color=COLOURS[c["label"]], label=c["label"])
            any_curve = True
        if not any_curve:
            plt.close(fig)
            return None
        ax.set_yscale("log")
        ax.set_xlabel("cost evaluation")
        ax.set_ylabel("best cost so far (mm)")
        ax.set_title("Equal-budget tuning on the nominal scenario")
        ax.legend(**OUTSIDE_RIGHT)
        return save(fig, self.dir, "fig_tuning_convergence")

    # --- text ---------------------------------------------------------------------------------

    def scenario_table(self, scenario, j):
        """Paper Table 2's column j beside the simulated values, one row per controller."""
        paper = self.m["paper"]["table2"]
        self.w("| controller | peak abs(e), sim (mm) | peak abs(e), paper (mm) | RMSE, sim (mm) | "
               "RMSE, paper (mm) | RMSE sim / paper | paper's gains, sim: peak / RMSE (mm) |")
        self.w("|---|---|---|---|---|---|---|")
        for i, c in enumerate(CONTROLLERS):
            p = paper[i]["scenarios"][j]
            r = self.run(scenario, c)
            if r is None or r["status"] != "completed":
                sim = ["failed" if r else "n/a", "", ""]
                if r is not None:
                    sim[0] = f"failed ({r['status']} at {fmt(r['stop_time_s'])} s)"
            else:
                w = r[WINDOW]
                sim = [mm(w["peak_abs_error_m"]), mm(w["rmse_m"]),
                       f"{w['rmse_m'] / p['rmse_m']:.2g}"]
            rp = self.run(scenario, c, "paper")
            if rp is None:
                with_paper_gains = "n/a"
            elif rp["status"] != "completed":
                with_paper_gains = f"failed ({rp['status']})"
            else:
                wp = rp[WINDOW]
                with_paper_gains = f"{mm(wp['peak_abs_error_m'])} / {mm(wp['rmse_m'])}"
            self.w(f"| {c} | {sim[0]} | {mm(p['peak_abs_error_m'])} | {sim[1]} | "
                   f"{mm(p['rmse_m'])} | {sim[2]} | {with_paper_gains} |")
        self.w()

    def prototype_table(self):
        """Paper Table 3 beside the simulated prototype runs."""
        self.w("| controller | max signal, sim (mm) | max signal, paper (mm) | RMSE, sim (mm) | "
               "RMSE, paper (mm) | NRMSE, sim | NRMSE, paper |")
        self.w("|---|---|---|---|---|---|---|")
        for i, c in enumerate(CONTROLLERS):
            r = self.run(PROTOTYPE, c)
            p = self.m["paper"]["table3"][i]
            paper_signal = mm(abs(p["max_signal_m"]))
            if r is None or r["status"] != "completed":
                self.w(f"| {c} | failed | {paper_signal} | | {mm(p['rmse_m'])} | | "
                       f"{100 * p['nrmse']:.2f} % |")
                continue
            w = r[WINDOW]
            self.w(f"| {c} | {mm(w['max_abs_reference_m'])} | {paper_signal} | {mm(w['rmse_m'])} | "
                   f"{mm(p['rmse_m'])} | {100 * w['nrmse']:.2f} % | {100 * p['nrmse']:.2f} % |")
        self.w()

    def ranking(self, scenario, source="tuned"):
        """(controllers sorted by RMSE, RMSE by controller, sentence) for one scenario."""
        rmse = {}
        for c in CONTROLLERS:
            r = self.run(scenario, c, source)
            ok = r is not None and r["status"] == "completed"
            rmse[c] = r[WINDOW]["rmse_m"] if ok else math.inf
        order = sorted(CONTROLLERS, key=lambda c: rmse[c])
        best_ok = order[0] == "ABSMC-DO"
        worst_ok = order[-1] == "PID"
        ranking = " < ".join(f"{c} ({mm(rmse[c])} mm)" for c in order)
        verdict = ("agrees with the paper (ABSMC-DO best, PID worst)" if best_ok and worst_ok
                   else "differs from the paper: " + ", ".join(
                       x for x in [None if best_ok else f"best is {order[0]}, not ABSMC-DO",
                                   None if worst_ok else f"worst is {order[-1]}, not PID"]
                       if x))
        return order, rmse, f"RMSE ranking {ranking}; this {verdict}."

    def peaks_sentence(self, scenario):
        """After-transient and whole-run peaks per controller, and whether the start dominates."""
        parts, start_dominated = [], []
        for c in CONTROLLERS:
            r = self.run(scenario, c)
            if r is None or r["status"] != "completed":
                parts.append(f"{c} failed")
                continue
            after = r[WINDOW]["peak_abs_error_m"]
            whole = r["whole_run"]["peak_abs_error_m"]
            parts.append(f"{mm(after)} mm for {c}")
            if after > 0 and whole > 1.5 * after:
                start_dominated.append(f"{c} ({mm(whole)} mm)")
        text = (f"after the {self.m['settings']['transient_s']} s transient window the largest "
                f"abs(e) is " + ", ".join(parts) + ".")
        if start_dominated:
            text += (" The start from rest gives the largest errors of the whole run for "
                     + ", ".join(start_dominated) + ", more than 1.5 times the later peak.")
        return text

    def growth(self, c, j):
        """(simulated, paper) RMSE growth of scenario j over the no-disturbance scenario."""
        i = CONTROLLERS.index(c)
        paper = self.m["paper"]["table2"][i]["scenarios"]
        base, r = self.run(TABLE2_SCENARIOS[0], c), self.run(TABLE2_SCENARIOS[j], c)
        if any(x is None or x["status"] != "completed" for x in (base, r)):
            return None
        return (r[WINDOW]["rmse_m"] / base[WINDOW]["rmse_m"],
                paper[j]["rmse_m"] / paper[0]["rmse_m"])

    def growth_sentence(self, j):
        parts = []
        for c in CONTROLLERS:
            g = self.growth(c, j)
            if g is not None:
                parts.append(f"{c} x{g[0]:.2f} (paper x{g[1]:.2f})")
        return ("Relative to no disturbance, the RMSE grows by " + ", ".join(parts) + "."
                if parts else "")

    def magnitude_ratios(self, source="tuned"):
        paper = self.m["paper"]["table2"]
        ratios = []
        for i, c in enumerate(CONTROLLERS):
            for j, s in enumerate(TABLE2_SCENARIOS):
                r = self.run(s, c, source)
                if r is not None and r["status"] == "completed":
                    ratios.append(r[WINDOW]["rmse_m"] / paper[i]["scenarios"][j]["rmse_m"])
        return ratios

    # --- figures in the text ------------------------------------------------------------------

    def number_figures(self, figures):
        """Figures are numbered in the order the report shows them; missing ones are skipped."""
        self.figures = {}
        for key, path in figures:
            if path:
                self.figures[key] = (len(self.figures) + 1, path)

    def ref(self, key):
        return f"Figure {self.figures[key][0]}" if key in self.figures else None

    def embed(self, key, caption):
        """The figure, then its caption with the SVG beside the PNG."""
        if key not in self.figures:
            return
        n, path = self.figures[key]
        svg = os.path.splitext(path)[0] + ".svg"
        # Brackets would end the image's alt text early (an unbalanced one breaks the link).
        caption = caption.replace("[", "\\[").replace("]", "\\]")
        self.w(f"![Figure {n}: {caption}]({path})")
        self.w()
        self.w(f"*Figure {n}: {caption}.* Vector version: [{os.path.basename(svg)}]({svg}).")
        self.w()

    def provenance(self):
        """'hydrosteer X (commit Y)' of the data, and of this report's drawing when different."""
        m = self.m
        data_version = m.get("version") or m.get("hydrosteer_version")
        data_commit = m.get("commit") or m.get("git_commit")
        tool = m.get("hydrosteer")
        if isinstance(tool, dict):
            data_version = data_version or tool.get("version")
            data_commit = data_commit or tool.get("commit") or tool.get("git_commit")
        version = data_version or self.args_version
        commit = data_commit or self.args_commit
        if not version and not commit:
            return "an unrecorded hydrosteer version"
        text = f"hydrosteer {version or '(version not recorded)'}, commit `{commit or 'unknown'}`"
        drawn = (self.args_version, self.args_commit)
        if data_version and any(drawn) and drawn != (data_version, data_commit):
            text += (f"; this report drawn by hydrosteer {self.args_version or '?'}, commit "
                     f"`{self.args_commit or 'unknown'}`")
        return text

    def write(self):
        m = self.m
        settings = m["settings"]
        paths = [
            ("fig6", self.error_figure("paper_4_2_1_no_disturbance",
                                       "fig6_tracking_errors_no_disturbance",
                                       "Tracking, no disturbance (cf. paper Fig. 6)")),
            ("fig7", self.abc_estimates_figure()),
            ("fig8", self.error_figure("paper_4_2_2_uncertain_parameters",
                                       "fig8_tracking_errors_uncertain_parameters",
                                       "Tracking with +20 kg, gains unchanged (cf. paper Fig. 8)")),
            ("fig9", self.error_figure("paper_4_2_3_external_disturbance",
                                       "fig9_tracking_errors_external_disturbance",
                                       "Tracking with a 1000 N random force on [1.5, 4.5) s "
                                       "(shaded; cf. paper Fig. 9)", force_window=(1.5, 4.5))),
            ("observer", self.observer_figure()),
            ("fig11", self.prototype_figure()),
            ("tuning", self.tuning_figure()),
            ("sensitivity", self.sensitivity_figure()),
            ("uncertainty_ecdf", self.uncertainty_figure()),
            ("freqresp_paper", self.freqresp_figure("paper")),
            ("freqresp_realistic", self.freqresp_figure("realistic")),
        ]
        self.number_figures(paths)

        self.w("# hydrosteer: reproduction of Ji & Liu (2021), Section 4")
        self.w()
        self.w("Generated by `hydrosteer reproduce` from `metrics.json` in this directory; "
               "docs/experiments.md explains the protocol. Every number and every statement of "
               "agreement below is computed from the simulation's output.")
        self.w()
        self.w(f"Made with {self.provenance()}.")
        self.w()
        if settings["quick"]:
            self.w("**Quick run (`--quick`): 2 s runs and a tiny tuning budget. The numbers are a "
                   "smoke test, not a reproduction.**")
            self.w()
        self.protocol()
        self.results()
        self.tuning_section()
        self.later_sections()
        self.realistic_section()
        self.uncertainty_section()
        self.freqresp_section()
        with open(os.path.join(self.dir, "report.md"), "w") as f:
            f.write("\n".join(self.lines) + "\n")

    def findings(self, lines):
        """A feasibility check's findings as a list of their own (blank lines around it)."""
        self.w()
        for line in lines:
            self.w(f"- {line}")
        self.w()

    def protocol(self):
        m = self.m
        settings = m["settings"]
        self.w("## Protocol")
        self.w()
        if settings["gains_given"]:
            self.w("- Tuned gains were given by `--gains`; no tuning was run.")
        else:
            self.w(f"- Tuning: every controller got the same budget of "
                   f"{settings['tuning_evaluations']} cost evaluations on the nominal scenario "
                   f"(4.2.1) only, seed {settings['tuning_seed']}; cost = RMSE after "
                   f"{settings['transient_s']} s x (1 + {settings['cost']['chattering_weight']} "
                   f"x excess command variation over "
                   f"{settings['cost']['smooth_command_variation_V_per_s']} V/s + "
                   f"{settings['cost']['saturation_weight']} x saturated fraction).")
        for c in m["controllers"]:
            if c["gains_source"] != "tuned" or "tuning" not in c:
                continue
            t = c["tuning"]
            at_bound = [f"{d['key']} = {fmt(c['gains'][d['key']], 4)} "
                        f"({'upper' if c['gains'][d['key']] >= d['upper'] * (1 - 1e-9) else 'lower'})"
                        for d in t["space"]
                        if c["gains"][d["key"]] >= d["upper"] * (1 - 1e-9)
                        or c["gains"][d["key"]] <= d["lower"] * (1 + 1e-9)]
            gains = ", ".join(f"{d['key']} = {fmt(c['gains'][d['key']], 4)}" for d in t["space"])
            self.w(f"- {c['label']}: cost {mm(t['start_cost_m'])} mm at the start gains -> "
                   f"{mm(t['best_cost_m'])} mm after {t['evaluations']} evaluations; {gains}"
                   + (f"; **at a search bound: {', '.join(at_bound)}**" if at_bound else "") + ".")
        self.w("- Gains are then kept for all other scenarios, as in the paper; the controllers "
               "keep their nominal (100 kg) design model in 4.2.2.")
        self.w("- Errors are true piston position minus reference, evaluated after the "
               f"{settings['transient_s']} s transient window (the start from rest on a moving "
               "reference; the window the tuning cost uses); metrics.json also has every "
               "metric over the whole run, and the figures show the whole run.")
        self.w()
        self.w("### Feasibility of the reference")
        self.w()
        pf = m["paper_reference_feasibility"]
        self.w(f"The paper's literal reference, a 0.1 m sine at 1.0 Hz, is "
               f"{'feasible' if pf['feasible'] else '**infeasible**'} for this valve: the valve "
               f"utilisation is {fmt(pf['valve_utilisation'])} (> 1 means the valve cannot pass "
               f"the flow) and the largest 1 Hz amplitude the valve can follow is "
               f"{mm(pf['max_amplitude_at_1Hz_m'])} mm. The check's findings:")
        self.findings(pf["findings"])
        s0 = m["scenarios"][0]["feasibility"]
        self.w(f"The reference used instead (a seeded multi-sine, 0.2-1.0 Hz, peak "
               f"{mm(s0['peak_position_m'])} mm = Table 3's max signal) is "
               f"{'feasible' if s0['feasible'] else '**infeasible**'}: valve utilisation "
               f"{fmt(s0['valve_utilisation'])}, peak velocity "
               f"{fmt(s0['peak_velocity_m_per_s'])} m/s. The check's findings:")
        self.findings(s0["findings"])

    def results(self):
        m = self.m
        self.w("## Results per scenario")
        self.w()
        self.w("Each table puts the paper's values (Table 2 for 4.2.1-4.2.3, Table 3 for 4.2.4) "
               "beside the simulated ones with the tuned gains, after the transient window; the "
               "last column of the Table 2 analogues runs the paper's printed gains (PID's have "
               "no units; taken literally in SI they leave the loop almost open).")
        self.w()
        best_count = worst_count = 0
        sections = [
            (0, "4.2.1 No disturbance (Table 2, Fig. 6)", "fig6",
             "tracking without disturbance: position and reference (top), tracking error "
             "x_p - r (bottom), tuned gains"),
            (1, "4.2.2 Uncertain parameters: +20 kg (Table 2, Fig. 8)", "fig8",
             "tracking with 20 kg more load mass, gains and design model unchanged"),
            (2, "4.2.3 External disturbance (Table 2, Fig. 9)", "fig9",
             "tracking with a 1000 N random force on [1.5, 4.5) s (shaded)"),
        ]
        for j, title, key, caption in sections:
            scenario = TABLE2_SCENARIOS[j]
            self.w(f"### {title}")
            self.w()
            self.scenario_table(scenario, j)
            order, _, sentence = self.ranking(scenario)
            best_count += order[0] == "ABSMC-DO"
            worst_count += order[-1] == "PID"
            text = sentence
            if j > 0:
                text += " " + self.growth_sentence(j)
            self.w(text)
            self.w()
            if self.ref(key):
                self.w(f"{self.ref(key)} shows the whole run: " + self.peaks_sentence(scenario))
                self.w()
                self.embed(key, caption)
            if j == 0 and self.ref("fig7"):
                self.w(f"{self.ref('fig7')} shows ABC's four estimates on the same run. "
                       + self.settling_sentence(scenario, "ABC"))
                self.w()
                self.embed("fig7", "ABC parameter estimates without disturbance "
                           "(cf. paper Fig. 7)")
            if j == 2 and self.ref("observer"):
                self.w(f"{self.ref('observer')} compares ABSMC-DO's disturbance estimate z2 "
                       "with the true compound disturbance D = x3' - f0(x) - g0(x) u. "
                       + self.observer_sentence())
                self.w()
                self.embed("observer", "ABSMC-DO's observer estimate z2 against the true "
                           "compound disturbance D, without disturbance (top) and with the "
                           "external force (bottom)")
        self.w("### 4.2.4 Prototype test (Table 3, Fig. 11)")
        self.w()
        self.prototype_table()
        self.w("NRMSE = RMSE / max abs(r) (eq. 36 corrected: the printed square root also covers "
               "the division, which would not give Table 3's percentages).")
        self.w()
        order, _, sentence = self.ranking(PROTOTYPE)
        best_count += order[0] == "ABSMC-DO"
        worst_count += order[-1] == "PID"
        self.w(sentence)
        self.w()
        if self.ref("fig11"):
            self.w(f"{self.ref('fig11')} shows the positions under the synthesised cutting load "
                   "(bottom): " + self.peaks_sentence(PROTOTYPE))
            self.w()
            self.embed("fig11", "prototype test: positions and reference (top) and the "
                       "synthesised cutting load F_L (bottom)")
        self.w("### Agreement with the paper")
        self.w()
        total = len(TABLE2_SCENARIOS) + 1
        self.w(f"ABSMC-DO has the smallest RMSE in {best_count} of {total} scenarios and PID the "
               f"largest in {worst_count} of {total} (the paper: ABSMC-DO best and PID worst in "
               "all four).")
        ratios = self.magnitude_ratios()
        if ratios:
            g = math.exp(sum(math.log(r) for r in ratios if r > 0) / max(1, len(ratios)))
            self.w(f"The geometric mean of simulated / paper RMSE over the {len(ratios)} Table 2 "
                   f"cells is {g:.2g}: "
                   + ("the simulation is more accurate than the rig" if g < 1
                      else "the simulation is less accurate than the rig")
                   + f" (distance to Table 2 = {fmt(m['sensitivity']['main_distance_to_table2'])}, "
                   "the RMS of ln(sim/paper)).")
        self.w()

    def settling_sentence(self, scenario, controller):
        r = self.run(scenario, controller)
        if r is None or not r["settling_s"]:
            return ""
        end = r["whole_run"]["end_s"] or 0.0
        settled = [f"{k} after {fmt(v)} s" for k, v in r["settling_s"].items()
                   if v is not None and v < end - 0.5]
        unsettled = [k for k, v in r["settling_s"].items()
                     if v is None or v >= end - 0.5]
        parts = []
        if settled:
            parts.append("Settled (within 5 % of its range, or 1 % of its projection box, "
                         "around its final mean): " + ", ".join(settled) + ".")
        if unsettled:
            parts.append(f"Not settled within the {fmt(end)} s run: " + ", ".join(unsettled)
                         + " (still moving in the last 0.5 s).")
        return " ".join(parts)

    def observer_sentence(self):
        parts = []
        for scenario in ("paper_4_2_1_no_disturbance", "paper_4_2_3_external_disturbance"):
            for source in ("tuned", "paper"):
                r = self.run(scenario, "ABSMC-DO", source)
                if r is None or r["observer_error_rms_m_per_s3"] is None:
                    continue
                parts.append(f"{fmt(r['observer_error_rms_m_per_s3'])} m/s^3 "
                             f"({SCENARIO_TITLES[scenario]}, {source} gains)")
        return ("The RMS of z2 - D over the run is " + ", ".join(parts) + "." if parts else "")

    def tuning_section(self):
        if not self.ref("tuning"):
            return
        self.w("## Tuning")
        self.w()
        parts = []
        for c in self.m["controllers"]:
            if c["gains_source"] != "tuned" or "tuning" not in c:
                continue
            t = c["tuning"]
            parts.append(f"{c['label']} from {mm(t['start_cost_m'])} to {mm(t['best_cost_m'])} mm "
                         f"(x{t['best_cost_m'] / t['start_cost_m']:.2g})")
        self.w(f"{self.ref('tuning')} shows the best cost found so far against the number of "
               f"cost evaluations. Over the equal budget the best cost fell: "
               + "; ".join(parts) + ".")
        self.w()
        self.embed("tuning", "equal-budget tuning on the nominal scenario: best cost so far")

    def later_sections(self):
        m = self.m
        self.w("## Adaptation, observer and stability certificate")
        self.w()
        self.w("| scenario | controller | gains | settling of adaptive signals (s) | "
               "RMS(z2 - D) (m/s^3) | max chatter (V/s) |")
        self.w("|---|---|---|---|---|---|")
        for r in m["runs"]:
            if r["controller"] == "PID":
                continue
            # A last exit inside the final 0.5 s (the window that defines the final value)
            # means the signal had not settled by the end of the run.
            end = r["whole_run"]["end_s"] or 0.0
            settling = ", ".join(
                f"{k} {fmt(v)}" if v is not None and v < end - 0.5 else f"{k} not settled"
                for k, v in r["settling_s"].items())
            self.w(f"| {SCENARIO_TITLES[r['scenario']]} | {r['controller']} | {r['gains_source']} "
                   f"| {settling or 'n/a'} | {fmt(r['observer_error_rms_m_per_s3'])} | "
                   f"{fmt(r['whole_run']['command_total_variation_V_per_s'])} |")
        self.w()
        self.w("Settling: the time after which the signal stays within a band around its mean "
               "over the last 0.5 s: an ABC estimate 5 % of its range or 1 % of its projection "
               "box's width, whichever is larger (analysis::estimate_settling); the ABSMC-DO "
               "observer's error z2 - D 5 % of D's range.")
        self.w()
        self.w("Gain certificate of the ABSMC-DO gains on each scenario, as `hydrosteer check "
               "gains` prints it (both come from analysis::certify_gains). Continuous-time "
               "conditions of the paper (Section 3.3 corrected: Q of eq. 33 with c1^2, c2^2; "
               "condition (30) with k3; eps against the observer's steady error for rho); the "
               "ultimate bound on abs(e1) that rho implies (continuous time); and the sampled-loop "
               "analysis: the spectral radius of the code's linearised one-period map at "
               "operating points of a noise-free run, its gain margin and delay margin:")
        self.w()
        self.w("| scenario | gains | eig(Q) | cond. (30) | rho = bound on abs(D') (m/s^4) | "
               "eps > abs(z2 - D) | largest rho eps covers | bound on abs(e1) (m) | "
               "worst rho(J) | gain margin | delay margin (periods) | result |")
        self.w("|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in m["runs"]:
            c = r.get("certificate")
            if not c:
                continue
            eig = ", ".join(fmt(e, 4) for e in c.get("eigenvalues", []))
            sl = c["sampled_loop"]
            ub = c.get("ultimate_bound")
            bound = "n/a"
            if ub:
                bound = fmt(ub["position_error_bound_m"]) if ub["in_linear_zone"] else \
                    "none (outside fal's linear zone)"
            gain = ("> +60 dB" if sl["gain_margin_beyond_scan"]
                    else fmt(sl["min_gain_margin_upper_dB"]) + " dB")
            self.w(f"| {SCENARIO_TITLES[r['scenario']]} | {r['gains_source']} | {eig} | "
                   f"{fmt(c.get('condition30'), 4)} | {fmt(c['disturbance_rate_bound_m_per_s4'])} | "
                   f"{c.get('switching_gain_verdict', 'n/a')} | "
                   f"{fmt(c.get('max_covered_disturbance_rate_m_per_s4'))} | {bound} | "
                   f"{fmt(sl['worst_spectral_radius'], 6)} ({sl['spectral_radius_verdict']}) | "
                   f"{gain} ({sl['gain_margin_verdict']}) | "
                   f"{sl['min_delay_margin_periods']} ({sl['delay_margin_verdict']}) | "
                   f"{c['result']} |")
        self.w()
        self.w("Q > 0 and condition (30) are properties of the gains alone; the eps condition and "
               "the ultimate bound need a bound rho on abs(D'), here the 99th percentile of the "
               "true D's rate along a noise-free run of the scenario. 'largest rho eps covers' is "
               "the rate bound for which the configured eps would still suffice. The sampled-loop "
               "figures are a frozen-time linearisation (necessary, not sufficient, for local "
               "stability along the reference; docs/controllers.md); the gain margin is the "
               "smallest over the operating points, required >= 6 dB, the delay margin the added "
               "whole periods of command delay tolerated, required >= 1. PASS means only what the "
               "line checked; the assumptions `check gains` lists stay unchecked.")
        self.w()

        self.w("## Sensitivity study: unmodelled rig effects")
        self.w()
        self.w("Baseline 'ideal' = the paper's model (ideal sensors and state, static valve, no "
               "friction or load stiffness, no D/A quantisation, 1 kHz); each effect is then "
               "switched on alone, and all together. Tuned gains throughout. Cells: RMSE (mm) "
               "after the transient window; the last column is the distance to Table 2 "
               f"({m['sensitivity']['distance_definition']}).")
        self.w()
        header = "| effect | " + " | ".join(
            f"{c} {SCENARIO_TITLES[s]}" for s in TABLE2_SCENARIOS for c in CONTROLLERS)
        self.w(header + " | distance |")
        self.w("|---" * (2 + 9) + "|")
        effects = m["sensitivity"]["effects"]
        for e in effects:
            cells = {(k["scenario"], k["controller"]): k for k in e["cells"]}
            row = []
            for s in TABLE2_SCENARIOS:
                for c in CONTROLLERS:
                    k = cells.get((s, c))
                    row.append("fail" if k is None or k["status"] != "completed"
                               else mm(k["rmse_m"]))
            self.w(f"| {e['key']} | " + " | ".join(row) + f" | {fmt(e['distance_to_table2'])} |")
        paper_row = [mm(m["paper"]["table2"][i]["scenarios"][j]["rmse_m"])
                     for j in range(3) for i in range(3)]
        self.w("| *paper Table 2* | " + " | ".join(paper_row) + " | 0 |")
        self.w()
        ideal = effects[0]
        ranked = sorted(effects, key=lambda e: e["distance_to_table2"]
                        if e["distance_to_table2"] is not None else math.inf)
        self.w(f"Closest to Table 2: '{ranked[0]['key']}' (distance "
               f"{fmt(ranked[0]['distance_to_table2'])}); the ideal model is at "
               f"{fmt(ideal['distance_to_table2'])}.")
        self.w()
        if self.ref("sensitivity"):
            self.w(f"{self.ref('sensitivity')} draws the no-disturbance column of this table: "
                   "one bar per controller and effect, the paper's Table 2 RMSE as a dotted line "
                   "in the controller's colour. " + self.sensitivity_sentence(effects))
            self.w()
            self.embed("sensitivity", "RMSE without disturbance per rig effect (bars, log "
                       "scale) and the paper's Table 2 RMSE (dotted lines)")
        for e in effects[1:]:
            moves = []
            base = {(k["scenario"], k["controller"]): k for k in ideal["cells"]}
            for k in e["cells"]:
                b = base.get((k["scenario"], k["controller"]))
                if (k["scenario"] != TABLE2_SCENARIOS[0] or b is None or k["rmse_m"] is None
                        or b["rmse_m"] is None or k["status"] != "completed"):
                    continue
                moves.append(f"{k['controller']} x{k['rmse_m'] / b['rmse_m']:.2g}")
            self.w(f"- {e['key']} ({e['description']}): RMSE without disturbance relative to "
                   f"ideal: {', '.join(moves) if moves else 'runs failed'}.")
        self.w()
        self.w("## Why the simulation and the paper differ")
        self.w()
        growths = [g for c in CONTROLLERS for j in (1, 2) for g in [self.growth(c, j)] if g]
        larger = sum(1 for sim, paper in growths if paper > sim)
        ratios = self.magnitude_ratios()
        below = sum(1 for r in ratios if r < 1)
        self.w(f"- The simulated RMSE is below the paper's in {below} of {len(ratios)} Table 2 "
               "cells (column 'RMSE sim / paper' of the tables above); the sensitivity study "
               "shows which unmodelled effects close the gap (the distance column), and the "
               f"effect closest to Table 2 is '{ranked[0]['key']}'.")
        self.w(f"- A disturbance raises the paper's RMSE more than the simulated one in {larger} "
               f"of {len(growths)} controller and disturbance pairs (the growth factors in the "
               "sections 4.2.2 and 4.2.3).")
        s0, s1 = m["scenarios"][0], m["scenarios"][1]
        wh = s0["feasibility"]["hydraulic_natural_frequency_rad_per_s"]
        if wh:
            stiffness = s0["true_mass_kg"] * wh ** 2
            text = (f"- The simulated cylinder's oil column is stiff: m omega_h^2 = "
                    f"{stiffness:.3g} N/m (omega_h = {wh:.0f} rad/s), so a 1000 N force "
                    f"compresses it by only {1e6 * 1000.0 / stiffness:.0f} um before any "
                    f"control acts, and {s1['true_mass_kg'] - s0['true_mass_kg']:.0f} kg more "
                    f"mass lowers omega_h by "
                    f"{100 * (1 - math.sqrt(s0['true_mass_kg'] / s1['true_mass_kg'])):.0f} %.")
            if growths and larger > len(growths) / 2:
                text += (" The paper's larger growth under the disturbances points to a softer "
                         "or slower rig than Table 1 describes (entrained air, hoses, valve "
                         "bandwidth, a lower control rate), which the sensitivity study probes.")
            self.w(text)
        self.w("- The paper's reference (0.1 m at 1 Hz) is not followable by its valve; the "
               "reference here is a feasible stand-in, so magnitudes compare only roughly.")
        self.w("- The prototype disturbance is synthesised (the paper's ground-test record is not "
               "published); Table 3 compares a different load history.")
        self.w("- The paper's PID gains have no units and its tuning budget is unknown; here "
               "every controller gets the same optimiser and budget.")
        self.w()

    # --- the realistic rig ---------------------------------------------------------------------

    @staticmethod
    def spread_text(s, scale=1e3, digits=3):
        """mean (min-max) of a spread object, scaled (mm by default)."""
        if not s or s["mean"] is None:
            return "fail"
        if s["n"] == 1:
            return fmt(s["mean"] * scale, digits)
        return (f"{fmt(s['mean'] * scale, digits)} ({fmt(s['min'] * scale, digits)}-"
                f"{fmt(s['max'] * scale, digits)})")

    @staticmethod
    def separated(a, b):
        """True when a's worst seed beats b's best seed: the difference exceeds the spread."""
        # One seed has no spread: nothing can be claimed from it.
        return (a["n"] > 1 and b["n"] > 1 and a["max"] is not None and b["min"] is not None
                and a["max"] < b["min"])

    def ranking_sentence(self, rows, key):
        ok = [r for r in rows if r["noisy"][key]["mean"] is not None]
        if len(ok) < 2:
            return "Too few runs completed to rank."
        ok.sort(key=lambda r: r["noisy"][key]["mean"])
        best, second = ok[0], ok[1]
        if self.separated(best["noisy"][key], second["noisy"][key]):
            return (f"Best: **{best['controller']}**; its worst seed beats the best seed of the "
                    f"runner-up {second['controller']}, so the ranking holds over the fresh seeds.")
        tied = [r["controller"] for r in ok[1:]
                if not self.separated(best["noisy"][key], r["noisy"][key])]
        return (f"Lowest mean: {best['controller']}, but not separable within the spread over "
                f"seeds from {', '.join(tied)} (their min-max ranges overlap): no 'best' is "
                "claimed.")

    def realistic_section(self):
        r = self.m.get("realistic")
        if not r:
            return
        st = r["settings"]
        self.w("## The realistic rig")
        self.w()
        self.w("The same four experiments on the rig as Section 4.1 and Table 1 describe it "
               "(scenarios/realistic_4_2_*.toml; docs/experiments.md, 'The realistic rig'): "
               "150 rad/s second-order spool, seal friction, one control period of I/O latency, "
               "pressure-sensor offsets, 16-bit A/D and 12-bit D/A, the controllers designed on "
               "the nominal model. Every controller is tuned here again, by its own protocol:")
        self.w()
        self.w(f"- Budget rule: {st['budget_rule']}, with {st['evaluations_per_gain']} per "
               "gain; the same optimiser (Latin hypercube + Subplex) and seed "
               f"{st['search_seed']} for every controller.")
        self.w(f"- Tuning runs: {st['tuning_scenarios']}; tuning seeds "
               f"{', '.join(str(s) for s in st['tuning_seeds'])} ({st['seed_meaning']}); "
               f"statistic: the {st['statistic']} cost over those runs.")
        self.w(f"- Cost: {st['cost_definition']}; increment limit "
               f"{fmt(st['increment_limit_V'])} V per period, weight "
               f"{fmt(st['increment_weight'])}.")
        self.w(f"- Every number below comes from the fresh seeds "
               f"{', '.join(str(s) for s in st['fresh_seeds'])}, never from a tuning seed; "
               "cells give the mean over the seeds and (min-max). 'Noise-free' reruns the same "
               "seeds with the sensors' white noise off (offsets, latency, A/D and D/A kept): "
               "what remains is the deterministic error.")
        self.w()
        for c in r["controllers"]:
            at_bound = [d["key"] for d in c["searched"]
                        if c["gains"][d["key"]] >= d["upper"] * (1 - 1e-9)
                        or c["gains"][d["key"]] <= d["lower"] * (1 + 1e-9)]
            gains = ", ".join(f"{d['key']} = {fmt(c['gains'][d['key']], 4)}"
                              for d in c["searched"])
            held = f" (held: {', '.join(c['held'])})" if c["held"] else ""
            self.w(f"- {c['label']}: {len(c['searched'])} gains searched{held}, budget "
                   f"{c['budget']}; cost {mm(c['start_cost_m'])} mm at the start gains -> "
                   f"{mm(c['best_cost_m'])} mm; {gains}"
                   + (f"; **at a search bound: {', '.join(at_bound)}**" if at_bound else "")
                   + ".")
        self.w()
        for sc in r["scenarios"]:
            prototype = sc["section"] == "4.2.4"
            table = "Table 3" if prototype else "Table 2"
            tuned = "tuned on" if sc["tuned_on"] else "not in the tuning set"
            self.w(f"### Realistic {sc['section']} ({table} analogue; {tuned})")
            self.w()
            if prototype:
                self.w("| controller | NRMSE (%) | RMSE (mm) | peak abs(e) (mm) | RMSE noise-free "
                       "(mm) | increment RMS (V) | failed runs |")
                self.w("|---|---|---|---|---|---|---|")
            else:
                self.w("| controller | peak abs(e) (mm) | RMSE (mm) | RMSE std (mm) | RMSE "
                       "noise-free (mm) | increment RMS (V) | failed runs |")
                self.w("|---|---|---|---|---|---|---|")
            for row in sc["controllers"]:
                n, f = row["noisy"], row["noise_free"]
                failed = n["failed_runs"] + f["failed_runs"]
                if prototype:
                    self.w(f"| {row['controller']} | {self.spread_text(n['nrmse'], 100)} | "
                           f"{self.spread_text(n['rmse_m'])} | "
                           f"{self.spread_text(n['peak_abs_error_m'])} | "
                           f"{self.spread_text(f['rmse_m'])} | "
                           f"{self.spread_text(n['command_increment_rms_V'], 1)} | {failed} |")
                else:
                    sd = n["rmse_m"]["std"]
                    self.w(f"| {row['controller']} | {self.spread_text(n['peak_abs_error_m'])} | "
                           f"{self.spread_text(n['rmse_m'])} | "
                           f"{fmt(sd * 1e3) if sd is not None else 'fail'} | "
                           f"{self.spread_text(f['rmse_m'])} | "
                           f"{self.spread_text(n['command_increment_rms_V'], 1)} | {failed} |")
            self.w()
            self.w(self.ranking_sentence(sc["controllers"], "rmse_m"))
            self.w()
            parts = []
            for row in sc["controllers"]:
                noisy, clean = row["noisy"]["rmse_m"]["mean"], row["noise_free"]["rmse_m"]["mean"]
                if noisy and clean is not None and noisy > 0 and clean > noisy:
                    # The noise lowers the error: a dead zone or a held state the noise keeps
                    # moving (e.g. ABC's dead-zoned adaptation, docs/controllers.md).
                    parts.append(f"{row['controller']} none: its noise-free RMSE "
                                 f"{mm(clean)} mm exceeds the noisy {mm(noisy)} mm")
                elif noisy and clean is not None and noisy > 0:
                    share = 1.0 - (clean / noisy) ** 2
                    parts.append(f"{row['controller']} {fmt(100 * share, 2)} % "
                                 f"({mm(clean)} of {mm(noisy)} mm is deterministic)")
            if parts:
                self.w("Noise floor: share of the mean square error that the sensor noise adds "
                       "(1 - (RMSE noise-free / RMSE)^2): " + "; ".join(parts) + ".")
                self.w()
            over = [row["controller"] for row in sc["controllers"]
                    if row["noisy"]["command_increment_rms_V"]["mean"] is not None
                    and row["noisy"]["command_increment_rms_V"]["mean"]
                    > st["increment_limit_V"] * 1.05]
            if over:
                self.w(f"Above the increment bound ({fmt(st['increment_limit_V'])} V) by more "
                       f"than 5 % on the fresh seeds: {', '.join(over)}.")
                self.w()

    # --- robust control over the uncertainty set U ------------------------------------------

    def uncertainty_figure(self):
        """ECDFs of every controller's held-out RMSE (after the transient) over U."""
        u = self.m.get("uncertainty")
        if not u:
            return None
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        for c in u["controllers"]:
            values = np.sort([run[2] for run in c["runs"] if run[2] is not None])
            if len(values) == 0:
                continue
            y = np.arange(1, len(values) + 1) / len(values)
            ax.step(values * 1e6, y, where="post", label=c["label"],
                    linewidth=1.6 if c["ours"] else 1.0)
        ax.set_xscale("log")
        ax.set_xlabel("RMSE after the transient (um), held-out runs")
        ax.set_ylabel("fraction of runs")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
        return save(fig, self.dir, "uncertainty_ecdf")

    def uncertainty_section(self):
        u = self.m.get("uncertainty")
        if not u:
            return
        st = u["settings"]
        v = u["verdict"]
        um = lambda x: "n/a" if x is None else f"{1e6 * x:.3g}"
        self.w("## Robust control over the uncertainty set U")
        self.w()
        self.w("U is the campaign file scenarios/campaigns/realistic_uncertainty.toml "
               "(docs/experiments.md, 'Robust control over U'): spool 100-300 rad/s and damping "
               "0.5-1.0, I/O latency 0-2 periods at the actuator (any fraction), seal friction "
               "0-2x, mass 80-140 kg, bulk modulus +-30 %, supply +-10 %, pressure offsets "
               "+-75 kPa, sensor noise 1-2x, random force 0-1000 N, around the realistic 4.2.3.")
        self.w()
        self.w(f"- Tuning: every controller on the same {st['tuning_runs']} draws of U "
               f"({st['tuning_sample']}), {st['budget_rule']} with "
               f"{st['evaluations_per_gain']} per gain, the {st['statistic']} cost "
               f"(increment bound {fmt(st['increment_limit_V'])} V; a run that oscillates costs "
               "as a failed one).")
        self.w(f"- Judged on {st['heldout_rigs']} other draws (held-out rigs) x "
               f"{len(st['heldout_seeds'])} noise seeds "
               f"({', '.join(str(s) for s in st['heldout_seeds'])}); RMSE after "
               f"{fmt(st['transient_s'])} s. A rig's RMSE is the mean over its seeds.")
        self.w(f"- A completed run is oscillating when its command-increment RMS is at least "
               f"{fmt(st['health']['oscillation_increment_V'])} V (a saturated limit cycle "
               f"with {fmt(100 * st['health']['limit_cycle_saturated_fraction'])} % of the "
               "samples at the limit too).")
        self.w()
        self.w("What each controller's design model knows (the same nominal latency and spool "
               "offered to all):")
        self.w()
        for c in u["controllers"]:
            self.w(f"- {c['label']}: " + "; ".join(c["model_parameters_used"]) + ".")
        self.w()
        self.w("| controller | median (um) | p95 (um) | max (um) | median increment RMS (V) | "
               "failed | oscillating | worst run |")
        self.w("|---|---|---|---|---|---|---|---|")
        for c in u["controllers"]:
            h = c["heldout"]
            w = h["worst"]
            self.w(f"| {c['label']} | {um(h['median_rmse_m'])} | {um(h['p95_rmse_m'])} | "
                   f"{um(h['max_rmse_m'])} | {fmt(h['median_increment_rms_V'])} | "
                   f"{h['failed_runs']} | {h['unhealthy_runs']} | rig {w['rig']}, seed "
                   f"{w['seed']} |")
        self.w()
        fig = self.ref("uncertainty_ecdf")
        if fig:
            self.w(f"{fig} shows the empirical CDFs of the held-out RMSE: a curve left of "
                   "another is better at every quantile.")
            self.w()
            self.embed("uncertainty_ecdf", "held-out RMSE over U, one curve per controller")
        ok = lambda good: "met" if good else "**not met**"
        self.w(f"Issue 24's targets for {v['ours']} (rig by rig against the best baseline there):")
        self.w()
        self.w("| criterion | measured | target | |")
        self.w("|---|---|---|---|")
        self.w(f"| worst case / {v['best_worst_case_baseline']}'s worst case | "
               f"{fmt(v['worst_case_ratio'])} | <= 0.5 | {ok(v['worst_case_ratio'] <= 0.5)} |")
        self.w(f"| median / {v['best_median_baseline']}'s median | {fmt(v['median_ratio'])} | "
               f"<= 0.333 | {ok(v['median_ratio'] <= 1 / 3)} |")
        self.w(f"| largest ratio to the best baseline at a rig (rig {v['max_rig']}) | "
               f"{fmt(v['max_rig_ratio'])} | <= 1.2 | {ok(v['max_rig_ratio'] <= 1.2)} |")
        self.w(f"| share of rigs where it is the best | {fmt(100 * v['best_fraction'])} % | "
               f">= 95 % | {ok(v['best_fraction'] >= 0.95)} |")
        self.w(f"| share of rigs with an increment RMS at most the baselines' median there | "
               f"{fmt(100 * v['calm_fraction'])} % | 100 % | {ok(v['calm_fraction'] >= 1.0)} |")
        self.w(f"| runs failed or oscillating | {v['failed_or_oscillating']} | 0 | "
               f"{ok(v['failed_or_oscillating'] == 0)} |")
        self.w()
        self.w("The worst held-out run of each controller, with its rig and the command that "
               "reruns it (the scenario file holds the rig, the noise seed and the tuned gains):")
        self.w()
        for c in u["controllers"]:
            w = c["heldout"]["worst"]
            values = ", ".join(f"{k} = {fmt(x, 4)}" for k, x in w["parameters"].items())
            replay = f"`{w['replay']}`" if w.get("replay") else "(not written)"
            self.w(f"- {c['label']}: {um(w['rmse_m'])} um ({w['status']}, {w['health']}); "
                   f"{values}; {replay}")
        self.w()
        changes = u.get("one_change_at_a_time") or []
        if changes:
            labels = [c["label"] for c in u["controllers"]]
            self.w("One change at a time around U's base, the tuned gains above (mean RMSE after "
                   "the transient over the seeds, um; the latency at the sensors is the side "
                   "no loop can see, docs/controllers.md):")
            self.w()
            self.w("| rig change | " + " | ".join(labels) + " |")
            self.w("|---|" + "---|" * len(labels))
            for row in changes:
                cells = []
                for k, x in enumerate(row["mean_rmse_m"]):
                    note = "" if row["worst_health"][k] == "healthy" else f" ({row['worst_health'][k]})"
                    cells.append(um(x) + note)
                self.w(f"| {row['change']} | " + " | ".join(cells) + " |")
            self.w()

    def freqresp_section(self):
        fr = self.m.get("frequency_response")
        if not fr:
            return
        self.w("## Frequency response")
        self.w()
        self.w(f"Method: {fr['definition']}. Tracking: true position per reference at "
               f"{fmt(100 * fr['tracking_amplitude_fraction'])} % of the half stroke; "
               f"compliance: displacement per external force at "
               f"{fmt(100 * fr['force_amplitude_fraction'])} % of the stall force. The -3 dB "
               "frequency is the first 3 dB drop below the gain at the lowest frequency, the "
               "-90 deg frequency the first phase lag of 90 degrees; the small-signal check is "
               "the largest difference between the nonlinear curve and the linearised loop at "
               "rest up to the -3 dB frequency (a large one says the loop is not linear at this "
               "amplitude: friction, a switching term, adaptation, saturation).")
        self.w()
        for rig in ["paper", "realistic"]:
            sweeps = [w for w in fr["sweeps"] if w["rig"] == rig]
            if not sweeps:
                continue
            self.w(f"### On {FREQRESP_RIGS[rig]}")
            self.w()
            self.w("| controller | gains | -3 dB (Hz) | -90 deg (Hz) | resonance peak (dB) | "
                   "peak compliance (um/kN) | at (Hz) | small-signal check (dB / deg) |")
            self.w("|---|---|---|---|---|---|---|---|")
            for w in sweeps:
                t = w["closed_loop"]["curves"][0]["features"]
                d = w["disturbance"]["curves"][0]["features"]
                lin = w["closed_loop"]["linearised"]
                check = (f"{fmt(lin['max_gain_difference_dB'], 2)} / "
                         f"{fmt(lin['max_phase_difference_deg'], 2)}"
                         if lin["available"] else "n/a: " + lin["reason"])
                peak = (10 ** (d["peak_gain_dB"] / 20) * 1e9
                        if d["peak_gain_dB"] is not None and abs(d["peak_gain_dB"]) < 400 else None)
                self.w(f"| {w['controller']} | {w['gains_source']} | {fmt(t['minus_3dB_Hz'])} | "
                       f"{fmt(t['minus_90deg_Hz'])} | {fmt(t['resonance_peak_dB'], 2)} | "
                       f"{fmt(peak)} | {fmt(d['peak_Hz'])} | {check} |")
            self.w()
            best = max((w for w in sweeps if w["closed_loop"]["curves"][0]["features"]["minus_3dB_Hz"]),
                       key=lambda w: w["closed_loop"]["curves"][0]["features"]["minus_3dB_Hz"],
                       default=None)
            stiff = min((w for w in sweeps if w["disturbance"]["curves"][0]["features"]["peak_gain_dB"]
                         is not None),
                        key=lambda w: w["disturbance"]["curves"][0]["features"]["peak_gain_dB"],
                        default=None)
            parts = []
            if best:
                parts.append(f"the widest tracking bandwidth is {best['controller']}'s "
                             f"({fmt(best['closed_loop']['curves'][0]['features']['minus_3dB_Hz'])} Hz)")
            if stiff:
                parts.append(f"the smallest peak compliance {stiff['controller']}'s")
            figure = self.ref(f"freqresp_{rig}")
            text = f"{figure} shows the curves." if figure else ""
            if parts:
                text = ("On this rig " + " and ".join(parts) + ". " + text).strip()
            if text:
                self.w(text)
                self.w()
            self.embed(f"freqresp_{rig}", f"Tracking and compliance on {FREQRESP_RIGS[rig]}")
            notes = sorted({n for w in sweeps for n in w["closed_loop"]["notes"] + w["disturbance"]["notes"]
                            if not n.startswith("external leakage")})
            if notes:
                self.w("Notes of the sweeps:")
                self.w()
                for n in notes:
                    self.w(f"- {n}")
                self.w()

    def sensitivity_sentence(self, effects):
        """Which effect moves each controller's no-disturbance RMSE most, from the cells."""
        ideal = {k["controller"]: k for k in effects[0]["cells"]
                 if k["scenario"] == TABLE2_SCENARIOS[0]}
        parts = []
        for c in CONTROLLERS:
            best = None
            for e in effects[1:]:
                if e["key"] == "all":  # the combination, not one effect
                    continue
                for k in e["cells"]:
                    b = ideal.get(c)
                    if (k["controller"] != c or k["scenario"] != TABLE2_SCENARIOS[0]
                            or k["status"] != "completed" or b is None or not b["rmse_m"]
                            or k["rmse_m"] is None):
                        continue
                    ratio = k["rmse_m"] / b["rmse_m"]
                    if best is None or abs(math.log(ratio)) > abs(math.log(best[1])):
                        best = (e["key"], ratio)
            if best:
                parts.append(f"{c} by '{best[0]}' (x{best[1]:.2g})")
        return ("The single effect that moves each controller's RMSE most: " + ", ".join(parts)
                + "."
                if parts else "")

def main():
    parser = argparse.ArgumentParser(description="Figures and report.md of `hydrosteer "
                                     "reproduce --out DIR`")
    parser.add_argument("dir")
    parser.add_argument("--hydrosteer-version", default="",
                        help="version of the hydrosteer that ran this (used when metrics.json "
                        "does not record it)")
    parser.add_argument("--commit", default="", help="its git commit (likewise)")
    args = parser.parse_args()
    paper_style()
    Report(args.dir, args.hydrosteer_version, args.commit).write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
