"""safe_yaml: plain data only, aliases and merge keys refused before anything is expanded, nesting
bounded, characters YAML forbids refused, every refusal a short TextFileError naming the source,
line and column -- the same with libyaml's parser and with PyYAML's own."""
import time

import pytest
import yaml

from rosplan_multirobot import safe_yaml
from rosplan_multirobot.safe_yaml import MAX_DEPTH, load_yaml, load_yaml_file
from rosplan_multirobot.textfile import TextFileError, TextProblem

# The 'billion laughs': 9 levels of 9 references, about 500 bytes, 9^9 strings once expanded.
BOMB = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    "%s: &%s [%s]\n" % (name, name, ",".join(["*" + prev] * 9))
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True))


@pytest.fixture(params=["libyaml", "pyyaml"])
def loader(request, monkeypatch):
    """Each test runs with both parsers (libyaml's counts ReaderError positions in bytes)."""
    if request.param == "libyaml":
        if safe_yaml._CParser is None:
            pytest.skip("PyYAML without libyaml")
    else:
        monkeypatch.setattr(safe_yaml, "_Loader", safe_yaml._make_loader(None))
    return request.param


def refused(text, problem, source="in.yaml"):
    with pytest.raises(TextFileError) as info:
        load_yaml(text, source)
    assert info.value.problem is problem, info.value
    assert str(info.value).startswith(source + ":")
    assert len(str(info.value)) < 400
    return info.value


def test_plain_data_loads(loader):
    text = "name: doors\nresolution: 0.5\ngrid: ['#.#', '...']\nwaypoints: {wp1: [1, 1]}\nflag: true\nnone: ~\n"
    assert load_yaml(text) == {"name": "doors", "resolution": 0.5, "grid": ["#.#", "..."],
                               "waypoints": {"wp1": [1, 1]}, "flag": True, "none": None}
    assert load_yaml("") is None and load_yaml("# only a comment\n") is None


def test_the_loader_in_use_is_libyaml_when_pyyaml_has_it():
    if safe_yaml._CParser is not None:
        assert issubclass(safe_yaml._Loader, safe_yaml._CParser)


def test_an_alias_is_refused_naming_line_and_column(loader):
    err = refused("a: &x [1, 2]\nb: *x\n", TextProblem.ALIAS)
    assert (err.line, err.column) == (2, 4)
    assert str(err) == ("in.yaml:2:4: YAML alias *x refused: aliases (and merge keys '<<: *name') are not "
                        "accepted; write the value out")


def test_a_merge_key_is_refused(loader):
    err = refused("base: &b {speed: 1}\nrobot:\n  <<: *b\n  name: r1\n", TextProblem.ALIAS)
    assert (err.line, err.column) == (3, 7)


def test_an_anchor_nothing_refers_to_is_harmless(loader):
    assert load_yaml("a: &x 1\nb: 2\n") == {"a": 1, "b": 2}


def test_the_billion_laughs_is_refused_at_once_with_a_short_message(loader):
    assert len(BOMB) < 600
    start = time.monotonic()
    err = refused(BOMB, TextProblem.ALIAS, "bomb.yaml")
    assert time.monotonic() - start < 1.0
    assert str(err).startswith("bomb.yaml:2:")
    with pytest.raises(yaml.YAMLError):         # what it is: yaml.safe_load would expand it
        yaml.safe_load("a: &a [1]\nb: *c\n")


@pytest.mark.parametrize("kind", ["[", "{k: "])
def test_nesting_is_bounded(loader, kind):
    close = "]" if kind == "[" else "}"
    ok = kind * MAX_DEPTH + "1" + close * MAX_DEPTH
    assert load_yaml(ok) is not None
    err = refused(kind * (MAX_DEPTH + 1) + "1" + close * (MAX_DEPTH + 1), TextProblem.TOO_DEEP)
    assert str(err) == "in.yaml:1:%d: nested deeper than %d levels" % (len(kind) * MAX_DEPTH + 1, MAX_DEPTH)


def test_a_million_deep_nesting_is_refused_not_a_recursion_error(loader):
    refused("[" * 1_000_000, TextProblem.TOO_DEEP)


@pytest.mark.parametrize("text,line,column,char", [
    ("a: 1\n\x00", 2, 1, 0),
    ('a: "x\x01"', 1, 6, 1),
    ("caf\u00e9\u00e9\u00e9: b\x07\n", 1, 10, 7),     # after multi-byte characters: columns in characters
    ("a: 1\nb: \x1b[31mred\n", 2, 4, 0x1B),          # a terminal escape
])
def test_nul_and_control_characters_are_refused_with_their_position(loader, text, line, column, char):
    err = refused(text, TextProblem.NOT_PRINTABLE)
    assert (err.line, err.column) == (line, column)
    assert "character #x%04x is not allowed in YAML" % char in str(err)


def test_syntax_errors_name_the_line(loader):
    err = refused("a: 1\nb: [1, 2\nc: 3\n", TextProblem.SYNTAX)
    assert err.line >= 2 and "not valid YAML" in str(err)
    refused("a: 1\n---\nb: 2\n", TextProblem.SYNTAX)            # one document per file


@pytest.mark.parametrize("text", ["!!python/object/apply:os.system ['true']", "a: !!python/name:os.system ''",
                                  "a: !custom 1"])
def test_tags_beyond_plain_data_are_refused(loader, text):
    err = refused(text, TextProblem.SYNTAX)
    assert "could not determine a constructor" in str(err)


def test_an_integer_python_will_not_convert_is_a_syntax_error(loader):
    err = refused("x: 1" + "9" * 5000, TextProblem.SYNTAX)
    assert len(str(err)) < 400


def test_a_lone_surrogate_is_refused():
    # JSON can carry '\ud800'; libyaml sees it as text that is not Unicode, PyYAML as a
    # character it does not print: a TextFileError either way
    with pytest.raises(TextFileError) as info:
        load_yaml("a: b\ud800", "upload x.yaml")
    assert info.value.problem in (TextProblem.NOT_UTF8, TextProblem.NOT_PRINTABLE)
    assert (info.value.line, info.value.column) == (1, 5)


def test_a_file_with_invalid_utf8_names_file_line_and_column(tmp_path, loader):
    path = tmp_path / "scenario.yaml"
    path.write_bytes(b"name: probe\nworld: caf\xe9.yaml\n")
    with pytest.raises(TextFileError) as info:
        load_yaml_file(str(path), what="scenario file")
    assert str(info.value) == "%s:2:11: not valid UTF-8 (byte 0xe9); save the file as UTF-8" % path


def test_a_file_past_the_size_bound_is_refused_unread(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_bytes(b"a: 1\n" * 1000)
    with pytest.raises(TextFileError) as info:
        load_yaml_file(str(path), max_bytes=4999, what="world file")
    assert info.value.problem is TextProblem.TOO_LARGE
    assert load_yaml_file(str(path), max_bytes=5000) == {"a": 1}
