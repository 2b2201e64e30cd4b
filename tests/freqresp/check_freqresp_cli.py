#!/usr/bin/python3
"""`hydrosteer freqresp` end to end (docs/frequency-response.md).

Usage: check_freqresp_cli.py CLI WORK_DIR CASE [RIGDATA_DIR [IDENTIFIED_DIR]]

Cases:
  valve    the issue's command: the Table 1 spool at 5 % and 90 %: -90 deg at w_n = 23.87 Hz and
           -3 dB at 24.08 Hz within 1 % (the analytic second order's, computed here), the 90 %
           curve's change stated in freqresp.json, every output file written, the figure too;
           with plant.valve.spool_velocity_limit_m_per_s = 0.4 the 5 % curve is unchanged and
           the 90 % one lower (more than 3 dB, its -3 dB point more than 25 %)
  rig_log  the rig A train log: H1 with the coherence of each excited bin (>= 0.9 on the lines
           up to 7 Hz); skipped (77) without the log
  rig_identified  the model `identify` fitted to the rig A train log (IDENTIFIED_DIR: the
           RigA.IdentifiedOnTrainReproducesValidWithinTheNoiseCaps test leaves it there, and
           ctest runs that test first, as this case's fixture: one identification for both,
           10 minutes under ASan+UBSan), over the log's H1: within 0.5 dB and 8 degrees on the
           lines with coherence >= 0.9 (at least 5), while the rig file's start values are
           not; skipped (77) without the log
  refused  an unmeasurable request (--to above 0.4 / T) exits 2 and writes nothing
"""
import cmath
import json
import math
import os
import shutil
import subprocess
import sys

SKIP = 77


def analytic(f, wn=150.0, zeta=0.7):
    w = 2 * math.pi * f
    return wn * wn / complex(wn * wn - w * w, 2 * zeta * wn * w)


def db(h):
    return 20 * math.log10(abs(h))


def bisect(fn, a, b):
    for _ in range(200):
        m = 0.5 * (a + b)
        if (fn(a) > 0) == (fn(m) > 0):
            a = m
        else:
            b = m
    return 0.5 * (a + b)


def run(cli, args):
    return subprocess.run([cli, "freqresp", *args], capture_output=True, text=True, timeout=600)


def valve(cli, work):
    out = os.path.join(work, "valve")
    r = run(cli, ["--config", "nominal", "--what", "valve", "--set",
                  "plant.valve.dynamics=second_order", "--amplitude", "0.05", "0.9", "--out", out])
    print(r.stdout)
    if r.returncode != 0:
        return [f"exit {r.returncode}: {r.stderr}"]
    j = json.load(open(os.path.join(out, "freqresp.json")))
    c = j["curves"][0]
    f90 = 150.0 / (2 * math.pi)
    low = db(analytic(c["points"][0]["frequency_Hz"]))
    f3 = bisect(lambda f: db(analytic(f)) - (low - 3.0), 10.0, 50.0)
    got90, got3 = c["features"]["minus_90deg_Hz"], c["features"]["minus_3dB_Hz"]
    print(f"-90 deg {got90:.4f} Hz (analytic {f90:.4f}), -3 dB {got3:.4f} Hz (analytic {f3:.4f})")
    problems = []
    if abs(got90 / f90 - 1) > 0.01:
        problems.append(f"-90 deg at {got90} Hz, not within 1 % of {f90}")
    if abs(got3 / f3 - 1) > 0.01:
        problems.append(f"-3 dB at {got3} Hz, not within 1 % of {f3}")
    effects = j["amplitude_effects"]
    if len(effects) != 1 or effects[0]["max_gain_change_dB"] is None:
        problems.append("freqresp.json does not state the 90 % curve's change")
    for name in ("freqresp.json", "freqresp.csv", "linearised_loop.mat", "linearised_loop.json",
                 "bode.png", "bode.svg"):
        if not os.path.getsize(os.path.join(out, name)):
            problems.append(f"{name} is empty")
    # With a spool velocity limit (0.4 m/s) the 90 % curve is lower, the 5 % one is unchanged,
    # and freqresp.json says by how much.
    limited = os.path.join(work, "valve", "limited")
    r = run(cli, ["--config", "nominal", "--what", "valve", "--set",
                  "plant.valve.dynamics=second_order", "--set",
                  "plant.valve.spool_velocity_limit_m_per_s=0.4", "--amplitude", "0.05", "0.9",
                  "--no-plot", "--out", limited])
    print(r.stdout)
    if r.returncode != 0:
        return problems + [f"limited: exit {r.returncode}: {r.stderr}"]
    k = json.load(open(os.path.join(limited, "freqresp.json")))
    if k["curves"][0]["features"] != c["features"]:
        problems.append("the spool velocity limit changed the 5 % curve")
    e = k["amplitude_effects"][0]
    print(f"limited: 90 % against 5 %: {e['max_gain_change_dB']:.3f} dB, -3 dB "
          f"{e['minus_3dB_shift_percent']:+.1f} %")
    if not (e["max_gain_change_dB"] < -3.0 and e["minus_3dB_shift_percent"] < -25.0):
        problems.append(f"with the limit the 90 % curve is not lower as expected: {e}")
    return problems


