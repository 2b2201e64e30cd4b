#!/usr/bin/python3
"""Renders a report.md with cmark-gfm (Debian's CommonMark with GitHub's table extension; plain
cmark has no tables) and fails on the defects a reader would see:

- a list item of the source (a line starting, at any indentation, with "- ", "* ", "+ " or
  "N. ") that does not become an <li> (e.g. an indented list glued to the paragraph before
  it, which renders as one run-on paragraph);
- a table row of the source (a line starting with "|") whose text lands in a <p> (a table the
  renderer did not recognise), or an HTML <pre> (text indented into a code block) when the
  source has no fenced code;
- an image or link to a local file that does not exist, relative to the report;
- a PNG under figures/ that the report does not show, a shown PNG without its SVG linked, or a
  figure ("Figure N" in its alt text) that no paragraph outside its own caption mentions.

Lists are checked with plain cmark too. Usage:
  check_report_markdown.py REPORT.md [--cmark /usr/bin/cmark-gfm] [--plain-cmark /usr/bin/cmark]
Exit 0: clean; 1: defects (one line each on stdout); 2: cannot run (no cmark-gfm, no file).
"""
import argparse
import html.parser
import os
import re
import subprocess
import sys

LIST_ITEM = re.compile(r"^\s*([-*+]|\d{1,9}[.)]) +\S")
TABLE_ROW = re.compile(r"^\s*\|")
FENCE = re.compile(r"^ {0,3}(```|~~~)")
FIGURE_NUMBER = re.compile(r"^Figure (\d+)\b")


class Html(html.parser.HTMLParser):
    """Collects <li> and <p> source lines (from --sourcepos), images, links and paragraph text."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.li_lines = set()
        self.p_ranges = []
        self.images = []  # (src, alt, paragraph index)
        self.links = []
        self.paragraphs = []  # text of each <p>
        self.pre = 0
        self._in_p = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        pos = a.get("data-sourcepos")
        if tag == "li" and pos:
            self.li_lines.add(int(pos.split(":")[0]))
        if tag == "p":
            if pos:
                start, end = pos.split("-")
                self.p_ranges.append((int(start.split(":")[0]), int(end.split(":")[0])))
            self.paragraphs.append("")
            self._in_p += 1
        if tag == "img":
            self.images.append((a.get("src", ""), a.get("alt", ""), len(self.paragraphs) - 1))
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if tag == "pre":
            self.pre += 1

    def handle_endtag(self, tag):
        if tag == "p":
            self._in_p -= 1

    def handle_data(self, data):
        if self._in_p > 0 and self.paragraphs:
            self.paragraphs[-1] += data


def is_local(url):
    return url and not re.match(r"^[a-z][a-z0-9+.-]*:", url) and not url.startswith("#")


def render(command, report):
    doc = Html()
    doc.feed(subprocess.run(command + ["--sourcepos", report], check=True, capture_output=True,
                            text=True).stdout)
    return doc


def check(report, cmark, plain_cmark):
    with open(report, encoding="utf-8") as f:
        source = f.read().split("\n")
    doc = render([cmark, "-e", "table"], report)
    # Lists are CommonMark proper: plain cmark must render them as the GitHub flavour does.
    plain = render([plain_cmark], report) if plain_cmark else None
    base = os.path.dirname(os.path.abspath(report))
    defects = []

    fenced = False
    list_lines, table_lines = [], []
    for number, line in enumerate(source, start=1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if fenced:
            continue
        if LIST_ITEM.match(line):
            list_lines.append(number)
        if TABLE_ROW.match(line):
            table_lines.append(number)
    for n in list_lines:
        if n not in doc.li_lines or (plain is not None and n not in plain.li_lines):
            defects.append(f"{report}:{n}: list item not rendered as <li>: {source[n - 1][:70]}")
    for n in table_lines:
        if any(start <= n <= end for start, end in doc.p_ranges):
            defects.append(f"{report}:{n}: table row rendered as paragraph text: "
                           f"{source[n - 1][:70]}")
    if doc.pre and not any(FENCE.match(line) for line in source):
        defects.append(f"{report}: {doc.pre} code block(s) from indented text (no fenced code "
                       "in the source)")

    shown = set()
    for src, alt, paragraph in doc.images:
        if is_local(src):
            path = os.path.normpath(os.path.join(base, src))
            shown.add(path)
            if not os.path.isfile(path):
                defects.append(f"{report}: image {src} does not exist")
            svg = os.path.splitext(src)[0] + ".svg"
            if src.endswith(".png") and svg not in doc.links:
                defects.append(f"{report}: image {src} has no link to {svg}")
        number = FIGURE_NUMBER.match(alt)
        if not number:
            defects.append(f"{report}: image {src} has no 'Figure N' alt text")
            continue
        name = f"Figure {number.group(1)}"
        mentioned = [k for k, text in enumerate(doc.paragraphs)
                     if k not in (paragraph, paragraph + 1) and re.search(rf"\b{name}\b", text)]
        if not mentioned:
            defects.append(f"{report}: {name} ({src}) is not referred to in the prose")
    for href in doc.links:
        if is_local(href) and not os.path.exists(os.path.normpath(os.path.join(base, href))):
            defects.append(f"{report}: link {href} does not exist")
    figures = os.path.join(base, "figures")
    if os.path.isdir(figures):
        for name in sorted(os.listdir(figures)):
            path = os.path.normpath(os.path.join(figures, name))
            if name.endswith(".png") and path not in shown:
                defects.append(f"{report}: figures/{name} is not shown in the report")
    return defects, len(list_lines), len(table_lines), len(doc.images)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("report")
    parser.add_argument("--cmark", default="/usr/bin/cmark-gfm")
    parser.add_argument("--plain-cmark", default="/usr/bin/cmark",
                        help="CommonMark without extensions, for the list check too ('' skips)")
    args = parser.parse_args()
    if not os.path.isfile(args.report):
        print(f"no such report: {args.report}")
        return 2
    if not os.path.isfile(args.cmark):
        print(f"{args.cmark} is missing (Debian package cmark-gfm, scripts/install-deps.sh)")
        return 2
    if args.plain_cmark and not os.path.isfile(args.plain_cmark):
        print(f"{args.plain_cmark} is missing (Debian package cmark, scripts/install-deps.sh)")
        return 2
    defects, items, rows, images = check(args.report, args.cmark, args.plain_cmark)
    for d in defects:
        print(d)
    print(f"{args.report}: {items} list items, {rows} table rows, {images} figures checked; "
          f"{len(defects)} defect(s)")
    return 1 if defects else 0


if __name__ == "__main__":
    sys.exit(main())
