#!/usr/bin/python3
"""Coverage of identify's 95 % intervals on hydrosteer's own plant, where the truth is known
(issue 23; docs/identification.md, "Coverage").

For each draw i of N (seeded): every parameter of rigs/realistic_rig.toml's [identify.free]
whose nominal value is not zero is drawn uniformly within +-30 % of nominal (static friction
kept at least the Coulomb friction), the latency is 0, 0.5, 1 or 2 periods in turn (every
sensor's delay_s). The experiment is the one `hydrosteer excite` designs from the rig file's
nominal model (as for a real rig, whose truth the design cannot know): `hydrosteer simulate`
runs it on the drawn rig (sensor seed i) and logs it, `hydrosteer identify` estimates the
parameters from that log with the rig file's nominal values as the start, and
`identify validate` replays a fresh log of the same drawn rig (another sensor seed and another
excitation: excite's seed 2) on the identified model. Prints, per parameter, how many of the draws' 95 %
intervals hold the truth (draws where the parameter ended at a bound or was reported
inseparable are counted apart), the latency error, and the validation fits as fractions of
their noise caps; writes everything to OUT/coverage.json.

  scripts/identify_coverage.py --cli build/bin/hydrosteer --out out/coverage [--draws 20]
"""
import argparse
import json
import os
import pathlib
import random
import subprocess
import sys
import time

SOURCE = pathlib.Path(__file__).resolve().parent.parent
RIG = SOURCE / "rigs" / "realistic_rig.toml"
LATENCIES = (0.0, 0.5, 1.0, 2.0)
SPREAD = 0.3


def run(cli, *args):
    done = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    if done.returncode not in (0,):
        sys.stderr.write(done.stdout + done.stderr)
        raise SystemExit(f"{' '.join(map(str, args[:2]))} failed with exit {done.returncode}")
    return done


def nominal_values(cli, out):
    """The realistic rig's resolved values of the free keys (identify's own report of its start
    values: a fit of one iteration would cost as much; simulate's summary.json holds the
    resolved scenario)."""
    d = out / "nominal"
    run(cli, "simulate", "--config", RIG, "--out", d, "--trace", "none",
        "--set", "simulation.duration_s=0.01")
    summary = json.loads((d / "summary.json").read_text())
    return summary["settings"]


