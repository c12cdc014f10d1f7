"""Issue 27's done-when check as a test: the doors domain's names (the drive goto_waypoint, the
predicates robot_at and connected, the robot key v) appear in the code of src/ only in
pddl/vocabulary.py, its defaults; every other module asks a Vocabulary. Comments and docstrings,
which explain with the doors domain's names, are not code; ROS node and executable names such as
goto_waypoint_interface are other names (a whole-word match of goto_waypoint misses them)."""
import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "rosplan_multirobot"
VOCABULARY = SRC / "pddl" / "vocabulary.py"
SEED_NAMES = re.compile(r"\b(goto_waypoint|robot_at|connected)\b")
ROBOT_KEYS = {"v", "?v"}


def docstrings(tree):
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0] if node.body else None
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                found.add(id(first.value))
    return found


def seed_literals(path):
    """(line, text) of each string literal of path (docstrings aside) that names a seed name."""
    tree = ast.parse(path.read_text(), str(path))
    skip = docstrings(tree)
    return [(node.lineno, node.value) for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in skip
            and (SEED_NAMES.search(node.value) or node.value in ROBOT_KEYS)]


def test_only_the_vocabulary_spells_the_seed_names():
    found = ["%s:%d: %r" % (p.relative_to(ROOT), line, text[:80])
             for p in sorted(SRC.rglob("*.py")) if p != VOCABULARY
             for line, text in seed_literals(p)]
    assert found == []


def test_the_check_sees_the_vocabularys_own_defaults():
    # the defaults are where the names live: a check that found nothing there would find nothing
    texts = {text for _, text in seed_literals(VOCABULARY)}
    assert {"goto_waypoint", "robot_at", "connected", "v"} <= texts


def test_the_page_spells_none_of_them():
    for page in sorted((SRC / "gui" / "static").iterdir()):
        text = page.read_text()
        assert SEED_NAMES.search(text) is None and '"v"' not in text, page.name
