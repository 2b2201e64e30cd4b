#!/bin/sh
# `cmake --install` of the built tree into a scratch prefix (no rebuild), then the installed
# programs, as a user who never saw the source tree would run them:
#   1. <prefix>/bin/hydrosteer reproduce --quick: the CLI must find its report script at
#      <prefix>/share/hydrosteer/python/make_report.py (script_path.hpp). The interpreter it
#      is given (--python) is a wrapper that records the script path it was handed, so the test
#      fails if the CLI ran any other copy (e.g. the source tree's), then runs /usr/bin/python3.
#      With the installed scripts moved away, it must refuse (exit 2) and write nothing.
#   2. with WITH_PYTHON=1: the module is installed to <prefix>/lib/python3.X/dist-packages,
#      which Debian's /usr/bin/python3 searches when the prefix is /usr/local (the default) or
#      /usr; with PYTHONPATH pointing there, it imports the installed module (not the build
#      tree's) and runs one scenario.
# Usage: run.sh BUILD_DIR WORK_DIR [WITH_PYTHON]
#        run.sh - WORK_DIR [WITH_PYTHON]   (WORK_DIR/prefix is installed already: checks only)
# scripts/check_fresh_install.sh runs the same checks after a fresh clone and `make install`.
set -eu
build=$1 work=$2 with_python=${3:-0}
prefix=$work/prefix
if [ "$build" != - ]; then
  rm -rf "$work"
  mkdir -p "$work"
  cmake --install "$build" --prefix "$prefix" > "$work/install.log"
fi
rm -rf "$work/reproduce" "$work/scripts_run" "$work/no_scripts"

# 1. the installed CLI and its installed report script
cat > "$work/python_wrapper" <<WRAPPER
#!/bin/sh
echo "\$1" >> "$work/scripts_run"
exec /usr/bin/python3 "\$@"
WRAPPER
chmod +x "$work/python_wrapper"
cd "$work"  # not the source or build tree
last=$("$prefix/bin/hydrosteer" reproduce --quick --quiet --threads 2 --out "$work/reproduce" \
       --python "$work/python_wrapper" | tail -n 1)
test "$last" = "$work/reproduce/report.md"
test -s "$work/reproduce/report.md"
test -s "$work/reproduce/figures/fig6_tracking_errors_no_disturbance.png"
ran=$(cat "$work/scripts_run")
if [ "$ran" != "$prefix/share/hydrosteer/python/make_report.py" ]; then
  echo "FAIL: the installed CLI ran '$ran', not the installed make_report.py" >&2
  exit 1
fi
echo "install test: the installed CLI ran $ran and wrote $last"
# Without its installed scripts it refuses (exit 2, before any work) instead of finding others.
mv "$prefix/share/hydrosteer/python" "$work/hidden_scripts"
status=0
"$prefix/bin/hydrosteer" reproduce --quick --quiet --out "$work/no_scripts" 2> "$work/no_scripts.err" ||
  status=$?
mv "$work/hidden_scripts" "$prefix/share/hydrosteer/python"
if [ "$status" != 2 ] || [ -e "$work/no_scripts" ] ||
   ! grep -q "make_report.py not found: looked at $prefix/share/hydrosteer/python/" "$work/no_scripts.err"; then
  echo "FAIL: without its scripts the installed CLI exited $status: $(cat "$work/no_scripts.err")" >&2
  exit 1
fi

# 2. the installed Python module
if [ "$with_python" = 1 ]; then
  site=$(/usr/bin/python3 -c 'import sys; print(f"lib/python{sys.version_info[0]}.{sys.version_info[1]}/dist-packages")')
  if [ ! -f "$prefix/$site/hydrosteer/__init__.py" ]; then
    echo "FAIL: the module is not installed at $prefix/$site/hydrosteer" >&2
    exit 1
  fi
  if ! /usr/bin/python3 -c 'import sys; sys.exit(0 if "/usr/local/" + sys.argv[1] in sys.path else 1)' "$site"; then
    echo "FAIL: /usr/local/$site is not on /usr/bin/python3's default path: make install would need PYTHONPATH" >&2
    exit 1
  fi
  PYTHONPATH="$prefix/$site" /usr/bin/python3 -c '
import sys, hydrosteer
prefix = sys.argv[1]
assert hydrosteer.__file__.startswith(prefix), hydrosteer.__file__
r = hydrosteer.run("nominal", controller="absmc-do", overrides={"simulation.duration_s": 1.0})
assert r.ok and len(r.trace["position_m"]) == 1001, r
print(f"install test: imported {hydrosteer.__file__} ({hydrosteer.__version__}, "
      f"{hydrosteer.git_commit}); ran {r}")
' "$prefix"
fi
