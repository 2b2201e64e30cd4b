#!/usr/bin/python3
"""The bit-identity check (issue 21): the outputs of every shipped scenario and of
`reproduce --quick` are the same bytes as those recorded in golden.sha256.

For each scenarios/*.toml (the shipped scenarios; scenarios/campaigns/ holds campaign files, not
scenarios) it runs `hydrosteer simulate --config FILE --trace csv` and hashes summary.json and
trace.csv; then `hydrosteer reproduce --quick --no-report` and hashes metrics.json and
gains_tuned.json. Left out before hashing, because they are by nature per build or per run:
  - summary.json's and metrics.json's "version" and "git_commit" (name the build, not the
    behaviour; a build from a tree with uncommitted changes says "-dirty"),
  - summary.json "estimated_run_time_s" (the budget's run time, measured on this machine when
    the run starts: a wall time),
  - trace.csv's first comment line "# hydrosteer VERSION (commit HASH)" (the same two).
Every other byte counts, including the resolved scenario in trace.csv's comment, the exit codes
and the order of the keys.

Usage: outputs.py CLI SOURCE_DIR WORK_DIR --write GOLDEN   (record; see the file's header)
       outputs.py CLI SOURCE_DIR WORK_DIR --check GOLDEN   (exit 1 and a list of differences)
"""
import hashlib
import pathlib
import re
import shutil
import subprocess
import sys

PER_RUN_SUMMARY_KEYS = ("version", "git_commit", "estimated_run_time_s")
PER_BUILD_METRICS_KEYS = ("version", "git_commit")
PER_BUILD_COMMENT = re.compile(rb"^# hydrosteer \S+ \(commit [^)]*\)$")
HEADER = """\
# sha256 of the outputs tests/bit_identity/outputs.py hashes (issue 21's bit-identity test,
# ctest bit_identity.shipped_scenarios_and_reproduce_quick), recorded from {source}.
# The test fails when any of these bytes change. A change of behaviour that is meant to change
# them regenerates this file in a commit of its own, whose message says why the outputs
# changed, with:
#   /usr/bin/python3 tests/bit_identity/outputs.py build/bin/hydrosteer . /tmp/bit_identity \\
#     --write tests/bit_identity/golden.sha256 --source "<commit>: <why>"
# Left out before hashing (per build or per run): summary.json's and metrics.json's "version"
# and "git_commit", summary.json's "estimated_run_time_s" (a wall time measured at the run's
# start); trace.csv's "# hydrosteer VERSION (commit X)" line.
"""


def run(args, cwd):
    return subprocess.run(args, capture_output=True, timeout=900, cwd=cwd).returncode


def without_keys(path, keys):
    """The file's bytes without the lines of a pretty-printed JSON document (one key per line)
    that hold one of `keys`."""
    kept = []
    for line in path.read_bytes().splitlines(keepends=True):
        key = line.strip().split(b":", 1)[0].strip(b'"').decode(errors="replace")
        if key not in keys:
            kept.append(line)
    return b"".join(kept)


def trace_bytes(path):
    return b"".join(line for line in path.read_bytes().splitlines(keepends=True)
                    if not PER_BUILD_COMMENT.match(line.rstrip(b"\n")))


def digest(data):
    return hashlib.sha256(data).hexdigest()


def record(cli, source, work):
    """{name: sha256 or exit code text}, in a fixed order."""
    entries = {}
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    # Paths given relative (the scenario from the source tree, the reproduction's output in the
    # work directory), so the paths the outputs record (a CSV's, the cutting load's) do not
    # depend on where the trees are.
    for scenario in sorted((source / "scenarios").glob("*.toml")):
        out = work / scenario.stem
        code = run([cli, "simulate", "--config", f"scenarios/{scenario.name}", "--trace", "csv",
                    "--out", str(out)], cwd=source)
        entries[f"{scenario.stem}/exit_code"] = str(code)
        entries[f"{scenario.stem}/summary.json"] = digest(without_keys(out / "summary.json",
                                                                  PER_RUN_SUMMARY_KEYS))
        entries[f"{scenario.stem}/trace.csv"] = digest(trace_bytes(out / "trace.csv"))
    out = work / "reproduce_quick"
    code = run([cli, "reproduce", "--quick", "--no-report", "--quiet", "--threads", "2", "--out",
                "reproduce_quick"], cwd=work)
    entries["reproduce_quick/exit_code"] = str(code)
    entries["reproduce_quick/metrics.json"] = digest(without_keys(out / "metrics.json",
                                                                  PER_BUILD_METRICS_KEYS))
    entries["reproduce_quick/gains_tuned.json"] = digest((out / "gains_tuned.json").read_bytes())
    return entries


def read_golden(path):
    entries = {}
    for line in path.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        value, name = line.split(None, 1)
        entries[name] = value
    return entries


def main():
    args = sys.argv[1:]
    source_label = None
    if "--source" in args:
        i = args.index("--source")
        source_label = args[i + 1]
        del args[i:i + 2]
    if len(args) != 5 or args[3] not in ("--write", "--check"):
        raise SystemExit(__doc__)
    cli, source, work, mode, golden = args
    entries = record(str(pathlib.Path(cli).resolve()), pathlib.Path(source).resolve(),
                     pathlib.Path(work).resolve())
    golden = pathlib.Path(golden)
    if mode == "--write":
        text = HEADER.format(source=source_label or "an unnamed build")
        text += "".join(f"{value}  {name}\n" for name, value in entries.items())
        golden.write_text(text)
        print(f"outputs: {len(entries)} entries written to {golden}")
        return 0
    expected = read_golden(golden)
    differences = [f"{name}: expected {expected.get(name, '(absent)')}, got "
                   f"{entries.get(name, '(absent)')}"
                   for name in sorted(set(expected) | set(entries))
                   if expected.get(name) != entries.get(name)]
    for line in differences:
        print(line)
    print(f"outputs: {len(entries)} entries, {len(differences)} differ from {golden}")
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
