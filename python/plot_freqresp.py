#!/usr/bin/python3
"""Draws the Bode figure of `hydrosteer freqresp` (and of a step test).

  plot_freqresp.py bode --out DIR FILE...   DIR/bode.png and DIR/bode.svg from freqresp.json files
  plot_freqresp.py step --out DIR FILE      DIR/step.png and DIR/step.svg from a step.json

Bode: magnitude in dB and phase in degrees against frequency in Hz (log axis), one curve per
amplitude, controller or file; the linearised loop dashed; each curve's -3 dB point (a circle)
and -90 degree point (a diamond) marked; a coherence panel when a curve has coherence (an
estimate from a rig log); the amplitude effect (how much a larger amplitude lowers the response)
stated under the axes. Every number drawn is freqresp.json's, nothing is recomputed here.

Run with Debian's interpreter: /usr/bin/python3 python/plot_freqresp.py ...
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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import InputError, save_atomically, style  # noqa: E402

EXIT_INVALID_INPUT = 2
OUTSIDE_RIGHT = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: not a readable freqresp.json ({error})") from error
    if data.get("format") != "hydrosteer-freqresp-1":
        raise InputError(f"{path}: not a freqresp.json (format {data.get('format')!r})")
    return data


def finite(value):
    return value is not None and isinstance(value, (int, float)) and math.isfinite(value)


def curves_of(data, prefix):
    """(label, curve) of a file's measured curves and its linearised one."""
    out = [(f"{prefix}{c['label']}", c) for c in data.get("curves", [])]
    linear = data.get("linearised", {})
    if linear.get("available") and "curve" in linear:
        out.append((f"{prefix}{linear['curve']['label']}", linear["curve"]))
    return out


def draw_curve(axes, label, curve, colour):
    points = [p for p in curve["points"] if finite(p.get("gain_dB")) and finite(p.get("phase_deg"))]
    if not points:
        return
    f = [p["frequency_Hz"] for p in points]
    style_kw = {"linestyle": "--" if curve.get("linearised") else "-", "color": colour}
    if any(finite(p.get("coherence")) for p in points):  # measured: the bins themselves
        style_kw.update(marker=".", markersize=3, linewidth=0.5)
    magnitude, phase = axes[0], axes[1]
    magnitude.semilogx(f, [p["gain_dB"] for p in points], label=label, **style_kw)
    phase.semilogx(f, [p["phase_deg"] for p in points], **style_kw)
    features = curve.get("features", {})
    low = features.get("low_frequency_gain_dB")
    f3 = features.get("minus_3dB_Hz")
    if finite(f3) and finite(low):
        magnitude.plot([f3], [low - 3.0], "o", color=colour, markersize=4, fillstyle="none")
    f90 = features.get("minus_90deg_Hz")
    if finite(f90):
        phase.plot([f90], [-90.0], "D", color=colour, markersize=4, fillstyle="none")
    if len(axes) > 2:
        coherent = [(p["frequency_Hz"], p["coherence"]) for p in points if finite(p.get("coherence"))]
        if coherent:
            axes[2].semilogx([c[0] for c in coherent], [c[1] for c in coherent], ".",
                             color=colour, markersize=2)


def feature_lines(data, prefix):
    lines = []
    for label, curve in curves_of(data, prefix):
        f = curve.get("features", {})
        parts = []
        if finite(f.get("minus_3dB_Hz")):
            parts.append(f"-3 dB at {f['minus_3dB_Hz']:.4g} Hz")
        if finite(f.get("minus_90deg_Hz")):
            parts.append(f"-90 deg at {f['minus_90deg_Hz']:.4g} Hz")
        if finite(f.get("resonance_peak_dB")) and f["resonance_peak_dB"] > 0.05:
            parts.append(f"peak +{f['resonance_peak_dB']:.3g} dB at {f['peak_Hz']:.4g} Hz")
        if parts:
            lines.append(f"{label}: " + ", ".join(parts))
    for e in data.get("amplitude_effects", []):
        text = f"{prefix}{e['label']} against the smallest amplitude: largest gain change " \
               f"{e['max_gain_change_dB']:+.3g} dB"
        if finite(e.get("minus_3dB_shift_percent")):
            text += f", -3 dB frequency {e['minus_3dB_shift_percent']:+.3g} %"
        if finite(e.get("minus_90deg_shift_percent")):
            text += f", -90 deg frequency {e['minus_90deg_shift_percent']:+.3g} %"
        lines.append(text)
    linear = data.get("linearised", {})
    if linear.get("available") and finite(linear.get("max_gain_difference_dB")):
        lines.append(f"{prefix}nonlinear (smallest amplitude) vs linearised up to its -3 dB "
                     f"frequency: {linear['max_gain_difference_dB']:.3g} dB, "
                     f"{linear['max_phase_difference_deg']:.3g} deg")
    agreement = data.get("model_vs_log")
    if agreement and agreement.get("lines"):
        lines.append(f"{prefix}model over the log on its {agreement['lines']} lines with coherence "
                     f">= {agreement['min_coherence']:g} ({agreement['from_Hz']:.3g}-"
                     f"{agreement['to_Hz']:.3g} Hz): largest difference "
                     f"{agreement['max_gain_difference_dB']:.3g} dB, "
                     f"{agreement['max_phase_difference_deg']:.3g} deg")
    return lines


