#!/usr/bin/env python3
"""scripts/lint_sizes.py finds what it claims: a long file, a long function (with
a class member and a namespace around it), nothing in tests/ folders, nothing for
preprocessor lines, braces in strings or comments; --allow lists without failing; the
same limits for common/ and for the Python of scripts/ and python/ (a long def, a
long module, nothing in their tests/ folders)."""
import pathlib
import subprocess
import sys
import tempfile

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "lint_sizes.py"


def run(root, *args):
    p = subprocess.run([sys.executable, str(SCRIPT), *args, str(root)], capture_output=True, text=True)
    return p.returncode, p.stdout


def main():
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        (root / "engine" / "src").mkdir(parents=True)
        (root / "engine" / "tests").mkdir(parents=True)
        body = "".join(f"  x += {k};\n" for k in range(12))
        long_fn = "#if defined(X)\n#endif\nnamespace dst {\nstruct S {\n  int Long() {\n    int x = 0;\n" + body + \
                  '    const char* s = "{{{"; // }}}\n    return x;\n  }\n};\nint Short() { return 1; }\n}\n'
        (root / "engine" / "src" / "a.cpp").write_text(long_fn)
        (root / "engine" / "src" / "big.hpp").write_text("// line\n" * 30)
        (root / "engine" / "tests" / "t.cpp").write_text(long_fn + "// line\n" * 30)
        (root / "common" / "include").mkdir(parents=True)
        (root / "common" / "include" / "c.hpp").write_text(long_fn)
        long_def = "def long_one(x):\n" + "".join(f"    x += {k}\n" for k in range(12)) + "    return x\n\n\n" \
                   "def short_one():\n    return 1\n"
        for folder in ("scripts/figures", "python/pkg", "python/tests"):
            (root / folder).mkdir(parents=True)
            (root / folder / "m.py").write_text(long_def)
        (root / "scripts" / "big.py").write_text("# line\n" * 30)
        code, out = run(root, "--max-file-lines", "25", "--max-function-lines", "10")
        assert code == 1, (code, out)
        assert "common/include/c.hpp:5: function Long has 17 lines (limit 10)" in out, out
        assert "scripts/figures/m.py:1: function long_one has 14 lines (limit 10)" in out, out
        assert "python/pkg/m.py:1: function long_one has 14 lines (limit 10)" in out, out
        assert "scripts/big.py:1: file has 30 lines (limit 25)" in out, out
        assert "short_one" not in out and "python/tests" not in out, out
        assert "engine/src/a.cpp:5: function Long has 17 lines (limit 10)" in out, out
        assert "engine/src/big.hpp:1: file has 30 lines (limit 25)" in out, out
        assert "Short" not in out and "tests/" not in out and "defined" not in out, out
        code, out = run(root, "--max-file-lines", "25", "--max-function-lines", "20")
        assert code == 1 and "Long" not in out, out
        code, out = run(root, "--max-file-lines", "25", "--max-function-lines", "10",
                        "--allow", "engine/src/a.cpp", "--allow", "engine/src/big.hpp", "--allow", "common/include/c.hpp",
                        "--allow", "scripts/figures/m.py", "--allow", "python/pkg/m.py", "--allow", "scripts/big.py")
        assert code == 0 and out.count("[allowed]") == 6, (code, out)
    print("ok")


if __name__ == "__main__":
    main()
