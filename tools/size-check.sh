#!/usr/bin/env bash
# Size gate: no Rust source file over 900 lines and no function over 150 lines, tests exempt.
# Test code is a file under a `tests/` folder, a `tests.rs`, or an inline `#[cfg(test)]` module
# (its lines do not count towards the file). Prints the longest file and function either way;
# exits 1 on a violation. Usage: tools/size-check.sh [MAX_FILE_LINES] [MAX_FN_LINES]
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 - "${1:-900}" "${2:-150}" <<'PY'
import re, subprocess, sys

max_file, max_fn = int(sys.argv[1]), int(sys.argv[2])
files = subprocess.run(["git", "ls-files", "*.rs"], capture_output=True, text=True, check=True).stdout.split()

def is_test_file(path):
    parts = path.split("/")
    return "tests" in parts[:-1] or parts[-1] == "tests.rs" or path.startswith("fuzz/")

def strip(text):
    """Blank out comments, strings and char literals (keeping newlines) so braces are code."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j): depth += 1; j += 2
                elif text.startswith("*/", j): depth -= 1; j += 2
                else: j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif re.match(r'(b|c)?r#*"', text[i:i + 12]) and (i == 0 or not (text[i-1].isalnum() or text[i-1] == "_")):
            m = re.match(r'(b|c)?r(#*)"', text[i:])
            end = text.find('"' + m.group(2), i + m.end())
            j = n if end < 0 else end + 1 + len(m.group(2))
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c == "'":
            m = re.match(r"'(\\(x..|u\{[0-9a-fA-F]+\}|.)|[^\\'])'", text[i:])
            if m:
                out.append(" " * m.end()); i += m.end()
            else:  # a lifetime or label
                out.append(c); i += 1
        else:
            out.append(c); i += 1
    return "".join(out)

fn_re = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")
violations, longest_file, longest_fn = [], (0, ""), (0, "")
for path in files:
    if is_test_file(path):
        continue
    code = strip(open(path, encoding="utf-8").read())
    lines = code.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    # Inline test modules: from `#[cfg(test)]` through the end of the item that follows.
    test_lines, depth, in_test, opened = set(), 0, False, False
    counted, fns, stack = 0, [], []
    for no, line in enumerate(lines, 1):
        if not in_test and re.match(r"\s*#\[cfg\(test\)\]", line):
            in_test, opened, test_depth = True, False, depth
        if in_test:
            test_lines.add(no)
        for m in fn_re.finditer(line):
            if not in_test:
                stack.append([m.group(1), no, None])
        for ch in line:
            if ch == "{":
                depth += 1
                if in_test: opened = True
                for f in stack:
                    if f[2] is None: f[2] = depth
            elif ch == "}":
                for f in list(stack):
                    if f[2] == depth:
                        fns.append((no - f[1] + 1, f"{path}:{f[1]} {f[0]}"))
                        stack.remove(f)
                depth -= 1
            elif ch == ";":
                # A declaration without a body (trait method, extern fn).
                stack[:] = [f for f in stack if f[2] is not None]
        if in_test and opened and depth == test_depth:
            in_test = False
        elif in_test and not opened and line.rstrip().endswith(";") and not line.strip().startswith("#"):
            in_test = False  # `#[cfg(test)] use ...;` and the like
    size = len(lines) - len(test_lines)
    if size > longest_file[0]:
        longest_file = (size, path)
    if size > max_file:
        violations.append(f"{path}: {size} lines outside tests (limit {max_file})")
    for length, name in fns:
        if length > longest_fn[0]:
            longest_fn = (length, name)
        if length > max_fn:
            violations.append(f"{name}: {length} lines (limit {max_fn})")

print(f"size-check: longest file {longest_file[1]} ({longest_file[0]} lines outside tests), "
      f"longest function {longest_fn[1]} ({longest_fn[0]} lines)")
for v in violations:
    print("size-check: " + v)
sys.exit(1 if violations else 0)
PY
