#!/usr/bin/env python3
"""Fails when a function in src/ or apps/ is longer than the limit, or long without a reason.

A function's length is the number of lines from the line of its opening brace to the line of its
closing one (lambdas and local classes count toward the function that holds them). The rule
(docs/architecture.md, "Conventions"):
  - no function over MAX lines (120);
  - a function over REASON lines (80) has a comment saying why it stays whole: a line starting
    `// Long:` within the three lines above its signature or the first three of its body.

The scanner is lexical, not a C++ parser: it removes comments, string and character literals
(raw strings too), then treats a `{` at namespace or class depth as a function body when the text
before it ends in a parameter list (`)`, maybe followed by qualifiers, a trailing return type or a
constructor's initializer list). That is enough for this codebase's style, and a test below checks
it on a sample with each of those shapes.

  tests/check_function_length.py [REPO_ROOT]        list the offenders, exit 1 if any
  tests/check_function_length.py --self-test        the scanner on known shapes
  tests/check_function_length.py --list N [ROOT]    every function over N lines, longest first
"""
import pathlib
import re
import sys

MAX = 120
REASON = 80

_NOT_FUNCTION = re.compile(r"\b(namespace|class|struct|union|enum)\b[^;(){}]*$|\bextern\s*$|=\s*$|\b(if|for|while|switch|catch)\s*\(.*\)\s*$")


def strip(text):
    """The text with comments and literals blanked (newlines kept, so line numbers stay)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator: 1'000'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _header_of(code, brace):
    """The statement text before the brace at `brace`: back to the previous ; { or } at this depth."""
    j, depth = brace - 1, 0
    while j >= 0:
        ch = code[j]
        if ch == "}" and depth == 0:
            # A brace initializer in the statement (`w_{v}` in an initializer list) is part of it.
            k, d = j - 1, 1
            while k >= 0 and d:
                d += {"}": 1, "{": -1}.get(code[k], 0)
                k -= 1
            if k >= 0 and (code[k].isalnum() or code[k] in "_>"):
                j = k
                continue
            break
        if ch in ")]":
            depth += 1
        elif ch in "([":
            depth -= 1
        elif depth == 0 and ch in ";{}":
            break
        j -= 1
    return code[j + 1:brace]


def _is_function(header):
    h = " ".join(header.split())
    if not h or "(" not in h or _NOT_FUNCTION.search(h):
        return False
    # Drop a constructor's initializer list: `) : a_(x), b_{y}` -> `)`.
    h = re.sub(r"\)\s*:(?!:).*$", ")", h)
    # Drop qualifiers and a trailing return type after the parameter list.
    h = re.sub(r"\)\s*(const|noexcept(\(.*\))?|override|final|mutable|&&?|->\s*[\w:<>,\s\*&]+|\s)*$", ")", h)
    return h.endswith(")") and not h.rstrip(")").rstrip().endswith("operator")


def functions(text):
    """(name, first_line, length, has_reason) for each function body at namespace or class depth."""
    code = strip(text)
    lines = text.splitlines()
    found, stack = [], []  # stack of (kind, brace offset); kind 'f' marks a function body
    for i, ch in enumerate(code):
        if ch == "{":
            inside_function = any(k == "f" for k, _ in stack)
            kind = "b"
            brace_init = i > 0 and (code[i - 1].isalnum() or code[i - 1] in "_>")
            if not inside_function and not brace_init and _is_function(_header_of(code, i)):
                kind = "f"
            stack.append((kind, i))
        elif ch == "}" and stack:
            kind, start = stack.pop()
            if kind == "f" and not any(k == "f" for k, _ in stack):
                first = code.count("\n", 0, start) + 1
                last = code.count("\n", 0, i) + 1
                raw = _header_of(code, start)
                header = " ".join(raw.split())
                name = re.sub(r"\s*\(.*$", "", header).split(" ")[-1] if header else "?"
                sig = code.count("\n", 0, start - len(raw.lstrip())) + 1  # the signature's first line
                near = lines[max(0, sig - 4):first + 3]
                reason = any(re.match(r"\s*// Long:", ln) for ln in near)
                found.append((name, first, last - first + 1, reason))
    return found


def sources(root):
    for top in ("src", "apps"):
        for path in sorted((root / top).rglob("*")):
            if path.suffix in (".h", ".cpp") and path.is_file():
                yield path


def self_test():
    sample = '''
namespace a {
struct S { int f() const { return 1; } };
int g(int x) noexcept {
  auto l = [](int y) { return y; };
  if (x) { return l(x); }
  return 0;
}
S::S(int v) : v_(v), w_{v} {
  const char* s = "}{";
  char c = '{';
}
auto h() -> int {
  return R"x(}})x"[0];
}
enum class E { A, B };
int table[] = {1, 2, 3};
}  // namespace a
'''
    got = [(n, first, length) for n, first, length, _ in functions(sample)]
    want = [("f", 3, 1), ("g", 4, 5), ("S::S", 9, 4), ("h", 13, 3)]
    if got != want:
        print(f"self-test: got {got}, want {want}")
        return 1
    print("self-test: ok")
    return 0


def main(argv):
    if argv[:1] == ["--self-test"]:
        return self_test()
    listing = None
    if argv[:1] == ["--list"]:
        listing, argv = int(argv[1]), argv[2:]
    root = pathlib.Path(argv[0] if argv else pathlib.Path(__file__).resolve().parent.parent)
    rows = []
    for path in sources(root):
        for name, first, length, reason in functions(path.read_text()):
            rows.append((length, f"{path.relative_to(root)}:{first}", name, reason))
    rows.sort(reverse=True)
    if listing is not None:
        for length, where, name, reason in rows:
            if length > listing:
                print(f"{length:5d}  {where}  {name}{'  (reason given)' if reason else ''}")
        return 0
    problems = [r for r in rows if r[0] > MAX or (r[0] > REASON and not r[3])]
    for length, where, name, reason in problems:
        why = f"over {MAX} lines" if length > MAX else f"over {REASON} lines without a '// Long:' reason"
        print(f"{where}: {name} is {length} lines, {why}")
    print(f"function length: {len(rows)} functions checked, {len(problems)} too long (limit {MAX}; reason needed past {REASON})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