def bode(files, out_dir, title=None):
    datas = [load(f) for f in files]
    has_coherence = any(finite(p.get("coherence")) for d in datas for _, c in curves_of(d, "")
                        for p in c["points"])
    rows = 3 if has_coherence else 2
    fig, axes = plt.subplots(rows, 1, figsize=(7.0, 2.2 * rows + 0.4), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    notes = []
    k = 0
    for path, data in zip(files, datas):
        prefix = "" if len(files) == 1 else f"{data.get('scenario', os.path.basename(path))}: "
        for label, curve in curves_of(data, prefix):
            draw_curve(axes, label, curve, colours[k % len(colours)])
            k += 1
        notes += feature_lines(data, prefix)
    first = datas[0]
    axes[0].set_ylabel("gain, dB")
    notes.insert(0, f"0 dB = {first.get('zero_dB_is', '?')} ({first.get('zero_dB_gain', '?'):.4g} "
                    f"{first.get('gain_unit', '')}); amplitudes are fractions of the rated "
                    f"{first['input']['name']} ({first['input']['rated']:.4g} {first['input']['unit']})")
    axes[1].set_ylabel("phase, deg")
    axes[1].axhline(-90.0, color="0.6", linewidth=0.5)
    if has_coherence:
        axes[2].set_ylabel("coherence")
        axes[2].set_ylim(0.0, 1.05)
    axes[-1].set_xlabel("frequency, Hz")
    axes[-1].xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda x, _: f"{x:g}"))
    what = first.get("what", "?")
    axes[0].set_title(title or f"{what}: {first['output']['name']} per {first['input']['name']} "
                               f"({first.get('scenario', '')}, {first.get('controller', '')})")
    axes[0].plot([], [], "o", color="0.3", fillstyle="none", markersize=4, label="-3 dB point")
    axes[1].plot([], [], "D", color="0.3", fillstyle="none", markersize=4, label="-90 deg point")
    axes[0].legend(**OUTSIDE_RIGHT)
    axes[1].legend(**OUTSIDE_RIGHT)
    if notes:
        fig.text(0.0, -0.01, "\n".join(notes), ha="left", va="top", fontsize=6.5)
    os.makedirs(out_dir, exist_ok=True)
    paths = [os.path.join(out_dir, "bode.png"), os.path.join(out_dir, "bode.svg")]
    save_atomically(fig, paths)
    for p in paths:
        print(f"wrote {p}")


def step(file, out_dir):
    try:
        with open(file, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as error:
        raise InputError(f"{file}: not a readable step.json ({error})") from error
    fig, ax = plt.subplots(1, 1, figsize=(7.0, 3.0))
    for run in data.get("runs", []):
        t = run["time_s"]
        line, = ax.plot(t, [1e3 * y for y in run["position_m"]], label=run["label"])
        m = run.get("metrics", {})
        if finite(m.get("settling_time_s")):
            ax.axvline(data["reference"]["start_s"] + m["settling_time_s"], color=line.get_color(),
                       linewidth=0.5, linestyle=":")
    if data.get("runs"):
        r = data["runs"][0]
        ax.plot(r["time_s"], [1e3 * y for y in r["reference_m"]], color="0.4", linewidth=0.6,
                linestyle="--", label="reference")
    ax.set_xlabel("time, s")
    ax.set_ylabel("position, mm")
    ax.set_title(f"step response ({data.get('scenario', '')})")
    ax.legend(**OUTSIDE_RIGHT)
    lines = []

    def number(m, key, scale=1.0):
        value = m.get(key)
        return scale * value if finite(value) else float("nan")

    for run in data.get("runs", []):
        m = run.get("metrics", {})
        lines.append(f"{run['label']}: rise {number(m, 'rise_time_s', 1e3):.4g} ms, "
                     f"overshoot {number(m, 'overshoot_percent'):.3g} %, settling (2 %) "
                     f"{number(m, 'settling_time_s', 1e3):.4g} ms, steady-state error "
                     f"{number(m, 'steady_state_error_m', 1e6):.3g} um"
                     + ("" if m.get("settled", True) else " (not settled within the run)"))
    fig.text(0.0, -0.02, "\n".join(lines), ha="left", va="top", fontsize=6.5)
    os.makedirs(out_dir, exist_ok=True)
    paths = [os.path.join(out_dir, "step.png"), os.path.join(out_dir, "step.svg")]
    save_atomically(fig, paths)
    for p in paths:
        print(f"wrote {p}")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bode")
    b.add_argument("--out", required=True)
    b.add_argument("--title")
    b.add_argument("files", nargs="+")
    s = sub.add_parser("step")
    s.add_argument("--out", required=True)
    s.add_argument("file")
    args = parser.parse_args(argv)
    style()
    try:
        if args.command == "bode":
            bode(args.files, args.out, args.title)
        else:
            step(args.file, args.out)
    except InputError as error:
        print(f"hydrosteer freqresp: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
