#!/usr/bin/python3
"""Does a connected browser cost the loop anything? (issue 26, docs/realtime.md "The browser
panel"). One benchmark run: PAIRS pairs of `hydrosteer run --backend sim` of the paper's 4.2.3
experiment for DURATION s each, alternating without the panel and with the panel and a headless
Chromium showing it (connected before the first tick: --panel-wait), so both see the same host
load. For each run it reads rt_stats.json: TET p50/p99/p99.9/max and the overrun count, and the
wake-up latency p99.9; then it prints the table and the medians. The run-to-run noise is the
spread of the runs without the panel.

Usage: bench/panel_overhead.py HYDROSTEER_CLI SOURCE_DIR OUT_DIR [PAIRS=3] [DURATION=10] [RUN OPTION...]
(e.g. --fifo-priority 80: the loop thread SCHED_FIFO, as on a rig)
"""
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service


def one_run(cli, config, out, duration, browser, extra):
    command = [cli, "run", "--config", config, "--backend", "sim", "--duration", str(duration),
               "--out", out] + extra
    if browser is not None:
        command += ["--panel", "127.0.0.1:0", "--panel-wait", "60"]
    run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if browser is not None:
        for line in run.stdout:
            match = re.search(r"(http://127\.0\.0\.1:\d+/\?token=[0-9a-f]{64})", line)
            if match:
                browser.get(match.group(1))
                break
    run.communicate(timeout=duration * 20 + 120)
    with open(os.path.join(out, "rt_stats.json")) as f:
        s = json.load(f)
    draws = None
    if browser is not None:
        draws = int(browser.execute_script("return document.getElementById('draws').textContent;"))
        browser.get("about:blank")
    return {"tet": s["tet_us"], "wake": s["wakeup_latency_us"], "overruns": s["overruns"],
            "ticks": s["ticks"], "draws": draws}


def main():
    cli, source_dir, out_dir = sys.argv[1], sys.argv[2], sys.argv[3]
    pairs = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    duration = float(sys.argv[5]) if len(sys.argv) > 5 else 10.0
    extra = sys.argv[6:]
    config = os.path.join(source_dir, "scenarios", "paper_4_2_3_external_disturbance.toml")
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1500,1100"):
        options.add_argument(argument)
    browser = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    started = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    rows = {"without panel": [], "with panel + browser": []}
    try:
        for i in range(pairs):
            rows["without panel"].append(
                one_run(cli, config, os.path.join(out_dir, f"bare_{i}"), duration, None, extra))
            rows["with panel + browser"].append(
                one_run(cli, config, os.path.join(out_dir, f"panel_{i}"), duration, browser, extra))
    finally:
        browser.quit()
    with open("/proc/loadavg") as f:
        load = f.read().split()[:3]
    print(f"panel overhead: {pairs} pairs of {duration:g} s runs (4.2.3, sim backend), "
          f"{' '.join(extra) or 'SCHED_OTHER'}, started {started}, load average at the end "
          f"{' '.join(load)}")
    print(f"{'runs':22} {'TET p50':>8} {'p99':>8} {'p99.9':>8} {'max':>8} {'overruns':>9} "
          f"{'wake p99.9':>11} {'redraws/s':>10}")
    for name, runs in rows.items():
        for r in runs:
            rate = "" if r["draws"] is None else f"{r['draws'] / duration:.1f}"
            print(f"{name:22} {r['tet']['p50']:8.2f} {r['tet']['p99']:8.2f} {r['tet']['p999']:8.2f} "
                  f"{r['tet']['max']:8.2f} {r['overruns']:9d} {r['wake']['p999']:11.1f} {rate:>10}")
        print(f"{name + ' median':22} {statistics.median(r['tet']['p50'] for r in runs):8.2f} "
              f"{statistics.median(r['tet']['p99'] for r in runs):8.2f} "
              f"{statistics.median(r['tet']['p999'] for r in runs):8.2f} "
              f"{statistics.median(r['tet']['max'] for r in runs):8.2f} "
              f"{statistics.median(r['overruns'] for r in runs):9.0f} "
              f"{statistics.median(r['wake']['p999'] for r in runs):11.1f}")
    bare = [r["tet"]["p999"] for r in rows["without panel"]]
    print(f"TET p99.9 without the panel: {min(bare):.2f}..{max(bare):.2f} us (run-to-run noise); "
          f"with: {min(r['tet']['p999'] for r in rows['with panel + browser']):.2f}.."
          f"{max(r['tet']['p999'] for r in rows['with panel + browser']):.2f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
