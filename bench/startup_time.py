#!/usr/bin/python3
"""Whole-process wall time of `hydrosteer simulate` (the nominal 6 s scenario), as a user sees it.

Runs each variant N times, interleaved (variant A, B, C, A, B, C, ...) so that a change of machine
load hits every variant alike, and prints min / median / max in milliseconds plus the machine's
load average before and after. Also the child's CPU time (user + system, from getrusage),
which another process's load disturbs less than wall time. Each run is fork + exec + dynamic loading + the run + the writes +
exit, timed with time.perf_counter around subprocess.run (the Python side adds about 1 ms, the
same for every variant; the `true` row measures it).

Usage: bench/startup_time.py [--build build | --cli EXE] [--runs 50] [--variant NAME ...]
Variants: true (the measuring overhead: /bin/true), help (`hydrosteer --help`: start-up alone),
none, csv, mat, all (the --trace values);
`default` runs simulate without --trace (the CLI's default). bench/README.md ("Start-up") has the
figures and the command that produced them.
"""
import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="build directory (default: build)")
    parser.add_argument("--runs", type=int, default=50, help="runs per variant (default: 50)")
    parser.add_argument("--cli", action="append",
                        help="the executable (default: BUILD/bin/hydrosteer); repeat it to "
                             "compare builds in one interleaved run (e.g. before and after)")
    parser.add_argument("--variant", action="append",
                        help="true, default, none, csv, mat, all (repeatable; "
                             "default: true default none csv mat)")
    args = parser.parse_args()
    clis = args.cli or [os.path.join(args.build, "bin", "hydrosteer")]
    for cli in clis:
        if not os.access(cli, os.X_OK):
            print(f"no executable {cli} (build the hydrosteer_cli target)", file=sys.stderr)
            return 2
    variants = args.variant or ["true", "default", "none", "csv", "mat"]
    scratch = tempfile.mkdtemp(prefix="hydrosteer_startup_")
    commands = {}
    for i, cli in enumerate(clis):
        for v in variants:
            label = v if len(clis) == 1 else f"{i + 1}: {v}"
            out = os.path.join(scratch, f"{i}_{v}")
            if v == "true":
                if i == 0:
                    commands["true"] = ["/bin/true"]
            elif v == "help":  # start-up alone: load, initialise, parse, print, exit
                commands[label] = [cli, "--help"]
            elif v == "default":
                commands[label] = [cli, "simulate", "--out", out]
            else:
                commands[label] = [cli, "simulate", "--trace", v, "--out", out]
    try:
        for v, command in commands.items():  # once each: fail early, warm the page cache
            run = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            if run.returncode != 0:
                print(f"{v}: {' '.join(command)} exited {run.returncode}: "
                      f"{run.stderr.decode().strip()}", file=sys.stderr)
                return 2
        times = {v: [] for v in commands}
        cpu = {v: [] for v in commands}
        load_before = os.getloadavg()
        for _ in range(args.runs):
            for v, command in commands.items():
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                start = time.perf_counter()
                subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               check=True)
                times[v].append(1e3 * (time.perf_counter() - start))
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu[v].append(1e3 * (after.ru_utime - before.ru_utime +
                                     after.ru_stime - before.ru_stime))
        load_after = os.getloadavg()
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    for i, cli in enumerate(clis):
        print(f"# {i + 1}: {cli}")
    print(f"# {args.runs} runs per variant, interleaved; load average "
          f"{load_before[0]:.2f} before, {load_after[0]:.2f} after")
    print("| variant | wall min ms | wall median ms | wall max ms | CPU median ms |")
    print("|---|---|---|---|---|")
    for v, t in times.items():
        print(f"| {v} | {min(t):.1f} | {statistics.median(t):.1f} | {max(t):.1f} | "
              f"{statistics.median(cpu[v]):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
