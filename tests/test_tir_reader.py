"""The .tir reader (exu_bicycle.tyre_files): what it reads from the public files, the layout
variations it accepts, and the one-line refusal of each kind of bad file."""
import os
import pathlib
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exu_bicycle import tyre_files
from exu_bicycle.errors import InputError
from exu_bicycle.physics import pacejka
from exu_bicycle.tyre_files import MAX_BYTES, TyreFileError, read_tir

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "tyres"
SEDAN, VAN, TRUCK = "Sedan_Pac02Tire.tir", "mf_185_80R14.tir", "335_65R22_5_G275MSA_40psi.tir"


def _text(name: str) -> str:
    return (DATA / name).read_bytes().decode("latin-1")


def _numbers(text: str) -> dict:
    """The test's own reading: every ``KEY = number`` line."""
    return {m[1]: float(m[2]) for m in re.finditer(
        r"(?m)^\s*([A-Z][A-Z0-9_]*)\s*=\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)", text)}


def _write(tmp_path, text: str, name: str = "tyre.tir") -> pathlib.Path:
    path = tmp_path / name
    path.write_bytes(text.encode("latin-1"))
    return path


@pytest.mark.parametrize("name, version, equations, side, header, shape_rows", [
    (SEDAN, "PAC2002", "MF 5.2", "left", False, 4),
    (VAN, "PAC2002", "MF 5.2", "left", True, 4),
    (TRUCK, "MF_05", "MF 5.2", "left", False, 10),  # TYRESIDE 'UNKNOWN' is read as left
])
def test_public_files_are_read_whole(name, version, equations, side, header, shape_rows):
    raw = (DATA / name).read_bytes()
    assert b"\r\n" in raw  # the files as published have CRLF line ends
    tyre = read_tir(DATA / name)
    assert (tyre.version, tyre.equations, tyre.side) == (version, equations, side)
    assert ("MDI_HEADER" in tyre.sections) is header
    values = tyre.values()
    numbers = _numbers(raw.decode("latin-1"))
    assert len(numbers) > 100
    assert {k: values[k] for k in numbers} == numbers  # every number, as in the file
    assert values["LENGTH"] == "meter" and values["TYRESIDE"] in ("LEFT", "UNKNOWN")
    assert len(tyre.tables["SHAPE"][1]) == shape_rows
    assert tyre.sections["LATERAL_COEFFICIENTS"]["PKY1"] == numbers["PKY1"]


def test_a_tyre_pickles_for_process_pools():
    import pickle
    tyre = read_tir(DATA / VAN)
    copy = pickle.loads(pickle.dumps(tyre))
    assert copy == tyre and copy.values() == tyre.values() and copy.tables == tyre.tables
    alpha = np.radians(np.linspace(-15, 15, 31))
    np.testing.assert_array_equal(pacejka.file_force(copy, alpha, 3000.0),
                                  pacejka.file_force(tyre, alpha, 3000.0))


def test_lf_and_crlf_give_the_same_tyre(tmp_path):
    crlf = read_tir(DATA / SEDAN)
    lf = read_tir(_write(tmp_path, _text(SEDAN).replace("\r\n", "\n")))
    assert lf.values() == crlf.values() and lf.tables == crlf.tables


def test_any_key_and_section_order(tmp_path):
    """Sections in reverse order and the lines of each in reverse: the same keys and force."""
    blocks = re.split(r"(?m)^(?=\[)", _text(VAN).replace("\r\n", "\n"))
    shuffled = []
    for block in reversed(blocks):
        lines = block.splitlines()
        head, body = (lines[:1], lines[1:]) if block.startswith("[") else ([], lines)
        keys = [line for line in body if "=" in line.split("$")[0]]
        rest = [line for line in body if line not in keys]
        shuffled.append("\n".join(head + rest + keys[::-1]))
    tyre = read_tir(_write(tmp_path, "\n".join(shuffled) + "\n"))
    original = read_tir(DATA / VAN)
    assert tyre.values() == original.values()
    alpha = np.radians(np.linspace(-15, 15, 31))
    np.testing.assert_array_equal(pacejka.file_force(tyre, alpha, 3000.0),
                                  pacejka.file_force(original, alpha, 3000.0))


def test_comments_quotes_unknown_keys_and_keys_before_any_section(tmp_path):
    text = ("$ a tyre\n! another comment\nOWNER = 'me $ and you'   $ kept, with its dollar\n"
            + _text(SEDAN).replace("[MODEL]", "[MODEL]\nMY_OWN_KEY = 3.5 ! a bang comment\n"
                                   "ANOTHER = \"double quoted\"\n   ! indented comment\n")
            + "[MY_SECTION]\nTHING = 1.0D+01\n")
    tyre = read_tir(_write(tmp_path, text))
    assert tyre.sections[""]["OWNER"] == "me $ and you"
    assert tyre.sections["MODEL"]["MY_OWN_KEY"] == 3.5
    assert tyre.sections["MODEL"]["ANOTHER"] == "double quoted"
    assert tyre.sections["MY_SECTION"]["THING"] == 10.0  # Fortran exponent