def rig_log(cli, work, rigdata):
    log = os.path.join(rigdata or "", "rigA_train.csv")
    if not rigdata or not os.path.exists(log):
        print(f"SKIPPED: no rig A log at {log}")
        return None
    out = os.path.join(work, "rig_log")
    r = run(cli, ["--log", log, "--time-column", "t_s", "--input-column", "reference_m",
                  "--output-column", "position_m", "--no-plot", "--out", out])
    print(r.stdout)
    if r.returncode != 0:
        return [f"exit {r.returncode}: {r.stderr}"]
    if os.path.exists(os.path.join(out, "bode.png")):
        return ["--no-plot drew bode.png"]
    points = json.load(open(os.path.join(out, "freqresp.json")))["curves"][0]["points"]
    low = [p for p in points if p["frequency_Hz"] <= 7.5]
    worst = min(p["coherence"] for p in low)
    print(f"{len(points)} excited bins, {len(low)} up to 7.5 Hz, lowest coherence there {worst:.4f}")
    return [] if low and worst >= 0.9 else [f"coherence {worst} below 0.9 on the lines to 7 Hz"]


# The identified model over the log (issue 25 with issue 23): freqresp.json's model_vs_log at
# the log's lines with coherence >= 0.9. Measured: 6 lines 0.24-41 Hz, 0.19 dB and 6.2 deg with
# the identified model; the rig file's start values (engineering guesses) are 4.1 dB and 13 deg
# off, so the bound below tells a fitted model from an unfitted one.
AGREEMENT_DB, AGREEMENT_DEG, MIN_LINES = 0.5, 8.0, 5


def rig_identified(cli, work, rigdata, identified_dir):
    log = os.path.join(rigdata or "", "rigA_train.csv")
    rig = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "rigs",
                       "hopsan_rigA.toml")
    if not rigdata or not os.path.exists(log):
        print(f"SKIPPED: no rig A log at {log}")
        return None
    identified = os.path.join(identified_dir or "", "identified.toml")
    if not identified_dir or not os.path.exists(identified):
        return [f"no identified model at {identified}: the RigA test writes it (ctest runs it "
                "first, as this case's fixture rig_a_identified)"]
    base = os.path.join(work, "rig_identified")
    agreements = {}
    for name, model in (("identified", identified), ("start values", rig)):
        out = os.path.join(base, name.replace(" ", "_"))
        r = run(cli, ["--log", log, "--time-column", "t_s", "--input-column", "reference_m",
                      "--output-column", "position_m", "--rig", model, "--no-plot", "--out", out])
        print(r.stdout)
        if r.returncode != 0:
            return [f"freqresp --rig {model}: exit {r.returncode}: {r.stderr}"]
        agreements[name] = json.load(open(os.path.join(out, "freqresp.json")))["model_vs_log"]
        print(f"{name}: {agreements[name]}")
    problems = []
    a = agreements["identified"]
    if a["lines"] < MIN_LINES or a["min_coherence"] < 0.9:
        problems.append(f"only {a['lines']} lines compared (coherence >= {a['min_coherence']})")
    if a["max_gain_difference_dB"] > AGREEMENT_DB or a["max_phase_difference_deg"] > AGREEMENT_DEG:
        problems.append(f"the identified model is off the log by {a['max_gain_difference_dB']} dB, "
                        f"{a['max_phase_difference_deg']} deg (bound {AGREEMENT_DB} dB, "
                        f"{AGREEMENT_DEG} deg)")
    b = agreements["start values"]
    if b["max_gain_difference_dB"] <= AGREEMENT_DB and b["max_phase_difference_deg"] <= AGREEMENT_DEG:
        problems.append("the rig file's start values pass the bound too: it tells nothing")
    return problems


def refused(cli, work):
    out = os.path.join(work, "refused")
    r = run(cli, ["--what", "closed-loop", "--to", "450", "--out", out])
    print(r.stderr)
    problems = []
    if r.returncode != 2:
        problems.append(f"exit {r.returncode}, expected 2")
    if "--to 450" not in r.stderr:
        problems.append("the error does not name --to")
    if os.path.exists(out):
        problems.append(f"{out} was created")
    return problems


def main():
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    cli, work, case = sys.argv[1], sys.argv[2], sys.argv[3]
    rigdata = sys.argv[4] if len(sys.argv) > 4 else None
    identified_dir = sys.argv[5] if len(sys.argv) > 5 else None
    os.makedirs(work, exist_ok=True)
    # Only this case's folder: ctest -j runs the cases at once in the same work directory.
    shutil.rmtree(os.path.join(work, case), ignore_errors=True)
    problems = {"valve": lambda: valve(cli, work), "rig_log": lambda: rig_log(cli, work, rigdata),
                "rig_identified": lambda: rig_identified(cli, work, rigdata, identified_dir),
                "refused": lambda: refused(cli, work)}[case]()
    if problems is None:
        return SKIP
    for p in problems:
        print("FAIL: " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
