#!/usr/bin/python3
"""Fails when the README's library example is not the program the repository builds.

The README marks each embedded file with `<!-- file: PATH -->` and the program's printed output
with `<!-- output: PATH -->`, each followed by a fenced code block. This checks that every
marked file block equals the file in the repository, byte for byte, and that the output block
equals what the built program printed (OUTPUT_FILE, written by tests/consumer/run.sh).

Usage: check_readme_example.py README.md SOURCE_DIR OUTPUT_FILE
"""
import pathlib
import re
import sys

MARKER = re.compile(r"^<!-- (file|output): (\S+) -->\n```[^\n]*\n(.*?)^```$", re.M | re.S)


def main(readme_path, source_dir, output_file):
    readme = pathlib.Path(readme_path).read_text()
    source = pathlib.Path(source_dir)
    blocks = MARKER.findall(readme)
    failures = []
    if not any(kind == "output" for kind, _, _ in blocks):
        failures.append("no <!-- output: ... --> block")
    for kind, path, text in blocks:
        if kind == "file":
            actual = (source / path).read_text()
            what = path
        else:
            actual = pathlib.Path(output_file).read_text()
            what = f"the output of {path}"
        if text != actual:
            failures.append(f"{readme_path}: the block marked {kind}: {path} differs from {what}")
    for failure in failures:
        print(f"FAIL: {failure}", file=sys.stderr)
    print(f"check_readme_example: {len(blocks)} marked blocks, {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