def test_scaling_factors_default_to_one(tmp_path):
    """The sedan has every factor 1 but LFZO = 0.81: without its factor lines the force is that
    of LFZO = 1 (the factor absent is 1), and without the others it is unchanged."""
    text = _text(SEDAN)
    others = re.sub(r"(?m)^L(CY|MUY|EY|KY|HY|VY|SGAL)\s*=.*\n", "", text)
    assert others.count("\nLMUY") == 0 and others.count("\nLFZO") == 1
    no_lfzo = re.sub(r"(?m)^LFZO\s*=.*\n", "", others)
    alpha = np.radians(np.linspace(-15, 15, 31))
    full, lean = read_tir(DATA / SEDAN), read_tir(_write(tmp_path, others, "others.tir"))
    np.testing.assert_array_equal(pacejka.file_force(lean, alpha, 4000.0),
                                  pacejka.file_force(full, alpha, 4000.0))
    at_one = re.sub(r"(?m)^LFZO\s*=\s*0.81", "LFZO = 1", text)
    at_one = read_tir(_write(tmp_path, at_one, "one.tir"))
    np.testing.assert_array_equal(
        pacejka.file_force(read_tir(_write(tmp_path, no_lfzo, "no_lfzo.tir")), alpha, 4000.0),
        pacejka.file_force(at_one, alpha, 4000.0))
    assert not np.allclose(pacejka.file_force(at_one, alpha, 4000.0),
                           pacejka.file_force(full, alpha, 4000.0))


def test_a_file_without_units_is_si_and_the_units_may_be_spelt_differently(tmp_path):
    text = _text(SEDAN)
    bare = re.sub(r"\[UNITS\](.|\n)*?(?=\$-+model)", "", text)
    assert "LENGTH" not in bare
    assert read_tir(_write(tmp_path, bare, "bare.tir")).values()["PKY1"] == -21.92
    spelt = text.replace("'meter'", "'Metre'").replace("'radian'", "'rad'")
    assert read_tir(_write(tmp_path, spelt, "spelt.tir")).values()["LENGTH"] == "Metre"


def test_an_unchanged_file_is_read_once_and_an_edited_one_again(tmp_path):
    path = _write(tmp_path, _text(SEDAN))
    assert read_tir(path) is read_tir(path)
    first = read_tir(path)
    path.write_bytes(_text(SEDAN).replace("PKY1                     = -21.92",
                                          "PKY1                     = -20.5").encode("latin-1"))
    os.utime(path, ns=(os.stat(path).st_mtime_ns + 10**9,) * 2)
    assert read_tir(path).number("PKY1") == -20.5 and first.number("PKY1") == -21.92
    assert tyre_files._read.cache_info().maxsize == tyre_files.CACHE_SIZE


def _refused(path, *words):
    """read_tir refuses ``path``: one line naming the file and each of ``words``."""
    with pytest.raises(TyreFileError) as caught:
        read_tir(path)
    message = str(caught.value)
    assert isinstance(caught.value, InputError)  # the CLI's exit 2, no traceback
    assert "\n" not in message and message.startswith(f"{path}: ")
    for word in words:
        assert word in message, message
    return message


def _bad(tmp_path, old: str, new: str, name: str = SEDAN) -> pathlib.Path:
    text = _text(name)
    assert old in text
    return _write(tmp_path, text.replace(old, new, 1), "bad.tir")


def _line_of(path, needle: str, last: bool = False) -> str:
    lines = path.read_bytes().decode("latin-1").splitlines()
    numbers = [i for i, line in enumerate(lines, 1) if needle in line]
    return f"line {numbers[-1] if last else numbers[0]}:"


def test_truncated_files(tmp_path):
    text = _text(SEDAN)
    path = _write(tmp_path, text[:text.index("PKY2")])  # cut in the lateral coefficients
    _refused(path, "PKY2 is missing (the lateral force needs it)")
    path = _write(tmp_path, text[:text.index("'PAC2002'") + 5])  # cut in a quoted string
    _refused(path, _line_of(path, "PROPERTY_FILE_FORMAT"), "PROPERTY_FILE_FORMAT",
             "quoted string is not closed")
    path = _write(tmp_path, text[:text.index("=", text.index("PKY1")) + 1])  # cut after '='
    _refused(path, _line_of(path, "PKY1"), "PKY1 has no value")
    _refused(_write(tmp_path, ""), "PROPERTY_FILE_FORMAT = None and no FITTYP")


