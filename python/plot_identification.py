#!/usr/bin/python3
"""Figures of `hydrosteer identify` and `hydrosteer identify validate` output directories.

  plot_identification.py fit DIR         DIR/fit.png and DIR/fit.svg from DIR/fit.csv and
                                         DIR/identification.json
  plot_identification.py validation DIR  DIR/validation.png and DIR/validation.svg from
                                         DIR/validation.csv and DIR/validation.json

Each figure shows, over time, the measured and the simulated (the model's replay of the log's
experiment) tracking error, chamber pressures and load pressure, and below each the residual
(measured minus simulated), with the fit percentages and noise caps the JSON file holds in the
panel titles: nothing is recomputed here but the differences drawn.

Exit codes as the CLI's: 0 ok, 2 invalid input (missing or unreadable files). Figures are
written to a temporary name and renamed, so a failed call leaves no partial file. Run with
Debian's interpreter: /usr/bin/python3 (numpy, matplotlib).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

EXIT_INVALID_INPUT = 2
KINDS = {"fit": ("fit.csv", "identification.json"),
         "validation": ("validation.csv", "validation.json")}


class InputError(Exception):
    """A problem with the user's data: reported on one line, exit code 2."""


def load(directory, kind):
    data_name, doc_name = KINDS[kind]
    data_path = os.path.join(directory, data_name)
    doc_path = os.path.join(directory, doc_name)
    try:
        data = np.genfromtxt(data_path, delimiter=",", names=True)
        with open(doc_path) as f:
            doc = json.load(f)
    except (OSError, ValueError) as error:
        raise InputError(f"{directory}: cannot read {data_name} and {doc_name} ({error})") from error
    if data.size < 2:
        raise InputError(f"{data_path}: fewer than two rows")
    signals = doc["fit"]["signals"] if kind == "fit" else doc["signals"]
    return data, doc, signals


def title(name, signals):
    fit = signals.get(name)
    if fit is None:
        return name.replace("_", " ")
    return (f"{name.replace('_', ' ')}: fit {fit['fit_percent']:.2f} % "
            f"(noise cap {fit['noise_cap_percent']:.2f} %, {fit['fraction_of_cap']:.3f} of it)")


def draw(directory, kind):
    data, doc, signals = load(directory, kind)
    t = data["time_s"]
    panels = [("tracking_error", "mm", 1e3,
               data["reference_m"] - data["position_m"],
               data["reference_m"] - data["simulated_position_m"])]
    names = data.dtype.names
    if "pressure1_Pa" in names:
        panels += [
            ("pressure1", "MPa", 1e-6, data["pressure1_Pa"], data["simulated_pressure1_Pa"]),
            ("pressure2", "MPa", 1e-6, data["pressure2_Pa"], data["simulated_pressure2_Pa"]),
            ("load_pressure", "MPa", 1e-6, data["pressure1_Pa"] - data["pressure2_Pa"],
             data["simulated_pressure1_Pa"] - data["simulated_pressure2_Pa"]),
        ]
    if np.all(np.isnan(data["reference_m"])):  # no reference column: position instead
        panels[0] = ("position", "mm", 1e3, data["position_m"], data["simulated_position_m"])
    fig, axes = plt.subplots(2 * len(panels), 1, figsize=(11, 3.0 * len(panels) + 1.0),
                             sharex=True, gridspec_kw={"height_ratios": [3, 1] * len(panels)})
    for i, (name, unit, scale, measured, simulated) in enumerate(panels):
        top, bottom = axes[2 * i], axes[2 * i + 1]
        top.plot(t, scale * measured, lw=0.6, color="0.45", label="measured")
        top.plot(t, scale * simulated, lw=0.9, color="C0", label="simulated (model's replay)")
        top.set_ylabel(unit)
        top.set_title(title(name, signals), fontsize=9, loc="left")
        top.legend(loc="upper right", fontsize=7)
        bottom.plot(t, scale * (measured - simulated), lw=0.5, color="C3")
        bottom.set_ylabel(f"resid. {unit}", fontsize=8)
        bottom.axhline(0.0, color="0.6", lw=0.5)
    axes[-1].set_xlabel("time (s)")
    which = "identification on" if kind == "fit" else "validation on"
    fig.suptitle(f"hydrosteer {which} {os.path.basename(doc['log'])} "
                 f"({doc['fit']['replay'] if kind == 'fit' else doc['replay']} replay)",
                 fontsize=10)
    fig.tight_layout()
    for extension in ("png", "svg"):
        final = os.path.join(directory, f"{kind}.{extension}")
        temporary = os.path.join(directory, f".{kind}.{extension}.tmp")
        fig.savefig(temporary, dpi=120, format=extension)
        os.replace(temporary, final)
        print(f"wrote      {final}")
    plt.close(fig)


def main(argv):
    if len(argv) != 3 or argv[1] not in KINDS:
        print("usage: plot_identification.py fit|validation DIR", file=sys.stderr)
        return EXIT_INVALID_INPUT
    try:
        draw(argv[2], argv[1])
    except InputError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
