"""The Key table of each scenario table and of each manoeuvre (``[steer]`` shape) is collected
from its dataclass fields, so a default, a field name and a file key are each written once
(exu_bicycle.schema.key_field)."""
import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import pytest

from exu_bicycle.manoeuvres import SHAPES
from exu_bicycle.parameters import Scenario
from exu_bicycle.schema import DEG, Key, KeyTable, key_field, keys_from_fields, not_a_key

TABLES = {name: cls for name, cls in Scenario.tables().items() if name != "steer"}

NOT_KEYS = {"table": ("times", "angles"), "path": ("start", "points"), "straight_stop": ("angle",),
            "lane_change": ("start", "radius", "file", "points"),
            "tyres": ("front_tyre", "rear_tyre"), "speed": ("times", "speeds")}
"""The fields no scenario file sets: the rows read from the steer or path file, the path's
start (the driver follows it from t = 0), the lane change's path (built from the car), the
tyre property files as read, the speed table's rows."""


def _check_generated(name, cls, fields):
    # one Key per field, in field order, each naming its own field
    assert [key.attribute for key in cls.KEYS] == [f.name for f in fields], name
    assert len({key.name for key in cls.KEYS}) == len(cls.KEYS)
    for f, key in zip(fields, cls.KEYS):
        # the field's SI default is the loader's conversion of the Key's file-unit default,
        # bit for bit (==, not approx: a default written twice could drift by one digit)
        expected = key.default if key.choices is not None else key.default * key.scale
        assert f.default == expected, (name, f.name)


@pytest.mark.parametrize("table", sorted(TABLES))
def test_generated_keys_match_the_dataclass(table):
    cls = TABLES[table]
    _check_generated(table, cls, [f for f in dataclasses.fields(cls)
                                  if f.name not in NOT_KEYS.get(table, ())])
    # so building the table directly and loading an empty [table] give the same object
    assert cls() == cls.from_file_values({})
    expected = {key.name: key.default for key in cls.KEYS}
    if table == "speed":  # no speed table: no file key (Speed.file_values; result metadata unchanged)
        del expected["file"]
    assert cls().file_values() == expected


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_generated_manoeuvre_keys_match_the_dataclass(shape, tmp_path):
    cls = SHAPES[shape]
    fields = [f for f in dataclasses.fields(cls) if f.name not in NOT_KEYS.get(shape, ())]
    _check_generated(shape, cls, fields)
    # the inherited start comes first, where the tables have always had it (a path has none)
    names = [key.name for key in cls.KEYS]
    assert ("start" not in names) if shape in ("path", "lane_change") else names[0] == "start"
    assert "shape" not in {key.name for key in cls.KEYS}
    # building the manoeuvre directly and loading a [steer] of only its shape agree
    given = {"table": {"file": str(tmp_path / "steer.csv")}, "path": {"radius": 50.0}}
    (tmp_path / "steer.csv").write_text("time_s,steer_deg\n0,0\n1,2\n")
    values = given.get(shape, {})
    built = cls(**{key.attribute: value for key, value in
                   ((k, values[k.name]) for k in cls.KEYS if k.name in values)})
    assert built == cls.from_file_values(values)
    assert built.file_values() == {"shape": shape,
                                   **{key.name: values.get(key.name, key.default)
                                      for key in cls.KEYS}}


def test_the_si_defaults_are_the_physical_ones():
    # independent of the Key table: the study's values, converted by hand
    s = Scenario()
    assert s.tyres.cornering_stiffness_front == pytest.approx(1068.0 * 180.0 / math.pi, rel=1e-15)
    assert s.driver.steer_limit == pytest.approx(math.radians(30.0), rel=1e-15)
    assert s.driver.steer_rate_limit == pytest.approx(math.radians(40.0), rel=1e-15)
    assert s.simulation.spin_sideslip == pytest.approx(math.radians(30.0), rel=1e-15)
    assert s.vehicle.mass == 906.0 and s.speed.mode == "drive"
    # the manoeuvres' angles in radians; FMVSS 126 S7.9's 0.7 Hz sine with a 0.5 s dwell
    assert SHAPES["sine"]().angle == pytest.approx(math.radians(1.0), rel=1e-15)
    assert SHAPES["swept_sine"]().angle == pytest.approx(math.radians(0.5), rel=1e-15)
    assert SHAPES["ramp"]().rate == pytest.approx(math.radians(1.0), rel=1e-15)
    dwell = SHAPES["sine_with_dwell"]()
    assert (dwell.frequency, dwell.dwell) == (0.7, 0.5)
    assert dwell.angle == pytest.approx(math.radians(5.0), rel=1e-15)
    assert (SHAPES["step"]().start, SHAPES["path"](radius=50.0).start) == (2.0, 0.0)


class TextKey(Key):
    """A key taking any text (as the manoeuvres' file keys)."""

    def check(self, table, si_value):
        assert isinstance(si_value, str)


def test_key_field_names_and_scales():
    @keys_from_fields
    @dataclass(frozen=True)
    class Example(KeyTable):
        TABLE: ClassVar[str] = "example"
        length: float = key_field(2.0, "m", "a length", minimum=0.0)
        angle: float = key_field(3.0, "deg", "an angle", name="angle_deg", scale=DEG)
        kind: str = key_field("a", "", "a word", choices=("a", "b"))
        rows: tuple = not_a_key((), compare=False)
        note: str = key_field("", "", "any text", choices=(), kind=TextKey)

    assert Example.KEYS == (
        Key("length", "length", 2.0, "m", "a length", minimum=0.0),
        Key("angle_deg", "angle", 3.0, "deg", "an angle", scale=DEG),
        Key("kind", "kind", "a", "", "a word", choices=("a", "b")),
        TextKey("note", "note", "", "", "any text", choices=()),
    )
    assert type(Example.KEYS[-1]) is TextKey
    assert Example() == Example(length=2.0, angle=3.0 * DEG, kind="a", rows=(1.0,))
    assert Example.from_file_values({"note": "free text"}).note == "free text"
    assert Example.from_file_values({"angle_deg": 90.0}).angle == pytest.approx(math.pi / 2)


def test_a_subclass_redefines_an_inherited_key():
    @keys_from_fields
    @dataclass(frozen=True)
    class Base(KeyTable):
        TABLE: ClassVar[str] = "example"
        start: float = key_field(2.0, "s", "when")
        length: float = key_field(1.0, "m", "a length")

    @keys_from_fields
    @dataclass(frozen=True)
    class Child(Base):
        start: float = not_a_key(0.0)
        width: float = key_field(3.0, "m", "a width")

    # inherited fields first, in the base's order; a redefined field keeps its place
    assert [f.name for f in dataclasses.fields(Child)] == ["start", "length", "width"]
    assert [key.name for key in Child.KEYS] == ["length", "width"]
    assert [key.name for key in Base.KEYS] == ["start", "length"]
    assert Child.from_file_values({}) == Child(start=0.0, length=1.0, width=3.0)


def test_keys_from_fields_refuses_a_second_source():
    with pytest.raises(TypeError, match=r"Plain\.length: every field needs a key_field"):
        @keys_from_fields
        @dataclass(frozen=True)
        class Plain(KeyTable):
            length: float = 2.0

    with pytest.raises(TypeError, match="does not write KEYS itself"):
        @keys_from_fields
        @dataclass(frozen=True)
        class Both(KeyTable):
            KEYS: ClassVar[tuple] = ()
            length: float = key_field(2.0, "m", "a length")

    with pytest.raises(TypeError, match="above @dataclass"):
        @keys_from_fields
        class NotADataclass(KeyTable):
            pass
