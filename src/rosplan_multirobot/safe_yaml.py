"""The one YAML reader of the project (world files, scenario files, the GUI's uploads, YAML given
in parameters): PyYAML's safe constructor (plain data only), with aliases refused and nesting
bounded, so that a few hundred bytes cannot expand into gigabytes (an alias bomb) or recurse
until the interpreter's stack runs out. Every refusal is a TextFileError naming the file (or
source), the line and column, and why; the message is clipped.

    data = load_yaml_file("worlds/doors.yaml", max_bytes=64 << 20)
    data = load_yaml(text, "upload world.yaml")

Aliases (`*name`, merge keys `<<: *name`) are refused rather than bounded: none of the files the
project reads needs them, and a bound on the expanded size would still let each request cost
that bound. An anchor that nothing refers to is harmless and accepted.
"""
from __future__ import annotations

from typing import Any, Optional

import yaml

from .textfile import TextFileError, TextProblem, position, read_text

# Nesting of sequences and mappings a file may have (the project's files need fewer than 8).
MAX_DEPTH = 64
# Default size bound of load_yaml_file (a world file passes its own, larger one).
MAX_YAML_BYTES = 16 * 1024 * 1024

# PyYAML's classes are reached through the package (yaml.composer.Composer, ...): it has no type
# information, so every one is Any, and subclassing them is what the type ignores below allow.


class _Refused(Exception):
    def __init__(self, problem: TextProblem, reason: str, mark: Any) -> None:
        super().__init__(reason)
        self.problem, self.reason, self.mark = problem, reason, mark


class _CheckingComposer(yaml.composer.Composer):  # type: ignore[misc]
    """Composer that refuses aliases and nesting deeper than MAX_DEPTH as it reads events, before
    anything is expanded or constructed."""

    def __init__(self) -> None:
        super().__init__()
        self.depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            raise _Refused(TextProblem.ALIAS, "YAML alias *%s refused: aliases (and merge keys "
                           "'<<: *name') are not accepted; write the value out" % event.anchor,
                           event.start_mark)
        if not isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            return super().compose_node(parent, index)
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _Refused(TextProblem.TOO_DEEP, "nested deeper than %d levels" % MAX_DEPTH,
                           event.start_mark)
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


# libyaml's parser when PyYAML was built with it (large world grids read several times faster).
# yaml.cyaml does not export CParser itself, hence the lookup in the module.
_CParser: Any = getattr(getattr(yaml, "cyaml", None), "CParser", None)


def _make_loader(c_parser: Any) -> Any:
    """The loader class: over libyaml's parser c_parser, or PyYAML's own when it is None."""
    # (each line naming a PyYAML class as a base carries the type ignore: they are Any)
    if c_parser is not None:
        # The checking composer comes first in the bases: its Python get_single_node and
        # compose_node replace the C parser's own composer (which resolves aliases in C), and
        # read the C parser's events through get_event/peek_event.
        class CLoader(_CheckingComposer, c_parser,  # type: ignore[misc]
                      yaml.constructor.SafeConstructor,  # type: ignore[misc]
                      yaml.resolver.Resolver):  # type: ignore[misc]
            def __init__(self, stream: str) -> None:
                c_parser.__init__(self, stream)
                _CheckingComposer.__init__(self)
                yaml.constructor.SafeConstructor.__init__(self)
                yaml.resolver.Resolver.__init__(self)
        return CLoader

    class PyLoader(yaml.reader.Reader, yaml.scanner.Scanner,  # type: ignore[misc]
                   yaml.parser.Parser, _CheckingComposer,  # type: ignore[misc]
                   yaml.constructor.SafeConstructor, yaml.resolver.Resolver):  # type: ignore[misc]
        def __init__(self, stream: str) -> None:
            yaml.reader.Reader.__init__(self, stream)
            yaml.scanner.Scanner.__init__(self)
            yaml.parser.Parser.__init__(self)
            _CheckingComposer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
    return PyLoader


_Loader = _make_loader(_CParser)


def _where(text: str, mark: Any) -> tuple[int, int]:
    if mark is None:
        return 0, 0
    return int(mark.line) + 1, int(mark.column) + 1


def _char_offset(text: str, offset: Any, loader_class: Any) -> int:
    """The character offset in text of a ReaderError's position: libyaml counts bytes of the
    UTF-8 text, PyYAML's own reader characters."""
    if offset is None:
        return 0
    if issubclass(loader_class, yaml.reader.Reader):
        return int(offset)
    return len(text.encode("utf-8", "surrogatepass")[:int(offset)].decode("utf-8", "ignore"))


def load_yaml(text: str, source: str = "<string>") -> Any:
    """The plain data of one YAML document; TextFileError (with `source`, line and column) for
    invalid YAML, aliases, nesting deeper than MAX_DEPTH or characters YAML does not allow."""
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        return loader.construct_document(node) if node is not None else None
    except _Refused as e:
        line, column = _where(text, e.mark)
        raise TextFileError(e.problem, e.reason, source, line, column) from None
    except yaml.reader.ReaderError as e:
        line, column = position(text, _char_offset(text, e.position, _Loader))
        char = e.character if isinstance(e.character, int) else ord(str(e.character)[:1] or "?")
        raise TextFileError(TextProblem.NOT_PRINTABLE, "character #x%04x is not allowed in YAML"
                            % char, source, line, column) from None
    except yaml.MarkedYAMLError as e:
        line, column = _where(text, e.problem_mark or e.context_mark)
        reason = "not valid YAML: %s" % " ".join(p for p in (e.context, e.problem) if p)
        raise TextFileError(TextProblem.SYNTAX, reason, source, line, column) from None
    except UnicodeEncodeError as e:   # a lone surrogate (a str from JSON may hold one)
        line, column = position(text, e.start)
        raise TextFileError(TextProblem.NOT_UTF8, "not valid Unicode (a lone surrogate "
                            "\\u%04x)" % ord(text[e.start]), source, line, column) from None
    except (yaml.YAMLError, ValueError, OverflowError) as e:
        # ValueError: e.g. an integer of more digits than Python converts
        raise TextFileError(TextProblem.SYNTAX, "not valid YAML: %s" % e, source) from None
    finally:
        if loader is not None:
            loader.dispose()


def load_yaml_file(path: str, max_bytes: Optional[int] = MAX_YAML_BYTES,
                   what: str = "YAML file") -> Any:
    """load_yaml of the UTF-8 text of the regular file at path, of at most max_bytes."""
    return load_yaml(read_text(path, max_bytes, what), path)
