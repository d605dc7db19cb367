"""The Key table of each scenario table is collected from its dataclass fields, so a default,
a field name and a file key are each written once (exu_bicycle.schema.key_field)."""
import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import pytest

from exu_bicycle.parameters import Scenario
from exu_bicycle.schema import DEG, Key, KeyTable, key_field, keys_from_fields

TABLES = {name: cls for name, cls in Scenario.tables().items() if name != "steer"}


@pytest.mark.parametrize("table", sorted(TABLES))
def test_generated_keys_match_the_dataclass(table):
    cls = TABLES[table]
    fields = dataclasses.fields(cls)
    # one Key per field, in field order, each naming its own field
    assert [key.attribute for key in cls.KEYS] == [f.name for f in fields]
    assert len({key.name for key in cls.KEYS}) == len(cls.KEYS)
    for f, key in zip(fields, cls.KEYS):
        # the field's SI default is the loader's conversion of the Key's file-unit default,
        # bit for bit (==, not approx: a default written twice could drift by one digit)
        expected = key.default if key.choices is not None else key.default * key.scale
        assert f.default == expected, (table, f.name)
    # so building the table directly and loading an empty [table] give the same object
    assert cls() == cls.from_file_values({})
    assert cls().file_values() == {key.name: key.default for key in cls.KEYS}


def test_the_si_defaults_are_the_physical_ones():
    # independent of the Key table: the study's values, converted by hand
    s = Scenario()
    assert s.tyres.cornering_stiffness_front == pytest.approx(1068.0 * 180.0 / math.pi, rel=1e-15)
    assert s.driver.steer_limit == pytest.approx(math.radians(30.0), rel=1e-15)
    assert s.driver.steer_rate_limit == pytest.approx(math.radians(40.0), rel=1e-15)
    assert s.simulation.spin_sideslip == pytest.approx(math.radians(30.0), rel=1e-15)
    assert s.vehicle.mass == 906.0 and s.speed.mode == "drive"


def test_key_field_names_and_scales():
    @keys_from_fields
    @dataclass(frozen=True)
    class Example(KeyTable):
        TABLE: ClassVar[str] = "example"
        length: float = key_field(2.0, "m", "a length", minimum=0.0)
        angle: float = key_field(3.0, "deg", "an angle", name="angle_deg", scale=DEG)
        kind: str = key_field("a", "", "a word", choices=("a", "b"))

    assert Example.KEYS == (
        Key("length", "length", 2.0, "m", "a length", minimum=0.0),
        Key("angle_deg", "angle", 3.0, "deg", "an angle", scale=DEG),
        Key("kind", "kind", "a", "", "a word", choices=("a", "b")),
    )
    assert Example() == Example(length=2.0, angle=3.0 * DEG, kind="a")
    assert Example.from_file_values({"angle_deg": 90.0}).angle == pytest.approx(math.pi / 2)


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
