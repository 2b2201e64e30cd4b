#!/usr/bin/python3
"""A Fig. 6 analogue (Ji & Liu 2021, 4.2.1): tracking errors of PID, ABC and ABSMC-DO with the
paper's gains on the no-disturbance scenario, run as one batch. Usage: fig6.py [OUT.png]"""
import pathlib
import sys

import matplotlib.pyplot as plt

import hydrosteer

scenario = pathlib.Path(__file__).resolve().parents[2] / "scenarios/paper_4_2_1_no_disturbance.toml"
paper_pid = {"type": "pid", "proportional_V_per_m": 0.0005, "integral_V_per_m_s": 0.04,
             "derivative_V_s_per_m": 1.5}  # the paper's PID gains; ABC, ABSMC-DO: defaults
runs = [dict(scenario=scenario, gains=paper_pid), dict(scenario=scenario, controller="abc"),
        dict(scenario=scenario, controller="absmc-do")]
fig, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
for label, r in zip(["PID", "ABC", "ABSMC-DO"], hydrosteer.run_batch(runs)):
    error_mm = 1e3 * (r.trace["position_m"] - r.trace["reference_position_m"])
    rms_mm = 1e3 * r.metrics["rmse_m"]
    ax.plot(r.trace["time_s"], error_mm, lw=0.8, label=f"{label}\nRMS {rms_mm:.3g} mm")
ax.set(xlabel="time [s]", ylabel="tracking error [mm]", title="4.2.1, no disturbance")
ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")  # beside the data
out = sys.argv[1] if len(sys.argv) > 1 else "fig6.png"
fig.savefig(out, dpi=120)
print(out)