def lookup(tree, key):
    node = tree
    for part in key.split("."):
        node = node[part]
    return node


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cli", required=True)
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--draws", type=int, default=20)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--duration", type=float, default=10.0, help="experiment length, s")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenario = nominal_values(args.cli, args.out)
    free_keys = [line.split("=")[0].strip() for line in RIG.read_text().split("\n[identify.free]")[-1]
                 .splitlines() if "=" in line and not line.lstrip().startswith("#")]
    drawn_keys = [k for k in free_keys if k != "latency_periods" and lookup(scenario, k) != 0.0]
    period = lookup(scenario, "simulation.control_period_s")
    experiments = {}
    for name, seed in (("train", 1), ("fresh", 2)):
        experiments[name] = args.out / "excite" / f"{name}.toml"
        run(args.cli, "excite", "--rig", RIG, "--duration", args.duration, "--seed", seed,
            "--out", experiments[name])
    draws = []
    for i in range(args.draws):
        rng = random.Random(1000 + i)
        truth = {k: lookup(scenario, k) * (1.0 + rng.uniform(-SPREAD, SPREAD)) for k in drawn_keys}
        if "plant.load.static_friction_N" in truth and "plant.load.coulomb_friction_N" in truth:
            truth["plant.load.static_friction_N"] = max(truth["plant.load.static_friction_N"],
                                                        truth["plant.load.coulomb_friction_N"])
        latency = LATENCIES[i % len(LATENCIES)]
        sets = [f"{k}={v!r}" for k, v in truth.items()]
        for channel in ("position", "pressure1", "pressure2"):
            sets += [f"sensors.{channel}.delay_samples=0",
                     f"sensors.{channel}.delay_s={latency * period!r}"]
        d = args.out / f"draw{i:02d}"
        common = [x for s in sets for x in ("--set", s)]
        run(args.cli, "simulate", "--config", experiments["train"], "--out", d / "log", "--trace",
            "csv", "--set", f"sensors.seed={i + 1}", *common)
        run(args.cli, "simulate", "--config", experiments["fresh"], "--out", d / "fresh",
            "--trace", "csv", "--set", f"sensors.seed={i + 101}", *common)
        began = time.monotonic()
        run(args.cli, "identify", "--log", d / "log" / "trace.csv", "--rig", experiments["train"],
            "--out", d / "id", "--threads", args.threads, "--no-figures")
        seconds = time.monotonic() - began
        doc = json.loads((d / "id" / "identification.json").read_text())
        run(args.cli, "identify", "validate", "--model", d / "id" / "identified.toml",
            "--log", d / "fresh" / "trace.csv", "--out", d / "val", "--no-figures")
        val = json.loads((d / "val" / "validation.json").read_text())
        inseparable = {k for f in doc["findings"] if f["kind"] == "inseparable" for k in f["keys"]}
        record = {"draw": i, "latency_periods": latency, "seconds": seconds, "parameters": {},
                  "validation": {s: v["fraction_of_cap"] for s, v in val["signals"].items()},
                  "findings": [f["kind"] + ": " + ", ".join(f["keys"]) for f in doc["findings"]]}
        for p in doc["parameters"]:
            true_value = latency if p["key"] == "latency_periods" else truth.get(p["key"])
            if true_value is None:
                continue
            record["parameters"][p["key"]] = {
                "truth": true_value, "estimate": p["estimate"], "lower95": p["lower95"],
                "upper95": p["upper95"], "at_bound": p["at_bound"],
                "inseparable": p["key"] in inseparable,
                # An interval JSON writes as null (a singular information matrix) covers nothing.
                "covered": p["lower95"] is not None and p["upper95"] is not None
                and p["lower95"] <= true_value <= p["upper95"]}
        draws.append(record)
        lat = record["parameters"].get("latency_periods", {})
        print(f"draw {i:2d}: latency {latency:.1f} -> {lat.get('estimate', float('nan')):.3f}, "
              f"{sum(v['covered'] for v in record['parameters'].values())}/"
              f"{len(record['parameters'])} covered, tracking {record['validation'].get('tracking_error', 0):.4f} "
              f"load {record['validation'].get('load_pressure', 0):.4f} of cap, {seconds:.0f} s",
              flush=True)
        (args.out / "coverage.json").write_text(json.dumps({"draws": draws}, indent=2) + "\n")
    keys = sorted({k for r in draws for k in r["parameters"]})
    print(f"\n{'parameter':46} covered  at bound  inseparable  (of {len(draws)})")
    summary = {}
    for k in keys:
        rs = [r["parameters"][k] for r in draws if k in r["parameters"]]
        summary[k] = {"covered": sum(r["covered"] for r in rs),
                      "at_bound": sum(r["at_bound"] for r in rs),
                      "inseparable": sum(r["inseparable"] for r in rs), "draws": len(rs)}
        print(f"{k:46} {summary[k]['covered']:7d}  {summary[k]['at_bound']:8d}  "
              f"{summary[k]['inseparable']:11d}")
    errors = [abs(r["parameters"]["latency_periods"]["estimate"] - r["latency_periods"])
              for r in draws if "latency_periods" in r["parameters"]]
    if errors:
        print(f"latency: {sum(e <= 0.25 for e in errors)}/{len(errors)} within a quarter period, "
              f"largest error {max(errors):.3f} periods")
    for signal in ("tracking_error", "load_pressure"):
        fr = [r["validation"][signal] for r in draws if signal in r["validation"]]
        if fr:
            print(f"validation {signal}: fraction of cap min {min(fr):.4f}, median "
                  f"{sorted(fr)[len(fr) // 2]:.4f}")
    (args.out / "coverage.json").write_text(
        json.dumps({"draws": draws, "summary": summary}, indent=2) + "\n")


if __name__ == "__main__":
    main()
