#!/usr/bin/env python3
"""Lists C++ source files and functions longer than the project's limits.

    lint_sizes.py [--max-file-lines 600] [--max-function-lines 100]
                  [--allow PATH ...] [ROOT]

Scans the C++ of engine/, sweep/, fitter/, common/, app/ and bench/ and the
Python of scripts/ and python/ under ROOT (default: the repository holding this
script), skipping tests/ folders (tests may be long). Prints one line per
offender, "path:line: what", and exits 1 if any offender is outside the --allow
list (paths relative to ROOT), 0 otherwise.

C++ functions are found by brace matching with comments, strings and character
literals and preprocessor lines removed: a '{' at namespace or class scope whose header has a '(' opens
a function (lambdas and local blocks count toward the function that holds
them). The count is the lines from the line of '{' to the line of its '}'.
Python functions are found by the ast module: the lines from `def` to the end of
the body (nested functions count toward the one that holds them, and are listed
on their own when they are long too).
"""
import argparse
import ast
import pathlib
import re
import sys

SOURCE_DIRS = ("engine", "sweep", "fitter", "common", "app", "bench")
SUFFIXES = (".cpp", ".hpp", ".h", ".cc")
PYTHON_DIRS = ("scripts", "python")


def strip_comments_and_literals(text):
    """The text with comments, string and char literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        at_line_start = text[text.rfind("\n", 0, i) + 1:i].strip() == ""
        if c == "#" and at_line_start:
            # A preprocessor line (with its continuations): no braces or headers.
            j = i
            while True:
                j = text.find("\n", j)
                if j < 0 or text[j - 1] != "\\":
                    break
                j += 1
            j = n if j < 0 else j
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            open_paren = text.find("(", i + 2)
            delimiter = text[i + 2:open_paren]
            end = text.find(")" + delimiter + '"', open_paren)
            end = n if end < 0 else end + len(delimiter) + 2
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
        elif c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            # A ' after a digit or letter is a digit separator (1'000), not a literal.
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c + "\n" * text.count("\n", i, j))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


SCOPE_KEYWORDS = re.compile(r"\b(namespace|extern\s*\"\")")
TYPE_KEYWORDS = re.compile(r"^(template\s*<.*>\s*)?(class|struct|union|enum)\b", re.S)


def functions(text):
    """(name, first line, line count) of every function body in the text."""
    code = strip_comments_and_literals(text)
    stack = []  # (kind, line, name) of the open blocks
    header_start = 0
    line = 1
    found = []
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c in ";":
            if not stack or stack[-1][0] in ("scope", "type"):
                header_start = i + 1
        elif c == "{":
            if stack and stack[-1][0] not in ("scope", "type"):
                stack.append(("block", line, ""))
                continue
            header = " ".join(code[header_start:i].split())
            if SCOPE_KEYWORDS.search(header) and "(" not in header:
                kind = "scope"
            elif TYPE_KEYWORDS.match(header):
                kind = "type"
            elif "(" in header and not header.endswith("="):
                kind = "function"
            else:
                kind = "block"
            name = header.split("(")[0].split()[-1] if kind == "function" and header.split("(")[0].split() else header
            stack.append((kind, line, name))
            header_start = i + 1
        elif c == "}":
            if not stack:
                continue
            kind, first, name = stack.pop()
            if kind == "function":
                found.append((name, first, line - first + 1))
            if not stack or stack[-1][0] in ("scope", "type"):
                header_start = i + 1
    return found


def python_functions(text):
    """(name, first line, line count) of every function in a Python source."""
    return [(node.name, node.lineno, node.end_lineno - node.lineno + 1)
            for node in ast.walk(ast.parse(text))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))]


def sources(root):
    """(path, function finder) of every file the limits apply to, outside tests/ folders."""
    for folders, suffixes, finder in ((SOURCE_DIRS, SUFFIXES, functions), (PYTHON_DIRS, (".py",), python_functions)):
        for folder in folders:
            for path in sorted((root / folder).rglob("*")):
                if path.suffix in suffixes and "tests" not in path.relative_to(root).parts:
                    yield path, finder


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", nargs="?", default=str(pathlib.Path(__file__).resolve().parent.parent))
    parser.add_argument("--max-file-lines", type=int, default=600)
    parser.add_argument("--max-function-lines", type=int, default=100)
    parser.add_argument("--allow", action="append", default=[], help="a path (relative to root) whose offences are listed but do not fail")
    args = parser.parse_args(argv)
    root = pathlib.Path(args.root)
    failing = 0
    for path, finder in sources(root):
        relative = path.relative_to(root).as_posix()
        text = path.read_text(encoding="utf-8", errors="replace")
        offences = []
        lines = text.count("\n")
        if lines > args.max_file_lines:
            offences.append(f"{relative}:1: file has {lines} lines (limit {args.max_file_lines})")
        for name, first, count in sorted(finder(text), key=lambda f: f[1]):
            if count > args.max_function_lines:
                offences.append(f"{relative}:{first}: function {name} has {count} lines "
                                f"(limit {args.max_function_lines})")
        allowed = relative in args.allow
        for offence in offences:
            print(offence + (" [allowed]" if allowed else ""))
        if not allowed:
            failing += len(offences)
    if failing:
        print(f"{failing} offence(s) over the limits")
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
