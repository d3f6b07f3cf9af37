"""The drive's unit objects and factor group as the master reads them (``bench.turntable.units``)."""

from __future__ import annotations

import pytest

from bench.turntable.units import drive_units

REV = 2**23
DEG = REV / 360.0  # counts per degree


def stated(objects: dict):
    """A probe over what a drive states: (index, sub) or index -> value; anything else absent."""
    return lambda index, sub=None: objects.get((index, sub), objects.get(index) if sub is None else None)


def test_a_drive_stating_nothing_works_in_increments():
    units = drive_units(stated({}), REV)
    assert (units.position_value(12345), units.velocity_value(678.0), units.acceleration_value(9.0)) == (12345, 678, 9)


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
    units = drive_units(stated({(0x608F, 1): 0, (0x608F, 2): 1}), REV)
    assert units.identity


@pytest.mark.parametrize("objects, message", [
    ({0x60A8: 0x00010000}, "position unit 0x60A8 = 0x00010000"),
    ({0x60AA: 0x00B50400}, "acceleration unit 0x60AA = 0x00B50400"),
    ({0x60A8: 0xFD410000, (0x6092, 1): 36_000, (0x6092, 2): 1},
     "feed constant 0x6092 = 36000:1 per revolution disagrees with the position unit 0x60A8 = 0xFD410000"),
    ({(0x608F, 1): 4096, (0x608F, 2): 1, (0x6091, 1): 100, (0x6091, 2): 1},
     "encoder resolution 0x608F = 4096:1 x gear ratio 0x6091 = 100:1 gives 409600 increments"),
])
def test_what_cannot_be_honoured_is_refused_naming_object_and_value(objects, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        drive_units(stated(objects), REV)
