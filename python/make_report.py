#!/usr/bin/python3
"""Draws the figures and writes report.md for `hydrosteer reproduce --out DIR`.

Reads DIR/metrics.json (every number of the reproduction) and the traces under DIR/traces,
writes DIR/figures/*.png and *.svg and DIR/report.md. All statements in the report about
agreement with the paper are computed here from the numbers; none is fixed text.

Run with Debian's interpreter: /usr/bin/python3 python/make_report.py DIR
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.io  # noqa: E402

CONTROLLERS = ["PID", "ABC", "ABSMC-DO"]
# Tables and statements use the metrics after the transient window (the start from rest on a
# moving reference), the window the tuning cost uses too; metrics.json also has the whole run.
WINDOW = "after_transient"
COLOURS = {"PID": "#1f77b4", "ABC": "#2ca02c", "ABSMC-DO": "#d62728"}
STYLES = {"PID": "-", "ABC": "--", "ABSMC-DO": "-."}
TABLE2_SCENARIOS = [
    "paper_4_2_1_no_disturbance",
    "paper_4_2_2_uncertain_parameters",
    "paper_4_2_3_external_disturbance",
]
PROTOTYPE = "paper_4_2_4_prototype"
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
    def __init__(self, out_dir):
        self.dir = out_dir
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
        axes[0].legend(ncol=4, loc="lower left", frameon=True, framealpha=0.9, edgecolor="none")
        axes[1].set_ylabel("tracking error $x_p - r$ (mm)")
        axes[1].set_xlabel("time (s)")
        axes[1].legend(ncol=3, loc="lower right", frameon=True, framealpha=0.9,
                       edgecolor="none")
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
        axes[0].legend(ncol=4, loc="lower left", frameon=True, framealpha=0.9, edgecolor="none")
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
        ax.legend(ncol=3, loc="upper left")
        return save(fig, self.dir, "fig_sensitivity")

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
        ax.legend()
        return save(fig, self.dir, "fig_tuning_convergence")

    # --- text ---------------------------------------------------------------------------------

    def table2(self, source="tuned"):
        paper = self.m["paper"]["table2"]
        self.w("| controller | " + " | ".join(
            f"{SCENARIO_TITLES[s]}: peak / RMSE (mm), sim" for s in TABLE2_SCENARIOS)
            + " | " + " | ".join(f"{SCENARIO_TITLES[s]}: paper" for s in TABLE2_SCENARIOS) + " |")
        self.w("|---" * 7 + "|")
        for i, c in enumerate(CONTROLLERS):
            sim_cells = []
            for s in TABLE2_SCENARIOS:
                r = self.run(s, c, source)
                if r is None:
                    sim_cells.append("n/a")
                elif r["status"] != "completed":
                    sim_cells.append(f"failed ({r['status']} at {fmt(r['stop_time_s'])} s)")
                else:
                    w = r[WINDOW]
                    sim_cells.append(f"{mm(w['peak_abs_error_m'])} / {mm(w['rmse_m'])}")
            paper_cells = [f"{mm(p['peak_abs_error_m'])} / {mm(p['rmse_m'])}"
                           for p in paper[i]["scenarios"]]
            self.w(f"| {c} | " + " | ".join(sim_cells) + " | " + " | ".join(paper_cells) + " |")

    def ranking_statements(self, source="tuned"):
        """Where the simulation agrees with the paper's ranking, computed from the RMSEs."""
        statements = []
        agree_best = agree_worst = 0
        total = 0
        for s in TABLE2_SCENARIOS + [PROTOTYPE]:
            rmse = {}
            for c in CONTROLLERS:
                r = self.run(s, c, source)
                ok = r is not None and r["status"] == "completed"
                rmse[c] = r[WINDOW]["rmse_m"] if ok else math.inf
            order = sorted(CONTROLLERS, key=lambda c: rmse[c])
            total += 1
            best_ok = order[0] == "ABSMC-DO"
            worst_ok = order[-1] == "PID"
            agree_best += best_ok
            agree_worst += worst_ok
            ranking = " < ".join(f"{c} ({mm(rmse[c])} mm)" for c in order)
            verdict = ("agrees with the paper (ABSMC-DO best, PID worst)" if best_ok and worst_ok
                       else "differs from the paper: " + ", ".join(
                           x for x in [None if best_ok else f"best is {order[0]}, not ABSMC-DO",
                                       None if worst_ok else f"worst is {order[-1]}, not PID"]
                           if x))
            statements.append(f"- {SCENARIO_TITLES[s]}: RMSE ranking {ranking}; {verdict}.")
        return statements, agree_best, agree_worst, total

    def magnitude_statements(self, source="tuned"):
        paper = self.m["paper"]["table2"]
        ratios = []
        lines = []
        for i, c in enumerate(CONTROLLERS):
            cells = []
            for j, s in enumerate(TABLE2_SCENARIOS):
                r = self.run(s, c, source)
                if r is None or r["status"] != "completed":
                    cells.append(f"{SCENARIO_TITLES[s]} failed")
                    continue
                ratio = r[WINDOW]["rmse_m"] / paper[i]["scenarios"][j]["rmse_m"]
                ratios.append(ratio)
                cells.append(f"{SCENARIO_TITLES[s]} x{ratio:.2g}")
            lines.append(f"- {c}: simulated RMSE / paper RMSE: " + ", ".join(cells) + ".")
        return lines, ratios

    def write(self):
        m = self.m
        settings = m["settings"]
        fig6 = self.error_figure("paper_4_2_1_no_disturbance", "fig6_tracking_errors_no_disturbance",
                                 "Tracking, no disturbance (cf. paper Fig. 6)")
        fig7 = self.abc_estimates_figure()
        fig8 = self.error_figure("paper_4_2_2_uncertain_parameters",
                                 "fig8_tracking_errors_uncertain_parameters",
                                 "Tracking with +20 kg, gains unchanged (cf. paper Fig. 8)")
        fig9 = self.error_figure("paper_4_2_3_external_disturbance",
                                 "fig9_tracking_errors_external_disturbance",
                                 "Tracking with a 1000 N random force on [1.5, 4.5) s "
                                 "(shaded; cf. paper Fig. 9)", force_window=(1.5, 4.5))
        fig11 = self.prototype_figure()
        fig_do = self.observer_figure()
        fig_sens = self.sensitivity_figure()
        fig_tune = self.tuning_figure()

        self.w("# hydrosteer: reproduction of Ji & Liu (2021), Section 4")
        self.w()
        self.w("Generated by `hydrosteer reproduce` from `metrics.json` in this directory; "
               "docs/experiments.md explains the protocol. Every number and every statement of "
               "agreement below is computed from the simulation's output.")
        self.w()
        if settings["quick"]:
            self.w("**Quick run (`--quick`): 2 s runs and a tiny tuning budget. The numbers are a "
                   "smoke test, not a reproduction.**")
            self.w()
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
               f"{mm(pf['max_amplitude_at_1Hz_m'])} mm.")
        for line in pf["findings"]:
            self.w(f"    - {line}")
        s0 = m["scenarios"][0]["feasibility"]
        self.w()
        self.w(f"The reference used instead (a seeded multi-sine, 0.2-1.0 Hz, peak "
               f"{mm(s0['peak_position_m'])} mm = Table 3's max signal) is "
               f"{'feasible' if s0['feasible'] else '**infeasible**'}: valve utilisation "
               f"{fmt(s0['valve_utilisation'])}, peak velocity "
               f"{fmt(s0['peak_velocity_m_per_s'])} m/s.")
        for line in s0["findings"]:
            self.w(f"    - {line}")
        self.w()

        self.w("## Table 2 analogue (tuned gains)")
        self.w()
        self.table2("tuned")
        self.w()
        self.w("The same with the paper's printed gains (PID's printed gains have no units; "
               "taken literally in SI they leave the loop almost open):")
        self.w()
        self.table2("paper")
        self.w()
        statements, best, worst, total = self.ranking_statements("tuned")
        self.w("### Ranking")
        self.w()
        self.w(f"ABSMC-DO has the smallest RMSE in {best} of {total} scenarios and PID the largest "
               f"in {worst} of {total} (the paper: ABSMC-DO best and PID worst in all four).")
        self.w()
        for s in statements:
            self.w(s)
        self.w()
        self.w("### Magnitudes")
        self.w()
        lines, ratios = self.magnitude_statements("tuned")
        if ratios:
            g = math.exp(sum(math.log(r) for r in ratios if r > 0) / max(1, len(ratios)))
            self.w(f"Geometric mean of simulated / paper RMSE over the Table 2 cells: {g:.2g} "
                   f"({'the simulation is more accurate than the rig' if g < 1 else 'the simulation is less accurate than the rig'}"
                   f"; distance to Table 2 = {fmt(m['sensitivity']['main_distance_to_table2'])}, "
                   "the RMS of ln(sim/paper)).")
        self.w()
        for line in lines:
            self.w(line)
        self.w()

        self.w("## Table 3 analogue (prototype test, tuned gains)")
        self.w()
        self.w("| controller | max signal (m), sim | RMSE (mm), sim | NRMSE, sim | RMSE (mm), paper "
               "| NRMSE, paper |")
        self.w("|---|---|---|---|---|---|")
        for i, c in enumerate(CONTROLLERS):
            r = self.run(PROTOTYPE, c)
            p = m["paper"]["table3"][i]
            if r is None or r["status"] != "completed":
                self.w(f"| {c} | failed | | | {mm(p['rmse_m'])} | {100 * p['nrmse']:.2f} % |")
                continue
            w = r[WINDOW]
            self.w(f"| {c} | {w['max_abs_reference_m']:.4f} | {mm(w['rmse_m'])} | "
                   f"{100 * w['nrmse']:.2f} % | {mm(p['rmse_m'])} | {100 * p['nrmse']:.2f} % |")
        self.w()
        self.w("NRMSE = RMSE / max|r| (eq. 36 corrected: the printed square root also covers the "
               "division, which would not give Table 3's percentages).")
        self.w()

        self.w("## Figures")
        self.w()
        for title, path in [("Fig. 6 analogue: tracking errors, no disturbance", fig6),
                            ("Fig. 7 analogue: ABC parameter estimates", fig7),
                            ("Fig. 8 analogue: tracking errors with +20 kg", fig8),
                            ("Fig. 9 analogue: tracking errors with the external force", fig9),
                            ("Fig. 11 analogue: prototype test", fig11),
                            ("ABSMC-DO observer estimate z2 against the true compound "
                             "disturbance D = x3' - f0(x) - g0(x) u", fig_do),
                            ("Equal-budget tuning", fig_tune),
                            ("Sensitivity study", fig_sens)]:
            if path:
                self.w(f"**{title}**")
                self.w()
                self.w(f"![{title}]({path})")
                self.w()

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
        self.w("Settling: the time after which the signal stays within 5 % of its range around "
               "its mean over the last 0.5 s.")
        self.w()
        self.w("Stability certificate of the ABSMC-DO gains (paper Section 3.3 corrected: Q of "
               "eq. 33 with c1^2, c2^2; condition (30) with k3; the switching gain must exceed "
               "the observer's steady error bound for the measured bound on |D'|):")
        self.w()
        self.w("| scenario | gains | eig(Q) | cond. (30) | rho = bound on abs(D') (m/s^4) | "
               "observer bound on abs(z2 - D) | eps | largest rho eps covers | passes |")
        self.w("|---|---|---|---|---|---|---|---|---|")
        for r in m["runs"]:
            c = r.get("certificate")
            if not c:
                continue
            eig = ", ".join(fmt(e, 4) for e in c["eigenvalues"])
            self.w(f"| {SCENARIO_TITLES[r['scenario']]} | {r['gains_source']} | {eig} | "
                   f"{fmt(c['condition30'], 4)} | {fmt(c['disturbance_rate_bound_m_per_s4'])} | "
                   f"{fmt(c['observer_error_bound_m_per_s3'])} | "
                   f"{fmt(c['switching_gain_m_per_s3'])} | "
                   f"{fmt(c['max_covered_disturbance_rate_m_per_s4'])} | "
                   f"{'yes' if c['passes'] else 'no'} |")
        self.w()
        self.w("Q > 0 and condition (30) are properties of the gains alone; the robustness "
               "condition eps > abs(z2 - D) also needs a bound rho on abs(D'), here the 99th "
               "percentile of the true D's rate along each run. 'largest rho eps covers' is the "
               "rate bound for which the configured eps would still suffice.")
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
        # How much each disturbance raises the error, simulated against printed.
        paper = m["paper"]["table2"]
        for i, c in enumerate(CONTROLLERS):
            base = self.run(TABLE2_SCENARIOS[0], c)
            if base is None or base["status"] != "completed":
                continue
            parts = []
            for j in (1, 2):
                r = self.run(TABLE2_SCENARIOS[j], c)
                if r is None or r["status"] != "completed":
                    continue
                sim_growth = r[WINDOW]["rmse_m"] / base[WINDOW]["rmse_m"]
                paper_growth = (paper[i]["scenarios"][j]["rmse_m"]
                                / paper[i]["scenarios"][0]["rmse_m"])
                parts.append(f"{SCENARIO_TITLES[TABLE2_SCENARIOS[j]]} x{sim_growth:.2f} "
                             f"(paper x{paper_growth:.2f})")
            self.w(f"- {c}: RMSE growth over no disturbance: " + ", ".join(parts) + ".")
        s0 = m["scenarios"][0]
        wh = s0["feasibility"]["hydraulic_natural_frequency_rad_per_s"]
        if wh:
            stiffness = s0["true_mass_kg"] * wh ** 2
            self.w(f"- The simulated cylinder's oil column is stiff: m omega_h^2 = "
                   f"{stiffness:.3g} N/m (omega_h = {wh:.0f} rad/s), so a 1000 N force "
                   f"compresses it by only {1e6 * 1000.0 / stiffness:.0f} um before any "
                   f"control acts, and 20 kg more mass lowers omega_h by "
                   f"{100 * (1 - math.sqrt(100 / 120)):.0f} %. The paper's much larger growth "
                   "under both disturbances points to a softer or slower rig than Table 1 "
                   "describes (entrained air, hoses, valve bandwidth, a lower control rate), "
                   "which the sensitivity study probes.")
        self.w(f"- The paper's errors are larger than the simulation's wherever the ratios above "
               f"are below 1; the sensitivity study shows which unmodelled effects close the gap "
               f"(the distance column), and the effect closest to Table 2 is "
               f"'{ranked[0]['key']}'.")
        self.w("- The paper's reference (0.1 m at 1 Hz) is not followable by its valve; the "
               "reference here is a feasible stand-in, so magnitudes compare only roughly.")
        self.w("- The prototype disturbance is synthesised (the paper's ground-test record is not "
               "published); Table 3 compares a different load history.")
        self.w("- The paper's PID gains have no units and its tuning budget is unknown; here "
               "every controller gets the same optimiser and budget.")
        self.w()
        with open(os.path.join(self.dir, "report.md"), "w") as f:
            f.write("\n".join(self.lines) + "\n")


def main():
    if len(sys.argv) != 2:
        print("usage: make_report.py DIR", file=sys.stderr)
        return 2
    paper_style()
    Report(sys.argv[1]).write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
