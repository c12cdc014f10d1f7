"""textfile: the one reader of the project's text input files. Invalid UTF-8 is an error naming
file, line and column (in characters); FIFOs, directories and devices are refused without
blocking; the size bound holds; paths in messages cannot forge log lines."""
import os
import threading

import pytest

from rosplan_multirobot.textfile import (
    TextFileError,
    TextProblem,
    clip_message,
    decode_utf8,
    position,
    read_text,
    shown_path,
)


def write(tmp_path, data, name="in.yaml"):
    path = tmp_path / name
    path.write_bytes(data)
    return str(path)


def refused(path, problem, **kwargs):
    with pytest.raises(TextFileError) as info:
        read_text(path, **kwargs)
    assert info.value.problem is problem, info.value
    assert info.value.file == path
    return info.value


def test_utf8_text_is_read_as_is(tmp_path):
    text = "name: caf\u00e9\ngrid: ['#.#']\n\u00fcber: \u2603\n"
    assert read_text(write(tmp_path, text.encode("utf-8"))) == text


@pytest.mark.parametrize("data,line,column,byte", [
    (b"name: x\ngrid: [\xff]\n", 2, 8, 0xFF),                 # a byte no UTF-8 text holds
    (b"a: 1\nb: 2\n# caf\xe9\n", 3, 6, 0xE9),                # Latin-1 saved as is
    (b"\xc3\xa9\xc3\xa9\xc3\xa9 \xc3\x28\n", 1, 5, 0xC3),   # columns count characters, not bytes
    (b"a: b\xc3", 1, 5, 0xC3),                              # a sequence cut off at the end
    (b"\xed\xa0\x80\n", 1, 1, 0xED),                        # an encoded surrogate
])
def test_invalid_utf8_names_file_line_and_column(tmp_path, data, line, column, byte):
    path = write(tmp_path, data)
    err = refused(path, TextProblem.NOT_UTF8)
    assert (err.line, err.column) == (line, column)
    assert str(err) == "%s:%d:%d: not valid UTF-8 (byte 0x%02x); save the file as UTF-8" % (path, line, column, byte)
    assert isinstance(err, ValueError) and not isinstance(err, UnicodeDecodeError)


def test_decode_utf8_alone_gives_the_same_position():
    with pytest.raises(TextFileError) as info:
        decode_utf8(b"ok\nok\n\xfe", "upload x.yaml")
    assert str(info.value).startswith("upload x.yaml:3:1: not valid UTF-8")


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    path = str(tmp_path / "world.yaml")
    os.mkfifo(path)
    result = []
    reader = threading.Thread(target=lambda: result.append(pytest.raises(TextFileError, read_text, path)),
                              daemon=True)
    reader.start()
    reader.join(5.0)
    assert not reader.is_alive(), "read_text blocked on a FIFO"
    err = result[0].value
    assert err.problem is TextProblem.NOT_REGULAR and str(err) == "%s: file is not a regular file" % path


def test_a_directory_and_a_device_are_refused(tmp_path):
    refused(str(tmp_path), TextProblem.NOT_REGULAR)
    refused("/dev/zero", TextProblem.NOT_REGULAR)   # would otherwise read for ever


def test_the_size_bound_holds(tmp_path):
    path = write(tmp_path, b"x" * 1000)
    assert len(read_text(path, max_bytes=1000)) == 1000
    err = refused(path, TextProblem.TOO_LARGE, max_bytes=999, what="world file")
    assert str(err) == "%s: 1000 bytes: a world file may have at most 999" % path


def test_missing_file_and_bad_paths_are_unreadable(tmp_path):
    err = refused(str(tmp_path / "none.yaml"), TextProblem.UNREADABLE, what="scenario file")
    assert str(err).endswith("none.yaml: cannot read scenario file: No such file or directory")
    err = refused(str(tmp_path / "a\x00b.yaml"), TextProblem.UNREADABLE)
    assert "\\x00" in str(err) and "\x00" not in str(err)


def test_a_path_cannot_forge_a_log_line(tmp_path):
    path = write(tmp_path, b"\xff", name="x\n[FATAL] forged.yaml")
    err = refused(path, TextProblem.NOT_UTF8)
    assert "\n" not in str(err) and "x\\x0a[FATAL] forged.yaml:1:1" in str(err)
    assert shown_path("a\tb\x7f") == "a\\x09b\\x7f"


def test_messages_are_clipped():
    assert clip_message("abc", 3) == "abc"
    assert clip_message("x" * 1000, 10) == "xxxxxxxxxx... (1000 characters in all)"
    err = TextFileError(TextProblem.SYNTAX, "y" * 100_000, "f.yaml", 1, 1)
    assert len(str(err)) < 400


def test_position_counts_lines_and_columns_from_one():
    assert position("ab\ncd", 0) == (1, 1)
    assert position("ab\ncd", 4) == (2, 2)
    assert position("ab\n", 3) == (2, 1)
