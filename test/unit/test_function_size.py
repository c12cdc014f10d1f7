"""No function of the package is longer than 80 lines (issue 29 item 4), read with ast.

A function's length runs from its `def` line to its last line, the functions nested in it
included: a closure factory of 170 lines is one function of 170 lines to read.
"""
import ast
from pathlib import Path
from typing import List, Tuple

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "rosplan_multirobot"
MAX_LINES = 80
# Folders of the package not held to the bound yet; remove a name once the folder passes.
EXEMPT: Tuple[str, ...] = ()

Long = Tuple[str, str, int, int]    # (file, function, line of its def, length in lines)


def long_functions(source: str, filename: str, max_lines: int = MAX_LINES) -> List[Long]:
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            assert node.end_lineno is not None
            length = node.end_lineno - node.lineno + 1
            if length > max_lines:
                found.append((filename, node.name, node.lineno, length))
    return found


def package_long_functions() -> List[Long]:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE)
        if relative.parts[0] in EXEMPT:
            continue
        found.extend(long_functions(path.read_text(encoding="utf-8"), str(relative)))
    return found


def test_no_function_of_the_package_is_over_80_lines():
    found = package_long_functions()
    assert found == [], "functions over %d lines (split them into named helpers):\n%s" % (
        MAX_LINES, "\n".join("  %s:%d %s: %d lines" % (f, line, name, n) for f, name, line, n in found))


def test_the_check_finds_a_long_function_and_counts_its_nested_functions():
    body = "".join("    x%d = %d\n" % (i, i) for i in range(78))
    source = "def outer():\n    def inner():\n        pass\n" + body + "\n\ndef short():\n    pass\n"
    assert long_functions(source, "m.py") == [("m.py", "outer", 1, 81)]
    assert long_functions(source, "m.py", max_lines=81) == []


def test_the_exempt_folders_exist():
    # A folder renamed away would leave its name here exempting nothing.
    assert all((PACKAGE / name).is_dir() for name in EXEMPT)
