#!/bin/sh
# `cmake --install` of the built tree into a scratch prefix (no rebuild), then the installed
# programs, as a user who never saw the source tree would run them:
#   1. <prefix>/bin/hydrosteer reproduce --quick: the CLI must find its report script at
#      <prefix>/share/hydrosteer/python/make_report.py (script_path.hpp). The interpreter it
#      is given (--python) is a wrapper that records the script path it was handed, so the test
#      fails if the CLI ran any other copy (e.g. the source tree's), then runs /usr/bin/python3.
# Usage: run.sh BUILD_DIR WORK_DIR
set -eu
build=$1 work=$2
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"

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
