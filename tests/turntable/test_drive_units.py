"""The drive's unit objects and factor group as the master reads them (``bench.turntable.units``)."""

from __future__ import annotations

import pytest

from bench.station.unit_text import unit_text
from bench.turntable.units import StatedUnits, drive_units

REV = 2**23
DEG = REV / 360.0  # counts per degree


def stated(objects: dict):
    """A probe over what a drive states: (index, sub) or index -> value; anything else absent."""
    return lambda index, sub=None: objects.get((index, sub), objects.get(index) if sub is None else None)


def test_a_velocity_unit_stated_nowhere_is_never_guessed_but_taken_from_the_station():
    with pytest.raises(ValueError, match="states its velocity unit nowhere .* set velocity_unit"):
        drive_units(stated({}), REV)
    units = drive_units(stated({}), REV, StatedUnits(velocity="increments/s"))
    assert (units.position_value(12345), units.velocity_value(678.0), units.acceleration_value(9.0)) == (12345, 678, 9)
    rpm = drive_units(stated({}), REV, StatedUnits(velocity="0.1 rpm"))
    assert rpm.velocity_value(REV) == 600 and rpm.acceleration_value(REV) == 600  # 1 rev/s; per second


def test_a_station_unit_the_drive_contradicts_is_refused_naming_both():
    with pytest.raises(ValueError, match='velocity_unit = "rpm" disagrees with the drive\'s 0x60A9 = 0x00B50300'):
        drive_units(stated({0x60A9: 0x00B50300}), REV, StatedUnits(velocity="rpm"))


def test_the_older_notation_and_dimension_indices_and_factor_objects_are_read():
    units = drive_units(stated({0x6089: 0xFD, 0x608A: 0x41, 0x608B: 0, 0x608C: 0xB4, 0x608E: 0x41, 0x608D: 0}), REV)
    assert units.position_value(90 * DEG) == 90_000  # millidegrees
    assert units.velocity_value(REV) == 1 and units.acceleration_value(360 * DEG) == 360  # rev/s; deg/s^2
    factors = drive_units(stated({(0x6093, 1): 4, (0x6093, 2): 1, (0x6094, 1): 60 * REV, (0x6094, 2): 1}), REV)
    assert factors.position_value(4000) == 1000  # 4 increments per user unit
    assert factors.velocity_value(REV) == pytest.approx(1 / 60, abs=1) and factors.velocity == 1 / (60 * REV)
    with pytest.raises(ValueError, match="velocity dimension index 0x608C = 0x47"):
        drive_units(stated({0x608C: 0x47}), REV)


def test_a_rate_an_rpm_unit_cannot_command_within_tolerance_is_measured_as_such():
    units = drive_units(stated({0x60A9: 0x00B44700}), REV)  # rpm
    assert units.velocity_error(10 * DEG) == pytest.approx(0.2)  # 1.667 rpm sent as 2 rpm
    assert units.velocity_error(360 * DEG) == 0.0


def test_millidegrees_with_the_factor_group_convert_angles_rates_and_accelerations():
    units = drive_units(stated({0x60A8: 0xFD410000, 0x60A9: 0xFD410300, 0x60AA: 0xFD410300,
                                (0x608F, 1): 2**21, (0x608F, 2): 1, (0x6091, 1): 4, (0x6091, 2): 1,
                                (0x6092, 1): 360_000, (0x6092, 2): 1}), REV)
    assert units.position_value(30 * DEG) == 30_000
    assert units.position_counts(30_000) == round(30 * DEG)
    assert units.velocity_value(20 * DEG) == 20_000 and units.acceleration_value(120 * DEG) == 120_000


def test_rev_per_minute_and_a_feed_constant_alone():
    units = drive_units(stated({0x60A9: 0x00B44700, (0x6092, 1): 3600, (0x6092, 2): 1}), REV)
    assert units.velocity_value(360 * DEG) == 60  # one revolution per second
    assert units.position_value(90 * DEG) == 900  # feed 3600 per revolution: 0.1 deg
    assert units.acceleration_value(360 * DEG) == 60  # rev/min per second without 0x60AA


def test_a_factor_left_at_zero_is_unset():
    units = drive_units(stated({(0x608F, 1): 0, (0x608F, 2): 1, 0x60A9: 0x00B50300}), REV)
    assert units.identity


@pytest.mark.parametrize("objects, message", [
    ({0x60A8: 0x00010000}, "position unit 0x60A8 = 0x00010000"),
    ({0x60A9: 0x00B50300, 0x60AA: 0x00B50400}, "acceleration unit 0x60AA = 0x00B50400"),
    ({0x60A8: 0xFD410000, 0x60A9: 0x00B50300, (0x6092, 1): 36_000, (0x6092, 2): 1},
     "feed constant 0x6092 = 36000:1 per revolution disagrees with the position unit 0x60A8 = 0xFD410000"),
    ({(0x608F, 1): 4096, (0x608F, 2): 1, (0x6091, 1): 100, (0x6091, 2): 1},
     "encoder resolution 0x608F = 4096:1 x gear ratio 0x6091 = 100:1 gives 409600 increments"),
])
def test_what_cannot_be_honoured_is_refused_naming_object_and_value(objects, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        drive_units(stated(objects), REV)


@pytest.mark.parametrize("text, quantity, message", [
    ("furlongs/s", "velocity", "a unit"), ("rpm", "position", "a position unit"), ("deg/s", "acceleration", "an? acc"),
])
def test_a_station_unit_text_that_is_not_one_is_refused(text, quantity, message):
    with pytest.raises(ValueError, match=message):
        unit_text(text, REV, quantity)
