"""Every malformed input in test/unit/pddl_malformed/ gives exactly the error expected.txt lists."""
import os

import pytest

from rosplan_multirobot.pddl import PddlError, load_domain, load_problem, parse_domain

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "pddl_malformed")
DOORS = os.path.join(HERE, "..", "..", "domains", "doors", "domain.pddl")


def cases():
    with open(os.path.join(CORPUS, "expected.txt")) as f:
        rows = [line.rstrip("\n").split(" | ", 1) for line in f if line.strip() and not line.startswith("#")]
    return rows


def test_corpus_has_at_least_20_cases_and_every_file_is_listed():
    listed = {name for name, _ in cases()}
    on_disk = {n for n in os.listdir(CORPUS) if n.endswith(".pddl")}
    assert len(listed) >= 20
    assert listed == on_disk


@pytest.mark.parametrize("name,expected", cases())
def test_malformed_input_gives_its_error(name, expected):
    path = os.path.join(CORPUS, name)
    with pytest.raises(PddlError) as info:
        if ".domain." in name:
            load_domain(path)
        else:
            load_problem(path, load_domain(DOORS))
    assert str(info.value) == "%s:%s" % (path, expected)
    line, column, message = expected.split(":", 2)
    assert (info.value.file, info.value.line, info.value.column) == (path, int(line), int(column))
    assert info.value.message == message.strip()


def test_missing_file_is_a_pddl_error():
    with pytest.raises(PddlError, match="cannot read PDDL file: No such file"):
        load_domain(os.path.join(CORPUS, "no_such_file.pddl"))


def test_a_fifo_or_a_directory_is_refused_without_blocking(tmp_path):
    fifo = str(tmp_path / "domain.pddl")
    os.mkfifo(fifo)                     # no writer: a plain open() would wait for ever
    with pytest.raises(PddlError, match="PDDL file is not a regular file"):
        load_domain(fifo)
    with pytest.raises(PddlError, match="PDDL file is not a regular file"):
        load_domain(str(tmp_path))


def test_error_is_a_value_error_with_default_filename():
    with pytest.raises(ValueError) as info:
        parse_domain("(define (domain d) (:predicates (p ?x - thing)))")
    assert str(info.value) == "<string>:1:41: undefined type 'thing'"
