#!/usr/bin/env bash
# Proves scripts/check_format.sh can fail: in a scratch git repository whose base commit adds the
# project's .clang-format next to a misformatted old file, a later commit with a misformatted
# line must make it exit 1 and print that line's diff (and not the untouched old file's), --fix
# must make it pass, and --all must still see the old file. Exit 77 (skipped) without
# clang-format-14.
set -euo pipefail
source_dir=$1
command -v clang-format-14 >/dev/null || { echo "clang-format-14 not installed: skipped"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/scripts"
cp "$source_dir/.clang-format" "$work/"
cp "$source_dir/scripts/check_format.sh" "$work/scripts/"
cd "$work"
git init -q . && git config user.email t@example.invalid && git config user.name t
printf 'int  old_untouched( int x ) { return x+1; }\n' > old.cpp
git add -A && git commit -qm base
scripts/check_format.sh >/dev/null || { echo "FAIL: the base itself was refused"; exit 1; }

printf 'int changed(  int x ){return x*2;}\n' > new.cpp
git add new.cpp && git commit -qm change
set +e
out=$(scripts/check_format.sh 2>&1); rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "FAIL: a misformatted changed line passed (rc $rc): $out"; exit 1; }
grep -q 'new.cpp' <<<"$out" || { echo "FAIL: new.cpp's diff not printed: $out"; exit 1; }
if grep -q 'old.cpp' <<<"$out"; then echo "FAIL: untouched old.cpp was checked: $out"; exit 1; fi

scripts/check_format.sh --fix >/dev/null
scripts/check_format.sh >/dev/null || { echo "FAIL: still refused after --fix"; exit 1; }
grep -q 'int changed(int x) { return x \* 2; }' new.cpp || { echo "FAIL: --fix wrote: $(cat new.cpp)"; exit 1; }

set +e
scripts/check_format.sh --all >/dev/null 2>&1; rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "FAIL: --all passed with old.cpp misformatted (rc $rc)"; exit 1; }
echo "check_format self-test passed"
