#!/usr/bin/env python3
"""Size limits of the hand-written code: no source file over 800 lines, no function over 150.

Scans the Rust (*.rs) and C (*.c, *.h) files tracked by git, except generated/ (written by
`cargo run -p codegen -- generate`), test data under tests/golden and tests/models, and fuzz
corpora. A function runs from the line of its `fn` header (Rust) or of its definition (C: a line
at column 0 that ends a parameter list, followed by `{`) to its matching closing brace; braces in
strings, chars and comments are skipped. EXEMPT and EXEMPT_FILES list documented ports (their docs say why).

Usage: python3 tools/code_size.py   (exit 1 and one line per offender if any)
"""

import re
import subprocess
import sys

MAX_FILE = 800
MAX_FN = 150
# Documented ports, kept line for line with their source.
EXEMPT = {"hqr2"}
SKIP = ("generated/", "tests/golden/", "tests/models/", "fuzz/corpus", "fuzz/artifacts")
# Documented ports exempt as whole files (their module docs say so).
EXEMPT_FILES = {"src/core/schur.rs"}

RUST_FN = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+|async\s+|unsafe\s+|extern\s+\"C\"\s+)*fn\s+(\w+)")
C_FN = re.compile(r"^[A-Za-z_][\w\s\*]*?\b(\w+)\s*\([^;]*$")


def strip(line, state):
    """The line without strings, chars and comments; `state` carries an open block comment or
    string (Rust strings span lines; raw strings `r"…"` without `"` inside are read alike)."""
    out, i = [], 0
    while i < len(line):
        if state["string"]:
            while i < len(line) and line[i] != '"':
                i += 2 if line[i] == "\\" else 1
            if i < len(line):
                state["string"], i = False, i + 1
            continue
        if state["block"]:
            j = line.find("*/", i)
            if j < 0:
                return "".join(out)
            state["block"], i = False, j + 2
            continue
        c = line[i]
        if line.startswith("//", i):
            break
        if line.startswith("/*", i):
            state["block"], i = True, i + 2
            continue
        if c == '"':
            state["string"], i = True, i + 1
            continue
        if c == "'" and re.match(r"'(\\.|[^\\'])'", line[i:]):
            i += len(re.match(r"'(\\.|[^\\'])'", line[i:]).group(0))
            continue
        out.append(c)
        i += 1
    return "".join(out)


def functions(lines, is_c):
    """(name, first line, length) of every function body."""
    state, found = {"block": False, "string": False}, []
    clean = [strip(l, state) for l in lines]
    i = 0
    while i < len(clean):
        m = (C_FN if is_c else RUST_FN).match(clean[i])
        if not m or (is_c and clean[i].startswith((" ", "\t", "#", "}"))):
            i += 1
            continue
        # Find the opening brace (a Rust `fn` without a body ends with `;`).
        j, depth, opened = i, 0, False
        while j < len(clean):
            for ch in clean[j]:
                if ch == ";" and not opened and depth == 0:
                    break
                if ch == "{":
                    depth, opened = depth + 1, True
                elif ch == "}":
                    depth -= 1
            else:
                if opened and depth == 0:
                    break
                j += 1
                continue
            break
        if opened:
            found.append((m.group(1), i + 1, j - i + 1))
        i += 1
    return found


def main():
    files = subprocess.run(["git", "ls-files", "*.rs", "*.c", "*.h"], capture_output=True,
                           text=True, check=True).stdout.split()
    bad = []
    for path in files:
        if path.startswith(SKIP) or path in EXEMPT_FILES:
            continue
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().split("\n")
        if len(lines) > MAX_FILE:
            bad.append(f"{path}: {len(lines)} lines (limit {MAX_FILE})")
        for name, line, length in functions(lines, path.endswith((".c", ".h"))):
            if length > MAX_FN and name not in EXEMPT:
                bad.append(f"{path}:{line}: fn {name} is {length} lines (limit {MAX_FN})")
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
