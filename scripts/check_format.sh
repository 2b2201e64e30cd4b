#!/usr/bin/env bash
# The C++ formatting check (.clang-format, Debian 12's clang-format-14), as CI runs it:
#   scripts/check_format.sh              the lines changed since the formatting base (below)
#   scripts/check_format.sh --base REF   the lines changed since REF (e.g. main, for a branch)
#   scripts/check_format.sh --fix [...]  reformat those lines in the working tree instead
#   scripts/check_format.sh --all [--fix] every line of every tracked C++ file
# The base is the commit that added .clang-format: code written before it is formatted when it
# is next changed (git-clang-format formats the changed lines), so the check never asks for a
# tree-wide reformat. Exits 1 and prints the diff clang-format wants, 2 on a usage error or
# when clang-format-14 is missing (scripts/install-deps.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."

fix=0
all=0
base=""
while [ $# -gt 0 ]; do
  case "$1" in
    --fix) fix=1 ;;
    --all) all=1 ;;
    --base) base="${2:?--base needs a git revision, e.g. main}"; shift ;;
    *) echo "check_format.sh: unknown argument '$1' (valid: --base REF, --fix, --all)" >&2; exit 2 ;;
  esac
  shift
done

CLANG_FORMAT=${CLANG_FORMAT:-clang-format-14}
GIT_CLANG_FORMAT=${GIT_CLANG_FORMAT:-git-clang-format-14}
for tool in "$CLANG_FORMAT" "$GIT_CLANG_FORMAT"; do
  if ! command -v "$tool" >/dev/null; then
    echo "check_format.sh: $tool not found (scripts/install-deps.sh installs clang-format-14)" >&2
    exit 2
  fi
done
extensions=cpp,hpp,h,cc

if [ "$all" = 1 ]; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h' '*.cc')
  if [ "$fix" = 1 ]; then
    printf '%s\0' "${files[@]}" | xargs -0 -n 32 -P "$(nproc)" "$CLANG_FORMAT" -i
    echo "check_format: formatted ${#files[@]} files"
    exit 0
  fi
  bad=0
  for f in "${files[@]}"; do
    diff -u --label "$f" --label "$f (clang-format)" "$f" <("$CLANG_FORMAT" "$f") || bad=$((bad + 1))
  done
  [ "$bad" -eq 0 ] || { echo "check_format: $bad of ${#files[@]} files are not formatted" >&2; exit 1; }
  echo "check_format: all ${#files[@]} files formatted"
  exit 0
fi

if [ -z "$base" ]; then
  base=$(git log --diff-filter=A --format=%H -1 -- .clang-format 2>/dev/null || true)
  if [ -z "$base" ]; then
    # A shallow clone without the commit that added .clang-format: the last commit's changes.
    if git rev-parse -q --verify HEAD~1 >/dev/null; then
      base=HEAD~1
    else
      echo "check_format: no history to compare with (shallow clone): nothing checked"
      exit 0
    fi
  fi
fi
git rev-parse -q --verify "$base^{commit}" >/dev/null ||
  { echo "check_format.sh: '$base' is not a commit" >&2; exit 2; }

if [ "$fix" = 1 ]; then
  "$GIT_CLANG_FORMAT" --binary "$(command -v "$CLANG_FORMAT")" --extensions "$extensions" \
    --force "$base" -- || true
  exit 0
fi
out=$("$GIT_CLANG_FORMAT" --binary "$(command -v "$CLANG_FORMAT")" --extensions "$extensions" \
  --diff "$base" --)
case "$out" in
  "no modified files to format"* | "clang-format did not modify any files"*)
    echo "check_format: the C++ lines changed since $(git rev-parse --short "$base") are formatted"
    exit 0 ;;
esac
printf '%s\n' "$out"
echo "check_format: the lines above are not formatted (scripts/check_format.sh --fix, or make format)" >&2
exit 1
