#!/usr/bin/env python3
"""ARCHITECTURE.md stays current, and public headers hold public things only.

    architecture_test.py ROOT DST_BINARY

Fails, naming what is missing, when
- a header of a library (`<lib>/include/dst/<lib>/*.hpp`, `<lib>/src/*.hpp`,
  `app/*.hpp`) is not named in its row of ARCHITECTURE.md's "Public headers" table
  (`<lib>` for public ones, `<lib>, private` for the others; the engine's private
  run parts may instead be in the "One run, in parts" table);
- a `dst` subcommand (the ones `--help` lists, nested ones such as `fit synth-clm`,
  and hidden ones such as `sweep-task`, found by their `add_subcommand` in app/) has
  no `dst ...` entry in the "Commands" table;
- a script `scripts/*.py` is not named in ARCHITECTURE.md;
- a public header is neither included from outside its library (app/, bench/,
  tests/, another library) nor by a public header that is: it belongs in src/.
"""
import pathlib
import re
import subprocess
import sys


def section(text, title):
    """The lines of ARCHITECTURE.md under a heading, up to the next heading."""
    start = text.index(title)
    end = re.search(r"^#", text[start + len(title):], re.M)
    return text[start:start + len(title) + end.start()] if end else text[start:]


def table_rows(text):
    """{first cell: whole row} of the markdown tables in text."""
    rows = {}
    for line in text.splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            cells = line.split("|")
            rows[cells[1].strip()] = line
    return rows


def row(rows, label):
    """The row whose first cell is label, or starts with it and a space ("engine, private (`engine/src/`)")."""
    return next((line for first, line in rows.items() if first == label or first.startswith(label + " ")), "")


def named(name, text):
    return f"`{name}`" in text or re.search(rf"`[^`]*\b{re.escape(name)}\b[^`]*`", text) is not None


def header_problems(root, text):
    rows = table_rows(section(text, "### Public headers"))
    parts = section(text, "### One run, in parts")
    problems = []
    for lib in ("engine", "sweep", "fitter", "common"):
        for h in sorted((root / lib / "include" / "dst" / lib).glob("*.hpp")):
            if not named(h.name, row(rows, lib)):
                problems.append(f"public header {h.relative_to(root)} is not in the '{lib}' row of 'Public headers'")
        for h in sorted((root / lib / "src").glob("*.hpp")):
            private = row(rows, f"{lib}, private")
            if not (named(h.name, private) or (lib == "engine" and named(h.name, parts))):
                problems.append(f"private header {h.relative_to(root)} is not in the '{lib}, private' row "
                                "of 'Public headers'" + (" or 'One run, in parts'" if lib == "engine" else ""))
    for h in sorted((root / "app").glob("*.hpp")):
        if not named(h.name, row(rows, "app")):
            problems.append(f"header {h.relative_to(root)} is not in the 'app' row of 'Public headers'")
    return problems


def subcommands(dst, *path):
    """The subcommand names `dst PATH --help` lists."""
    out = subprocess.run([dst, *path, "--help"], capture_output=True, text=True, check=True).stdout
    listed = out.split("Subcommands:", 1)
    return [line.split()[0] for line in listed[1].splitlines() if line.startswith("  ") and line.split()] \
        if len(listed) == 2 else []


def command_problems(root, text, dst):
    commands = section(text, "### Commands")
    names = []
    for top in subcommands(dst):
        nested = [f"{top} {sub}" for sub in subcommands(dst, top)]
        names += nested or [top]  # a command made of subcommands (`dst fit`) is listed by them
    # Hidden subcommands (an empty group keeps them out of --help) are found in the source.
    listed = {n.split()[-1] for n in names} | {n.split()[0] for n in names}
    for path in sorted((root / "app").glob("*.cpp")):
        for name in re.findall(r'add_subcommand\(\s*"([\w-]+)"', path.read_text()):
            if name not in listed:
                names.append(name)
    if not names:
        return ["found no subcommand in `dst --help`"]
    return [f"command `dst {n}` is not in the 'Commands' table" for n in names if f"`dst {n}`" not in commands]


def script_problems(root, text):
    return [f"script scripts/{p.name} is not named in ARCHITECTURE.md"
            for p in sorted((root / "scripts").glob("*.py")) if not named(p.name, text)]


INCLUDE = re.compile(r'^\s*#\s*include\s*"(dst/[^"]+)"', re.M)


def publicness_problems(root):
    """Public headers used only inside their own library."""
    public = {}  # "dst/lib/name.hpp" -> library
    for lib in ("engine", "sweep", "fitter", "common"):
        for h in (root / lib / "include" / "dst" / lib).glob("*.hpp"):
            public[f"dst/{lib}/{h.name}"] = lib
    included_by = {key: set() for key in public}  # header -> files that include it
    for path in root.rglob("*"):
        parts = path.relative_to(root).parts
        if path.suffix not in (".cpp", ".hpp", ".cc", ".h") or parts[0] in ("build", "results") or \
                any(p.startswith("build") for p in parts[:1]):
            continue
        for inc in INCLUDE.findall(path.read_text(encoding="utf-8", errors="replace")):
            if inc in included_by:
                included_by[inc].add(path.relative_to(root))
    used = set()
    changed = True
    while changed:  # used outside its library, or included by a public header that is
        changed = False
        for key, lib in public.items():
            if key in used:
                continue
            for f in included_by[key]:
                rel = f.as_posix()
                outside = f.parts[0] != lib
                from_used_public = any(rel == f"{public[u]}/include/{u}" for u in used)
                if outside or from_used_public:
                    used.add(key)
                    changed = True
                    break
    return [f"public header {public[k]}/include/{k} is used only inside {public[k]}/: move it to {public[k]}/src/"
            for k in sorted(public) if k not in used]


def main(argv):
    root, dst = pathlib.Path(argv[1]), argv[2]
    text = (root / "ARCHITECTURE.md").read_text(encoding="utf-8")
    problems = (header_problems(root, text) + command_problems(root, text, dst) + script_problems(root, text)
                + publicness_problems(root))
    for p in problems:
        print("FAIL:", p)
    if problems:
        return 1
    print("ok: ARCHITECTURE.md names every header, command and script; every public header is used outside "
          "its library")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
