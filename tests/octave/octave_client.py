#!/usr/bin/python3
"""GNU Octave with its control package as a real MATLAB-compatible client of hydrosteer's files.

Usage: octave_client.py CLI SOURCE_DIR WORK_DIR

1. `hydrosteer check gains --export-model`: Octave loads linearised_loop.mat, builds the loop
   gain with `ss` (names from the file's cell arrays) and its `margin` equals the gain margin
   check gains prints, within 0.1 dB (and the exported exact value within 0.01 dB).
   Octave's discrete `margin` (control 3.4) looks for unit-circle roots of a degree-2n
   polynomial and misses this 1 kHz loop's 11 Hz crossover (it returns Inf); the Tustin map
   z = (1 + sT/2)/(1 - sT/2) carries L's values unchanged onto the warped frequency axis, so
   `margin(d2c(L, 'tustin'))` is the discrete margin, computed by Octave's continuous method.
2. `hydrosteer freqresp`: Octave's `bode` of the exported closed loop's reference columns,
   combined as H = sum_i (jw)^i H_i (docs/frequency-response.md), equals freqresp.json's
   linearised curve (0.01 dB, 0.1 deg).
3. `hydrosteer simulate` writes trace.mat as MAT 5 and as MAT 7.3: Octave loads both and finds
   every trace column docs/cli.md documents, the controller's signals, settings.* and
   hydrosteer.*.
Skipped (exit 77, which CTest reports as skipped) with the reason when Octave or its control
package is missing: scripts/install-deps.sh installs both.
"""
import json
import os
import re
import shutil
import subprocess
import sys

SKIP = 77


def octave(script, work):
    path = os.path.join(work, "client.m")
    with open(path, "w") as f:
        f.write(script)
    result = subprocess.run(["octave", "--no-gui", "--quiet", "--no-window-system", path],
                            capture_output=True, text=True, timeout=300, cwd=work)
    if result.returncode != 0:
        raise SystemExit(f"octave failed ({result.returncode}):\n{result.stdout}\n{result.stderr}")
    return result.stdout


def run(args, work):
    result = subprocess.run(args, capture_output=True, text=True, timeout=600, cwd=work)
    if result.returncode not in (0, 1, 4):  # check gains: 1 FAIL, 4 NOT CHECKED are results
        raise SystemExit(f"{' '.join(args)} exited {result.returncode}:\n{result.stderr}")
    return result.stdout


def documented_trace_columns(source):
    """The trace columns docs/cli.md lists ("Columns: `time_s`, ... then the controller's")."""
    text = " ".join(open(os.path.join(source, "docs", "cli.md")).read().split())
    block = text[text.index("Columns: `time_s`"):]
    block = block[:block.index("then the controller's internal signals")]
    return re.findall(r"`([A-Za-z0-9_]+)`", block)


def check_margin(cli, work):
    out = run([cli, "check", "gains", "--export-model", "cg"], work)
    printed = re.search(r"gain margin >= \S+ dB at every operating point: worst ([+-][0-9.]+) dB", out)
    if not printed:
        raise SystemExit("check gains printed no gain margin:\n" + out)
    printed = float(printed.group(1))
    exported = json.load(open(os.path.join(work, "cg", "linearised_loop.json")))
    exact = exported["operating_point"]["gain_margin_dB"]
    text = octave("""
pkg load control
m = load('cg/linearised_loop.mat');
s = m.open_loop_at_command;
L = ss(s.A, s.B, s.C, s.D, s.Ts, 'statename', s.state_names, 'inputname', s.input_names, ...
       'outputname', s.output_names);
[gm_direct, pm0] = margin(L);
[gm, pm, wgm, wpm] = margin(d2c(L, 'tustin'));
printf('direct %.6f\\n', 20 * log10(gm_direct));
printf('margin %.6f\\n', 20 * log10(gm));
printf('states %d\\n', numel(L.statename));
""", work)
    octave_margin = float(re.search(r"margin (\S+)", text).group(1))
    direct = re.search(r"direct (\S+)", text).group(1)
    print(f"check gains prints {printed:+.2f} dB (exact {exact:.6f} dB); Octave margin "
          f"{octave_margin:.6f} dB (its discrete margin directly: {direct} dB)")
    problems = []
    if abs(octave_margin - printed) > 0.1:
        problems.append(f"Octave's margin {octave_margin} dB differs from the printed {printed} dB")
    if abs(octave_margin - exact) > 0.01:
        problems.append(f"Octave's margin {octave_margin} dB differs from the exported {exact} dB")
    return problems


