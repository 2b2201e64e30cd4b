#!/bin/sh
# CTest (issue 22, item 6): every `run` refused at configure time exits 2 and creates no --out:
# hil without --connect, a missing key file, a fault the backend refuses, comedi without a
# device, a malformed rig file.
# usage: run_refusals_cli_test.sh HYDROSTEER_BINARY SOURCE_DIR WORK_DIR
set -u
bin=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
printf 'device = "/dev/comedi0"\nchanel = 3\n' > "$work/bad_rig.toml"
failures=0
refused() {  # NAME ARGS...: the run must exit 2 and leave no $work/NAME
  name=$1
  shift
  timeout 60 "$bin" run --duration 1 --out "$work/$name" "$@" > "$work/$name.log" 2>&1
  code=$?
  if [ "$code" -ne 2 ]; then
    echo "FAIL $name: exit code $code, expected 2"; cat "$work/$name.log"; failures=$((failures + 1))
  elif [ -e "$work/$name" ]; then
    echo "FAIL $name: exit 2 but $work/$name was created"; failures=$((failures + 1))
  else
    echo "ok   $name: exit 2, nothing created ($(head -c 100 "$work/$name.log" | tr '\n' ' '))"
  fi
}
refused hil_without_connect --backend hil
refused missing_key --backend hil --connect 127.0.0.1:9 --key "$work/no.key"
refused refused_fault --fault packet_loss:start_s=0.5,duration_s=0.01
refused comedi_without_device --backend comedi --rig "$src/rigs/paper_pci1723.toml"
refused bad_rig_file --backend comedi --rig "$work/bad_rig.toml"
test "$failures" -eq 0
