#!/usr/bin/python3
"""Cold compile time of the CLI and the test suites, two build trees compared in one run.

For each build tree given (configured already, e.g. one from a checkout before a change and one
after), builds the libraries first (untimed, ccache allowed: they are not what is compared),
then, with ccache off (CCACHE_DISABLE=1), deletes each group's object files and precompiled
headers and builds the group again, timed: wall time and the CPU time of the compiler processes (user + system, from
getrusage of the children), which the other processes on a shared machine disturb less than
wall time. Groups and trees are interleaved (group 1 tree A, group 1 tree B, group 2 tree A, ...)
so that a change of machine load hits both trees alike. The load average is printed before and
after each build.

Groups: cli (the target hydrosteer_cli: every apps/hydrosteer/*.cpp and its precompiled header),
tests (every GoogleTest suite: tests/*/CMakeFiles/*_tests.dir, with their precompiled headers,
and their links) and each suite alone by its target name (control_tests, ...).

Usage: bench/build_time.py [--jobs 2] [--repeat 1] [--group cli --group tests] BUILD_DIR...
bench/README.md ("Build") has the figures and the command that produced them.
"""
import argparse
import glob
import os
import resource
import subprocess
import sys
import time

SUITES = ["model_tests", "control_tests", "sim_tests", "io_tests", "analysis_tests",
          "campaign_tests", "app_tests", "rt_tests", "rt_link_tests"]
GROUPS = {
    "cli": (["hydrosteer_cli"], ["apps/hydrosteer/CMakeFiles/hydrosteer_cli.dir"]),
    "tests": (SUITES, [f"tests/*/CMakeFiles/{s}.dir" for s in SUITES]),
    # One suite alone (each is a group of its own: e.g. --group control_tests).
    **{s: ([s], [f"tests/*/CMakeFiles/{s}.dir"]) for s in SUITES},
}
LIBRARIES = ["hydrosteer_app", "hydrosteer_test_support", "hydrosteer_matio"]


def children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def build(tree: str, targets, jobs: int, env) -> None:
    subprocess.run(["cmake", "--build", tree, "-j", str(jobs), "--target", *targets],
                   check=True, env=env, stdout=subprocess.DEVNULL)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs="+", help="configured build directories")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--group", action="append", choices=sorted(GROUPS))
    args = parser.parse_args()
    groups = args.group or ["cli", "tests"]
    for tree in args.trees:
        if not os.path.isfile(os.path.join(tree, "CMakeCache.txt")):
            print(f"{tree} is not a configured build directory", file=sys.stderr)
            return 2
        build(tree, LIBRARIES, args.jobs, os.environ)
    cold = dict(os.environ, CCACHE_DISABLE="1")
    print(f"{'group':<6} {'tree':<40} {'wall s':>8} {'CPU s':>8}  load before/after")
    for _ in range(args.repeat):
        for group in groups:
            targets, object_dirs = GROUPS[group]
            for tree in args.trees:
                # Only what the compiler made (objects, precompiled headers): the unity and
                # precompiled-header sources in the same directories are the configure step's.
                for pattern in object_dirs:
                    for d in glob.glob(os.path.join(tree, pattern)):
                        for ext in ("*.o", "*.gch"):
                            for f in glob.glob(os.path.join(d, "**", ext), recursive=True):
                                os.remove(f)
                load_before = os.getloadavg()[0]
                cpu0 = children_cpu_s()
                t0 = time.perf_counter()
                build(tree, targets, args.jobs, cold)
                wall = time.perf_counter() - t0
                cpu = children_cpu_s() - cpu0
                print(f"{group:<6} {tree:<40} {wall:8.1f} {cpu:8.1f}  "
                      f"{load_before:.1f}/{os.getloadavg()[0]:.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