@pytest.mark.parametrize("value", ["1.0x489", "nan", "inf", "high", "1,0489", "0x10"])
def test_a_value_that_is_not_a_number(tmp_path, value):
    path = _bad(tmp_path, "= 1.0489", f"= {value}")
    _refused(path, _line_of(path, "PDY1 "), "PDY1", "not a number")


def test_a_quoted_value_where_a_number_belongs(tmp_path):
    _refused(_bad(tmp_path, "= 1.0489", "= '1.0489'"), "PDY1 = '1.0489': expected a number")


@pytest.mark.parametrize("key", ["PEY3", "PKY1", "PCY1", "FNOMIN", "PVY2"])
def test_a_missing_lateral_coefficient(tmp_path, key):
    text = re.sub(rf"(?m)^{key}\s*=.*\n", "", _text(SEDAN))
    _refused(_write(tmp_path, text), f"{key} is missing (the lateral force needs it)")


@pytest.mark.parametrize("fittyp, version", [(5, "MF 5.0"), (6, "MF 5.2"), (21, "MF 5.2"),
                                             (52, "MF 5.2")])
def test_mf5_version_numbers(tmp_path, fittyp, version):
    text = _text(SEDAN).replace("PROPERTY_FILE_FORMAT     ='PAC2002'", f"FITTYP = {fittyp}")
    tyre = read_tir(_write(tmp_path, text))
    assert (tyre.version, tyre.equations) == (version, "MF 5.2")
    with_format = _text(SEDAN).replace("='PAC2002'", f"='PAC2002'\nFITTYP = {fittyp}")
    assert read_tir(_write(tmp_path, with_format, "b.tir")).version == "PAC2002"


def test_mf6_needs_pky4_and_at_another_pressure_its_pressure_terms(tmp_path):
    text = _text(SEDAN).replace("PROPERTY_FILE_FORMAT     ='PAC2002'", "FITTYP = 62")
    _refused(_write(tmp_path, text, "a.tir"), "PKY4 is missing (the lateral force needs it)")
    text = text.replace("[LATERAL_COEFFICIENTS]", "[LATERAL_COEFFICIENTS]\nPKY4 = 2\n")
    assert read_tir(_write(tmp_path, text, "b.tir")).version == "MF 6.2"
    pressured = text.replace("[UNITS]", "[OPERATING_CONDITIONS]\nINFLPRES = 250000\n"
                             "NOMPRES = 220000\n[UNITS]")
    _refused(_write(tmp_path, pressured, "c.tir"),
             "PPY1 is missing (the lateral force at INFLPRES = 250000 needs it)")
    nominal = pressured.replace("INFLPRES = 250000", "INFLPRES = 220000")
    assert read_tir(_write(tmp_path, nominal, "d.tir")).version == "MF 6.2"


@pytest.mark.parametrize("old, new, words", [
    ("PROPERTY_FILE_FORMAT     ='PAC2002'", "PROPERTY_FILE_FORMAT     ='PAC2002'\nFITTYP = 22",
     ["FITTYP = 22: unsupported Magic Formula version", "5, 6, 21, 52, 61, 62"]),
    ("PROPERTY_FILE_FORMAT     ='PAC2002'", "FITTYP = 6.5", ["FITTYP = 6.5"]),
    ("PROPERTY_FILE_FORMAT     ='PAC2002'", "PROPERTY_FILE_FORMAT = 'PAC89'",
     ["PROPERTY_FILE_FORMAT = 'PAC89' and no FITTYP: unsupported tyre model"]),
    ("PROPERTY_FILE_FORMAT     ='PAC2002'", "PROPERTY_FILE_FORMAT = 'FTIRE'\nFITTYP = 5",
     ["PROPERTY_FILE_FORMAT = 'FTIRE' with FITTYP = 5"]),
    ("PROPERTY_FILE_FORMAT     ='PAC2002'", "PROPERTY_FILE_FORMAT     ='PAC2002'\nFITTYP = 61",
     ["PROPERTY_FILE_FORMAT = 'PAC2002' with FITTYP = 61: an MF 5.2 format with an MF 6"]),
])
def test_an_unsupported_format(tmp_path, old, new, words):
    _refused(_bad(tmp_path, old, new), *words)


@pytest.mark.parametrize("old, new, key", [
    ("LENGTH                   ='meter'", "LENGTH = 'mm'", "[UNITS] LENGTH = 'mm'"),
    ("FORCE                    ='newton'", "FORCE = 'kN'", "[UNITS] FORCE = 'kN'"),
    ("ANGLE                    ='radian'", "ANGLE = 'degree'", "[UNITS] ANGLE = 'degree'"),
    ("TIME                     ='second'", "TIME = 'millisecond'", "[UNITS] TIME"),
])
def test_a_unit_system_that_is_not_si(tmp_path, old, new, key):
    _refused(_bad(tmp_path, old, new), key, "only SI units are read")


