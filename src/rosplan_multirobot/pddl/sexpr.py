"""S-expression reader for PDDL text; every symbol and list remembers where it started."""
from typing import List, Optional, Union

from .errors import PddlError

# The deepest nesting of parentheses accepted. Real domains and problems stay far below it; the
# readers that walk the parsed trees recurse once or twice per level, so a bound here keeps every
# one of them within Python's stack.
MAX_DEPTH = 100


class Sym(str):
    """A lower-cased PDDL symbol with its source position."""
    line = 0
    column = 0


class SList(List[Union[Sym, "SList"]]):
    """A parenthesised list with the position of its opening parenthesis."""
    line = 0
    column = 0


# What the reader gives: a symbol or a list of nodes.
Node = Union[Sym, SList]


def _open_list(stack: List[SList], ended: bool, filename: str, line: int, column: int) -> None:
    """A '(' at line:column: a new list inside the innermost open one (`ended`: the top-level
    list is complete already)."""
    if ended and not stack:
        raise PddlError("unexpected text after the end of the definition", filename, line, column)
    node = SList()
    node.line, node.column = line, column
    if len(stack) >= MAX_DEPTH:
        raise PddlError("parentheses nested deeper than %d levels" % MAX_DEPTH, filename, line, column)
    if stack:
        stack[-1].append(node)
    stack.append(node)


def read_sexpr(text: str, filename: str = "<string>") -> SList:
    """Parse text holding exactly one top-level list (comments start with ';')."""
    stack: List[SList] = []
    top: Optional[SList] = None
    line, column = 1, 1
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            line += 1
            column = 1
            i += 1
            continue
        if ch.isspace():
            i += 1
            column += 1
            continue
        if ch == ";":
            while i < n and text[i] != "\n":
                i += 1
            continue
        if ch == "(":
            _open_list(stack, top is not None, filename, line, column)
            i += 1
            column += 1
            continue
        if ch == ")":
            if not stack:
                raise PddlError("unbalanced ')' with no matching '('", filename, line, column)
            done = stack.pop()
            if not stack:
                top = done
            i += 1
            column += 1
            continue
        start = i
        while i < n and not text[i].isspace() and text[i] not in "();":
            i += 1
        sym = Sym(text[start:i].lower())
        sym.line, sym.column = line, column
        column += i - start
        if not stack:
            raise PddlError("unexpected symbol '%s' outside any list" % sym, filename, sym.line, sym.column)
        stack[-1].append(sym)
    if stack:
        opened = stack[-1]
        raise PddlError("unexpected end of file: the '(' opened here is never closed",
                        filename, opened.line, opened.column)
    if top is None:
        raise PddlError("empty input: expected '(define ...)'", filename, 1, 1)
    return top
