#!/usr/bin/python3
"""Fails when a file includes a hydrosteer header from a layer above its own.

Layer order (docs/architecture.md, "Layers"):
    model < control < sim < {cvode, rt < {hil, comedi, panel}} < analysis < {identify, io}
    < campaign < app < apps
cvode (the CVODE reference integrator) and rt (the real-time runtime) both stand on sim and
not on each other; hil (the HIL link, libsodium) and comedi (the DAQ backend, comedilib) stand
on rt and not on each other; analysis uses cvode, not rt; io (formats and files; it loads rt's
configuration) uses cvode and rt but neither hil nor comedi, and no pipeline: neither campaign
nor app; identify (system identification on in-memory logs) stands on analysis and not on io.
campaign (config, sampling, runner, engines, store) stands on io and analysis; app (the
pipelines) on everything below it, hil and comedi included. apps (the CLI and the Python
module) use app and the layers whose types app's requests and results carry (campaign, io,
analysis, rt); they do not reach past them into model, control or sim.

A file's layer is the directory it lives in: include/hydrosteer/<layer>/, src/<layer>/ or
apps/; a header directly in include/hydrosteer/ (version.hpp) is in layer model. A directory
may hold several components: `--sublayer rt/hil=packet.cpp,...` (CMake hands over each
component's source list) puts the sources named, and the headers of the same stem, in layer
hil; the directory's other files stay in layer rt.

Usage: check_layers.py SOURCE_DIR [--sublayer DIR/LAYER=SOURCE,...]...
       check_layers.py --self-test
(exit 0: clean; 1: violations, one line each)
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
    "hil": {"model", "control", "sim", "rt", "hil"},
    "comedi": {"model", "control", "sim", "rt", "comedi"},
    "panel": {"model", "control", "sim", "rt", "panel"},
    "analysis": {"model", "control", "sim", "cvode", "analysis"},
    "identify": {"model", "control", "sim", "cvode", "analysis", "identify"},
    "io": {"model", "control", "sim", "cvode", "rt", "analysis", "io"},
    "campaign": {"model", "control", "sim", "cvode", "rt", "analysis", "io", "campaign"},
    "app": {"model", "control", "sim", "cvode", "rt", "hil", "comedi", "panel", "analysis",
            "identify", "io", "campaign", "app"},
    "apps": {"analysis", "identify", "io", "rt", "hil", "comedi", "panel", "campaign", "app"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]hydrosteer/([A-Za-z_]+)/([^">]+)[">]')
SUFFIXES = {".hpp", ".h", ".cpp", ".cc", ".ipp"}


def parse_sublayers(args):
    """['rt/hil=packet.cpp,key_file.cpp'] -> {('rt', 'packet'): 'hil', ('rt', 'key_file'): 'hil'}"""
    sublayers = {}
    for arg in args:
        where, _, sources = arg.partition("=")
        directory, _, layer = where.partition("/")
        if not directory or not layer or not sources:
            raise SystemExit(f"check_layers: bad --sublayer '{arg}' (want DIR/LAYER=SOURCE,...)")
        for source in sources.split(","):
            sublayers[(directory, pathlib.PurePath(source).stem)] = layer
    return sublayers


def directory_layer(directory: str, stem: str, sublayers) -> str:
    return sublayers.get((directory, stem), directory)


def layer_of(root: pathlib.Path, path: pathlib.Path, sublayers):
    parts = path.relative_to(root).parts
    if parts[:2] == ("include", "hydrosteer") and len(parts) > 3:
        return directory_layer(parts[2], path.stem, sublayers)
    if parts[:2] == ("include", "hydrosteer") and len(parts) == 3:
        return "model"  # hydrosteer/version.hpp: part of hydrosteer::model, the lowest layer
    if parts[0] == "src" and len(parts) > 2:
        return directory_layer(parts[1], path.stem, sublayers)
    if parts[0] == "apps":
        return "apps"
    return None


def check(root: pathlib.Path, sublayers=None) -> int:
    sublayers = sublayers or {}
    files = [p for d in ("include/hydrosteer", "src", "apps") for p in (root / d).rglob("*")
             if p.suffix in SUFFIXES and p.is_file()]
    violations = []
    unknown = set()
    for path in sorted(files):
        layer = layer_of(root, path, sublayers)
        if layer not in ALLOWED:
            unknown.add(layer)
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            match = INCLUDE.match(line)
            if match is None:
                continue
            target = directory_layer(match.group(1), pathlib.PurePath(match.group(2)).stem,
                                     sublayers)
            if target not in ALLOWED[layer]:
                violations.append(
                    f"{path.relative_to(root)}:{number}: layer '{layer}' includes "
                    f"'hydrosteer/{match.group(1)}/{match.group(2)}' (layer '{target}'); '{layer}' may "
                    f"include only {', '.join(sorted(ALLOWED[layer]))}")
    if unknown:
        violations.append(f"files in unknown layers {sorted(map(str, unknown))}: add them to "
                          "ALLOWED in tests/layering/check_layers.py and to docs/architecture.md")
    for v in violations:
        print(v)
    print(f"check_layers: {len(files)} files, {len(violations)} violation(s)")
    return 1 if violations else 0


def self_test() -> int:
    """A clean tree passes; the same tree fails with a model header including io, with the
    runtime (rt) including a header of the HIL link (hil, a sublayer of rt/), with io including
    a pipeline (app) or the campaigns (campaign), and with campaign including app."""
    import tempfile
    with tempfile.TemporaryDirectory() as scratch:
        root = pathlib.Path(scratch)
        for d in ("include/hydrosteer/model", "include/hydrosteer/rt", "src/io", "src/rt",
                  "src/campaign", "src/app", "include/hydrosteer/app"):
            (root / d).mkdir(parents=True)
        sublayers = parse_sublayers(["rt/hil=packet.cpp,secure_link.cpp"])
        header = root / "include/hydrosteer/model/plant.hpp"
        header.write_text('#include "hydrosteer/model/valve.hpp"\n')
        (root / "src/io/config.cpp").write_text('#include "hydrosteer/model/plant.hpp"\n')
        loop = root / "include/hydrosteer/rt/loop.hpp"
        loop.write_text('#include "hydrosteer/rt/supervisor.hpp"\n')
        (root / "src/rt/secure_link.cpp").write_text('#include "hydrosteer/rt/packet.hpp"\n'
                                                    '#include "hydrosteer/rt/loop.hpp"\n')
        (root / "include/hydrosteer/app/simulate.hpp").write_text(
            '#include "hydrosteer/io/config.hpp"\n#include "hydrosteer/campaign/store.hpp"\n'
            '#include "hydrosteer/rt/packet.hpp"\n')
        store = root / "src/campaign/store.cpp"
        store.write_text('#include "hydrosteer/io/error.hpp"\n')
        if check(root, sublayers) != 0:
            print("self-test: a clean tree was reported")
            return 1
        clean_header = header.read_text()
        header.write_text(clean_header + '#include "hydrosteer/io/config.hpp"\n')
        if check(root, sublayers) != 1:
            print("self-test: the planted upward include was not reported")
            return 1
        header.write_text(clean_header)
        loop.write_text(loop.read_text() + '#include "hydrosteer/rt/packet.hpp"\n')
        if check(root, sublayers) != 1:
            print("self-test: the runtime including the HIL link was not reported")
            return 1
        loop.write_text('#include "hydrosteer/rt/supervisor.hpp"\n')
        config = root / "src/io/config.cpp"
        clean_config = config.read_text()
        for pipeline in ("app/simulate.hpp", "campaign/engine.hpp"):
            config.write_text(clean_config + f'#include "hydrosteer/{pipeline}"\n')
            if check(root, sublayers) != 1:
                print(f"self-test: io including {pipeline} was not reported")
                return 1
        config.write_text(clean_config)
        store.write_text(store.read_text() + '#include "hydrosteer/app/simulate.hpp"\n')
        if check(root, sublayers) != 1:
            print("self-test: campaign including app was not reported")
            return 1
    print("self-test: clean tree passes, planted upward includes (model -> io, rt -> hil, "
          "io -> app, io -> campaign, campaign -> app) fail")
    return 0


def main() -> int:
    args = sys.argv[1:]
    if args == ["--self-test"]:
        return self_test()
    if not args:
        raise SystemExit(__doc__)
    sublayer_args = []
    rest = args[1:]
    while rest:
        if rest[0] != "--sublayer" or len(rest) < 2:
            raise SystemExit(f"check_layers: unexpected argument '{rest[0]}'")
        sublayer_args.append(rest[1])
        rest = rest[2:]
    return check(pathlib.Path(args[0]).resolve(), parse_sublayers(sublayer_args))


if __name__ == "__main__":
    sys.exit(main())