def test_a_binary_file(tmp_path):
    import gzip
    path = tmp_path / "tyre.tir"
    path.write_bytes(gzip.compress((DATA / SEDAN).read_bytes()))
    _refused(path, "is not a text file")
    path.write_bytes((DATA / SEDAN).read_bytes().replace(b"PKY1", b"PK\x00Y1"))
    _refused(path, "is not a text file (control byte 0x00 at byte")


def test_a_100_mb_file_is_refused_before_it_is_read(tmp_path, monkeypatch):
    path = tmp_path / "huge.tir"
    with open(path, "wb") as stream:  # sparse: no 100 MB written to disk
        stream.truncate(100 * 1024 * 1024)
    def no_open(*args, **kwargs):
        raise AssertionError("the file was opened")
    monkeypatch.setattr(tyre_files, "open", no_open, raising=False)
    _refused(path, f"is larger than {MAX_BYTES // 1024} KiB (104857600 bytes)")
    monkeypatch.undo()
    just = tmp_path / "just.tir"  # one byte over the bound, with the real open
    padding = b"$" * (MAX_BYTES + 1 - os.path.getsize(DATA / SEDAN))
    just.write_bytes((DATA / SEDAN).read_bytes() + padding)
    _refused(just, "is larger than 1024 KiB")


def test_not_a_regular_file(tmp_path):
    fifo = tmp_path / "pipe.tir"
    os.mkfifo(fifo)  # opening it would block: it must be refused from its stat
    _refused(fifo, "is not a regular file")
    _refused(tmp_path, "is not a regular file")
    _refused(tmp_path / "absent.tir", "cannot read the tyre file (No such file or directory)")


@pytest.mark.parametrize("old, new, words", [
    ("PKY1                     = -21.92", "PKY1                     = 21.92",
     ["PKY1 = 21.92", "must be negative", "ISO"]),
    ("FNOMIN                   = 4850", "FNOMIN = 0", ["FNOMIN = 0", "positive"]),
    ("LFZO                     = 0.81", "LFZO = -0.81", ["LFZO = -0.81", "positive"]),
    ("PCY1                     = 1.3507", "PCY1 = 0", ["PCY1 = 0", "positive"]),
    ("USE_MODE                 = 4", "USE_MODE = -4", ["USE_MODE = -4", "TYRESIDE"]),
    ("TYRESIDE                 = 'LEFT'", "TYRESIDE = 'MIDDLE'", ["TYRESIDE = 'MIDDLE'"]),
])
def test_coefficients_that_make_no_iso_tyre(tmp_path, old, new, words):
    _refused(_bad(tmp_path, old, new), *words)


@pytest.mark.parametrize("old, new, words", [
    ("[MODEL]", "[MODEL]\nthis is not a key", ["expected KEY = value", "this is not a key"]),
    ("[MODEL]", "[MODEL]\n[MODEL]", ["section [MODEL] appears twice"]),
    ("[MODEL]", "[MODEL\n", ["expected a section header"]),
    ("[ALIGNING_COEFFICIENTS]", "[ALIGNING_COEFFICIENTS]\nPKY1 = -3",
     ["PKY1 appears twice (first in [LATERAL_COEFFICIENTS]"]),
    ("[MODEL]", "[MODEL]\n2BAD = 1", ["expected a key name", "2BAD"]),
    ("[MODEL]", "[MODEL]\nNAME = 'x' junk", ["unexpected text after the quoted string"]),
    ("{radial width}", "{radial width", ["expected a table header"]),
    (" 1.0    0.4", " 1.0    zero", ["expected KEY = value, a section header or a table row"]),
])
def test_lines_that_are_not_tir(tmp_path, old, new, words):
    path = _bad(tmp_path, old, new)
    _refused(path, _line_of(path, new.splitlines()[-1].strip(), last=True), *words)


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_damaged_file_is_read_or_refused_in_one_line(tmp_path, data):
    """A public file with one line replaced, removed or cut anywhere: a tyre or one line of
    TyreFileError, never another exception."""
    lines = _text(VAN).split("\r\n")
    i = data.draw(st.integers(0, len(lines) - 1))
    edit = data.draw(st.sampled_from(["replace", "remove", "cut"]))
    if edit == "replace":
        latin1 = st.characters(min_codepoint=32, max_codepoint=255)
        lines[i] = data.draw(st.text(latin1, max_size=40))
    elif edit == "remove":
        del lines[i]
    else:
        lines = lines[:i] + [lines[i][:data.draw(st.integers(0, len(lines[i])))]]
    path = _write(tmp_path, "\r\n".join(lines), "damaged.tir")
    try:
        read_tir(path)
    except TyreFileError as error:
        assert "\n" not in str(error) and str(error).startswith(f"{path}: ")
