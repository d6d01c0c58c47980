#!/usr/bin/env python3
"""Checks every relative link and `#anchor` in the repository's markdown files.

Usage: python3 scripts/check_links.py [ROOT]   (ROOT: the repository, by default this script's parent's parent)

For every `.md` file tracked by git (or found under ROOT outside `target/` when git is not there), every inline link
or image `[text](target)` and every reference definition `[label]: target` outside code blocks and inline code is
resolved: a relative path must exist (file or directory), and an anchor (`#x` in the same file, `file.md#x` in
another) must be a heading's anchor by GitHub's rules (lowercase, punctuation dropped, spaces to `-`, `-1`, `-2`, ...
for repeats). Links with a scheme (`https:`, `mailto:`) are not checked. Prints one line per broken link,
`FILE:LINE: TARGET: why`, and exits 1 if there is any.
"""

import os
import re
import subprocess
import sys
import unicodedata
from urllib.parse import unquote

FENCE = re.compile(r"^\s{0,3}(```+|~~~+)")
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
INLINE_CODE = re.compile(r"(`+)(.+?)\1")
# [text](target "title") and ![alt](target); the text may hold one level of brackets (an image in a link).
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*(<[^>]*>|[^)\s]+)(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*(<[^>]*>|\S+)")
HTML_ANCHOR = re.compile(r"<a\s+(?:name|id)=\"([^\"]+)\"")


def markdown_files(root):
    try:
        out = subprocess.run(
            ["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard", "*.md"],
            check=True,
            capture_output=True,
        ).stdout.decode()
        files = [f for f in out.split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = [d for d in dirnames if d not in (".git", "target")]
            files += [os.path.relpath(os.path.join(dirpath, f), root) for f in filenames if f.endswith(".md")]
    return sorted(f for f in files if os.path.isfile(os.path.join(root, f)))


def slug(heading):
    """GitHub's anchor of a heading's text."""
    parts = []
    last = 0
    for m in INLINE_CODE.finditer(heading):  # code keeps its text as it is; outside it, HTML tags and emphasis go
        parts.append(re.sub(r"<[^>]+>|[*~]", "", heading[last : m.start()]))
        parts.append(m.group(2))
        last = m.end()
    parts.append(re.sub(r"<[^>]+>|[*~]", "", heading[last:]))
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", "".join(parts))  # a link in a heading keeps its text
    out = []
    for ch in text.lower():
        if ch in " -" or unicodedata.category(ch)[0] in "LMN" or unicodedata.category(ch) == "Pc":
            out.append("-" if ch == " " else ch)
    return "".join(out)


def lines_outside_code(text):
    """(line number, line) for each line outside fenced code, with inline code blanked out."""
    fence = None
    for number, line in enumerate(text.splitlines(), 1):
        m = FENCE.match(line)
        if fence:
            if m and m.group(1)[0] == fence[0] and len(m.group(1)) >= len(fence):
                fence = None
            continue
        if m:
            fence = m.group(1)
            continue
        yield number, line


def anchors(path, cache):
    if path not in cache:
        found = set()
        counts = {}
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for _, line in lines_outside_code(text):
            m = HEADING.match(line)
            if m:
                base = slug(m.group(2))
                n = counts.get(base, 0)
                counts[base] = n + 1
                found.add(base if n == 0 else f"{base}-{n}")
            for a in HTML_ANCHOR.findall(line):
                found.add(a.lower())
        cache[path] = found
    return cache[path]


def links(text):
    for number, line in lines_outside_code(text):
        bare = INLINE_CODE.sub(lambda m: " " * len(m.group(0)), line)
        for m in INLINE_LINK.finditer(bare):
            yield number, m.group(1)
        m = REFERENCE.match(bare)
        if m:
            yield number, m.group(1)


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    cache = {}
    broken = 0
    checked = 0
    for rel in markdown_files(root):
        path = os.path.join(root, rel)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for number, target in links(text):
            target = target.strip("<>")
            if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):
                continue
            checked += 1
            file_part, _, anchor = target.partition("#")
            if file_part:
                resolved = os.path.normpath(os.path.join(os.path.dirname(path), unquote(file_part)))
                if not os.path.exists(resolved):
                    print(f"{rel}:{number}: {target}: no such file")
                    broken += 1
                    continue
            else:
                resolved = path
            if anchor:
                if os.path.isdir(resolved) or not resolved.endswith(".md"):
                    print(f"{rel}:{number}: {target}: an anchor into a file that is not markdown")
                    broken += 1
                elif unquote(anchor).lower() not in anchors(resolved, cache):
                    print(f"{rel}:{number}: {target}: no heading with that anchor")
                    broken += 1
    print(f"{checked} relative links checked, {broken} broken", file=sys.stderr)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