def check_bode(cli, work):
    run([cli, "freqresp", "--config", "paper_4_2_1_no_disturbance", "--controller", "pid",
         "--what", "closed-loop", "--amplitude", "0.01", "--points", "12", "--no-refine",
         "--no-plot", "--out", "fr"], work)
    text = octave("""
pkg load control
m = load('fr/linearised_loop.mat');
c = m.closed_loop;
sys = ss(c.A, c.B, c.C, c.D, c.Ts, 'statename', c.state_names, 'inputname', c.input_names, ...
         'outputname', c.output_names);
j = jsondecode(fileread('fr/freqresp.json'));
f = [j.linearised.curve.points.frequency_Hz];
w = 2 * pi * f;
names = {'reference_position_m', 'reference_velocity_m_per_s', ...
         'reference_acceleration_m_per_s2', 'reference_jerk_m_per_s3'};
out = find(strcmp(sys.outputname, 'position_m'));
H = zeros(size(w));
for i = 1:4
  in = find(strcmp(sys.inputname, names{i}));
  [mag, pha] = bode(sys(out, in), w);
  H = H + squeeze(mag)' .* exp(1j * squeeze(pha)' * pi / 180) .* (1j * w) .^ (i - 1);
end
gain = 20 * log10(abs(H));
ref_gain = [j.linearised.curve.points.gain_dB];
ref_phase = [j.linearised.curve.points.phase_deg];
dphase = mod(angle(H) * 180 / pi - ref_phase + 180, 360) - 180;
printf('gain %.6g\\n', max(abs(gain - ref_gain)));
printf('phase %.6g\\n', max(abs(dphase)));
""", work)
    gain = float(re.search(r"gain (\S+)", text).group(1))
    phase = float(re.search(r"phase (\S+)", text).group(1))
    print(f"Octave bode of the exported closed loop vs freqresp.json's linearised curve: "
          f"{gain:.3g} dB, {phase:.3g} deg at most")
    problems = []
    if not (gain <= 0.01 and phase <= 0.1):
        problems.append(f"Octave's bode differs from hydrosteer's: {gain} dB, {phase} deg")
    return problems


def check_traces(cli, source, work):
    problems = []
    columns = documented_trace_columns(source)
    if len(columns) < 20:
        return [f"docs/cli.md lists only {len(columns)} trace columns: {columns}"]
    for name, extra in (("v5", []), ("v73", ["--mat73"])):
        run([cli, "simulate", "--trace", "mat", *extra, "--out", f"sim_{name}"], work)
        wanted = ",".join(f"'{c}'" for c in columns)
        text = octave(f"""
m = load('sim_{name}/trace.mat');
want = {{{wanted}}};
missing = want(!isfield(m.trace, want));
printf('missing %s\\n', strjoin(missing, ' '));
f = fieldnames(m.trace);
printf('controller %d\\n', sum(strncmp(f, 'controller_', 11)));
printf('rows %d\\n', numel(m.trace.time_s));
printf('mass %g\\n', m.settings.plant.load.mass_kg);
printf('type %s\\n', m.settings.controller.type);
printf('version %s\\n', m.hydrosteer.version);
printf('commit %d\\n', numel(m.hydrosteer.git_commit));
""", work)
        missing = re.search(r"missing ?(.*)", text).group(1).strip()
        controller = int(re.search(r"controller (\d+)", text).group(1))
        rows = int(re.search(r"rows (\d+)", text).group(1))
        print(f"trace.mat {name}: {len(columns)} documented columns "
              f"{'all found' if not missing else 'missing ' + missing}, {controller} controller "
              f"signals, {rows} rows, settings and hydrosteer structs read")
        if missing:
            problems.append(f"trace.mat {name}: Octave does not find {missing}")
        if controller == 0:
            problems.append(f"trace.mat {name}: no controller_ signal")
        if not re.search(r"mass 100\b", text) or not re.search(r"type \S+", text):
            problems.append(f"trace.mat {name}: settings not read: {text}")
        if not re.search(r"version \S+", text):
            problems.append(f"trace.mat {name}: hydrosteer.version not read")
    return problems


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    cli, source, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), sys.argv[3]
    if shutil.which("octave") is None:
        print("SKIPPED: GNU Octave is not installed (scripts/install-deps.sh installs octave "
              "and octave-control)")
        return SKIP
    probe = subprocess.run(["octave", "--no-gui", "--quiet", "--eval", "pkg load control"],
                           capture_output=True, text=True, timeout=120)
    if probe.returncode != 0:
        print("SKIPPED: Octave's control package is missing (scripts/install-deps.sh installs "
              f"octave-control): {probe.stderr.strip()}")
        return SKIP
    if os.path.exists(work):
        shutil.rmtree(work)
    os.makedirs(work)
    work = os.path.abspath(work)
    problems = check_margin(cli, work) + check_bode(cli, work) + check_traces(cli, source, work)
    for p in problems:
        print("FAIL: " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
