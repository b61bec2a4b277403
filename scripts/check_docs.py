#!/usr/bin/env python3
"""Checks the repository's Markdown: every relative link names a file or folder that exists and,
with '#anchor', a heading of that file (GitHub's anchor rule); README.md stays at most 150
lines; docs/algorithms.md matches ../shared/ALGORITHMS.md where that file exists beside the
checkout (a difference is reported; --strict-spec makes it an error).

Usage: scripts/check_docs.py [--root DIR] [--strict-spec]. Exit 0 when every check passes, 1
otherwise, each problem on its own line as FILE:LINE: message.
"""
import argparse
import os
import re
import sys

LINK = re.compile(r'\[[^\]]*\]\(([^)\s]+)\)')
README_MAX_LINES = 150
SKIP_DIRS = {'.git', 'build', 'out', 'node_modules', 'third_party'}


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation but '-' and '_' dropped, spaces to '-'."""
    s = heading.strip().lower()
    s = re.sub(r'[`*]', '', s)
    s = re.sub(r'[^\w\- ]', '', s)
    return s.replace(' ', '-')


def anchors(path, cache):
    if path not in cache:
        found = set()
        counts = {}
        in_code = False
        with open(path, encoding='utf-8') as f:
            for line in f:
                if line.startswith('```'):
                    in_code = not in_code
                    continue
                m = re.match(r'^(#{1,6})\s+(.*?)\s*#*\s*$', line)
                if m and not in_code:
                    base = slug(m.group(2))
                    n = counts.get(base, 0)
                    counts[base] = n + 1
                    found.add(base if n == 0 else f'{base}-{n}')
        cache[path] = found
    return cache[path]


def markdown_files(root):
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if x not in SKIP_DIRS and not x.startswith('build')]
        for name in files:
            if name.endswith('.md'):
                yield os.path.join(d, name)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--root', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    ap.add_argument('--strict-spec', action='store_true')
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    problems = []
    cache = {}
    for md in sorted(markdown_files(root)):
        rel = os.path.relpath(md, root)
        in_code = False
        with open(md, encoding='utf-8') as f:
            lines = f.readlines()
        for no, line in enumerate(lines, 1):
            if line.lstrip().startswith('```'):
                in_code = not in_code
                continue
            if in_code:
                continue
            for target in LINK.findall(re.sub(r'`[^`]*`', '', line)):
                if re.match(r'^[a-z]+:', target):
                    continue  # http:, https:, mailto:
                path, _, anchor = target.partition('#')
                dest = md if not path else os.path.normpath(os.path.join(os.path.dirname(md), path))
                if not os.path.exists(dest):
                    problems.append(f'{rel}:{no}: link to {target}: {os.path.relpath(dest, root)} does not exist')
                elif anchor and dest.endswith('.md') and anchor not in anchors(dest, cache):
                    problems.append(f'{rel}:{no}: link to {target}: no heading with anchor #{anchor} '
                                    f'in {os.path.relpath(dest, root)}')
    with open(os.path.join(root, 'README.md'), encoding='utf-8') as f:
        n = sum(1 for _ in f)
    if n > README_MAX_LINES:
        problems.append(f'README.md:{n}: {n} lines, more than {README_MAX_LINES}: move detail to docs/')
    spec = os.path.join(root, '..', 'shared', 'ALGORITHMS.md')
    ours = os.path.join(root, 'docs', 'algorithms.md')
    if not os.path.exists(ours):
        problems.append('docs/algorithms.md: missing (the specification, from ../shared/ALGORITHMS.md)')
    elif os.path.exists(spec):
        with open(spec, 'rb') as a, open(ours, 'rb') as b:
            if a.read() != b.read():
                msg = 'docs/algorithms.md:1: differs from ../shared/ALGORITHMS.md: copy it over'
                if args.strict_spec:
                    problems.append(msg)
                else:
                    print('check_docs: warning: ' + msg, file=sys.stderr)
    for p in problems:
        print(p)
    print(f'check_docs: {len(problems)} problem(s)', file=sys.stderr)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
