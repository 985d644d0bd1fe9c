#!/usr/bin/env python3
"""Every relative link in README.md and docs/*.md points at a file of the repository, and every
#anchor at a heading of that file (GitHub's slugs). Usage: check_doc_links.py REPO_ROOT"""
import re
import sys
from pathlib import Path

root = Path(sys.argv[1])
pages = [root / "README.md"] + sorted((root / "docs").glob("*.md"))


def slug(heading):
    s = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip().lower())  # a link's text
    s = re.sub(r"[^\w\- ]", "", s.replace("`", "").replace("*", ""))
    return s.replace(" ", "-")


def anchors(page):
    out, counts, fence = set(), {}, False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fence = not fence
        if fence:
            continue
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(1))
            n = counts.get(s, 0)
            counts[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
        for a in re.findall(r'<a\s+(?:name|id)="([^"]+)"', line):
            out.add(a)
    return out


bad = []
link = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|!\[[^\]]*\]\(([^)\s]+)\)")
for page in pages:
    fence = False
    for no, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
        if line.startswith("```"):
            fence = not fence
        if fence:
            continue
        line = re.sub(r"`[^`]*`", "", line)  # code spans are not links
        for m in link.finditer(line):
            target = m.group(1) or m.group(2)
            if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if not dest.exists():
                bad.append(f"{page.relative_to(root)}:{no}: {target}: no such file")
                continue
            if anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                bad.append(f"{page.relative_to(root)}:{no}: {target}: no heading '#{anchor}' in {dest.name}")
for b in bad:
    print(b)
print(f"{len(pages)} pages checked, {len(bad)} dead links")
sys.exit(1 if bad else 0)
