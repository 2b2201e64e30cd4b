#!/usr/bin/python3
"""Fails when a file includes a hydrosteer header from a layer above its own.

Layer order (docs/architecture.md, "Layers"):
    model < control < sim < {cvode, rt} < analysis < io < apps
cvode (the CVODE reference integrator) and rt (the real-time runtime) both stand on sim and
not on each other; analysis uses cvode, not rt; io (which loads rt's configuration) uses both. apps use only analysis, io and rt (they do not reach past them into model,
control or sim). A file's layer is the directory it lives in:
include/hydrosteer/<layer>/, src/<layer>/ or apps/.

Usage: check_layers.py SOURCE_DIR   (exit 0: clean; 1: violations, one line each)
"""
import pathlib
import re
import sys

# Which layers' headers each layer may include (its own included).
ALLOWED = {
    "model": {"model"},
    "control": {"model", "control"},
    "sim": {"model", "control", "sim"},
    "cvode": {"model", "control", "sim", "cvode"},
    "rt": {"model", "control", "sim", "rt"},
    "analysis": {"model", "control", "sim", "cvode", "analysis"},
    "io": {"model", "control", "sim", "cvode", "rt", "analysis", "io"},
    "apps": {"analysis", "io", "rt"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]hydrosteer/([A-Za-z_]+)/([^">]+)[">]')
SUFFIXES = {".hpp", ".h", ".cpp", ".cc", ".ipp"}


def layer_of(root: pathlib.Path, path: pathlib.Path):
    parts = path.relative_to(root).parts
    if parts[:2] == ("include", "hydrosteer") and len(parts) > 3:
        return parts[2]
    if parts[0] == "src" and len(parts) > 2:
        return parts[1]
    if parts[0] == "apps":
        return "apps"
    return None


def check(root: pathlib.Path) -> int:
    files = [p for d in ("include/hydrosteer", "src", "apps") for p in (root / d).rglob("*")
             if p.suffix in SUFFIXES and p.is_file()]
    violations = []
    unknown = set()
    for path in sorted(files):
        layer = layer_of(root, path)
        if layer not in ALLOWED:
            unknown.add(layer)
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            match = INCLUDE.match(line)
            if match is None:
                continue
            target = match.group(1)
            if target not in ALLOWED[layer]:
                violations.append(
                    f"{path.relative_to(root)}:{number}: layer '{layer}' includes "
                    f"'hydrosteer/{target}/{match.group(2)}' (layer '{target}'); '{layer}' may "
                    f"include only {', '.join(sorted(ALLOWED[layer]))}")
    if unknown:
        violations.append(f"files in unknown layers {sorted(map(str, unknown))}: add them to "
                          "ALLOWED in tests/layering/check_layers.py and to docs/architecture.md")
    for v in violations:
        print(v)
    print(f"check_layers: {len(files)} files, {len(violations)} violation(s)")
    return 1 if violations else 0


def self_test() -> int:
    """A clean tree passes; the same tree with a model header including io fails."""
    import tempfile
    with tempfile.TemporaryDirectory() as scratch:
        root = pathlib.Path(scratch)
        (root / "include/hydrosteer/model").mkdir(parents=True)
        (root / "src/io").mkdir(parents=True)
        header = root / "include/hydrosteer/model/plant.hpp"
        header.write_text('#include "hydrosteer/model/valve.hpp"\n')
        (root / "src/io/config.cpp").write_text('#include "hydrosteer/model/plant.hpp"\n')
        if check(root) != 0:
            print("self-test: a clean tree was reported")
            return 1
        header.write_text(header.read_text() + '#include "hydrosteer/io/config.hpp"\n')
        if check(root) != 1:
            print("self-test: the planted upward include was not reported")
            return 1
    print("self-test: clean tree passes, planted upward include fails")
    return 0


def main() -> int:
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    return check(pathlib.Path(sys.argv[1]).resolve())


if __name__ == "__main__":
    sys.exit(main())
