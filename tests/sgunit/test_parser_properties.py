"""Property tests: whatever the line does to the bytes, no exception, no corrupt frame, no lost good frame."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from samples import MESSAGES

from bench.sgunit.codec import MAX_FRAME, encode_frame
from bench.sgunit.messages import Attitude, NmeaSentence, StatusFlags
from bench.sgunit.nmea import encode_attitude, hdt
from bench.sgunit.parser import FrameParser

FLUSH = b"\x00" * MAX_FRAME
"""After this much more data every pending candidate has been decided."""

attitudes = st.builds(
    Attitude, st.integers(0, 2**64 - 1), st.floats(0, 359.99999), st.floats(-90, 90), st.floats(-180, 180),
    st.tuples(*[st.floats(-1, 1, width=32)] * 4), st.integers(0, 255),
    st.integers(0, 0xFFFF).map(StatusFlags), st.floats(-90, 90))
messages = st.one_of(st.sampled_from(MESSAGES), attitudes)
damage = st.one_of(
    st.just(("intact",)),
    st.tuples(st.just("truncate"), st.integers(1, 200)),
    st.tuples(st.just("drop"), st.integers(0, 300)),
    st.tuples(st.just("flip"), st.integers(0, 300), st.integers(0, 7)),
    st.tuples(st.just("garbage"), st.binary(min_size=1, max_size=80)),
    st.tuples(st.just("nmea"),),
)


def chunked(data: bytes, cuts: list[int]) -> list[bytes]:
    points = sorted({c % (len(data) + 1) for c in cuts} | {0, len(data)})
    return [data[a:b] for a, b in zip(points, points[1:])]


def parse_all(chunks: list[bytes]) -> tuple[list, FrameParser]:
    parser = FrameParser()
    out = []
    for chunk in chunks:
        out += parser.feed(chunk)
    return out, parser


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=4000), st.lists(st.integers(0, 4000), max_size=20))
def test_random_bytes_deliver_only_what_was_there(data: bytes, cuts: list[int]) -> None:
    out, parser = parse_all(chunked(data + FLUSH, cuts))
    for item in out:
        if isinstance(item, NmeaSentence):
            assert item.text.encode() in data
        else:
            assert any(encode_frame(item, seq) in data for seq in range(256))
    assert parser.stats.bytes_received == len(data) + len(FLUSH)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(messages, damage), min_size=1, max_size=25), st.lists(st.integers(0, 10**5), max_size=30))
def test_damaged_streams_lose_only_the_damaged_frames(items: list, cuts: list[int]) -> None:
    stream = b""
    expected = []          # what must come out, in order
    for seq, (message, (kind, *arg)) in enumerate(items):
        frame = encode_frame(message, seq)
        if kind == "intact":
            stream += frame
            expected.append(frame)
        elif kind == "nmea":
            text = encode_attitude(message) if isinstance(message, Attitude) else hdt(12.5)
            stream += frame + text
            expected += [frame, *(line + b"\r\n" for line in text.split(b"\r\n")[:-1])]
        elif kind == "garbage":
            stream += arg[0] + frame
            expected.append(frame)
        else:
            if kind == "truncate":
                damaged = frame[:-min(arg[0], len(frame) - 1)] if len(frame) > 1 else b""
            elif kind == "drop":
                i = arg[0] % len(frame)
                damaged = frame[:i] + frame[i + 1:]
            else:
                i = arg[0] % len(frame)
                damaged = frame[:i] + bytes([frame[i] ^ (1 << arg[1])]) + frame[i + 1:]
            stream += damaged
    parser = FrameParser()
    rendered = []  # each delivered item as the bytes it must have been on the line
    for chunk in chunked(stream + FLUSH, cuts):
        for seq, item in parser.feed_with_sequence(chunk):
            rendered.append(item.text.encode() + b"\r\n" if seq is None else encode_frame(item, seq))
    # every intact item comes out, in order; anything else that comes out was a valid frame on the
    # line (damage can splice one, e.g. a frame cut after its first byte followed by one missing it,
    # or a frame whose last CRC byte is 0x00 cut by that byte and completed by the zeros that flush)
    remaining = iter(rendered)
    assert all(any(got == want for got in remaining) for want in expected)
    extras = list(rendered)
    for want in expected:
        extras.remove(want)
    assert all(extra in stream + FLUSH for extra in extras)
    assert parser.stats.frames + parser.stats.nmea_sentences == len(rendered)


def test_sequence_gaps_count_missing_frames() -> None:
    frames = [encode_frame(MESSAGES[4], seq % 256) for seq in range(300)]
    kept = [f for i, f in enumerate(frames) if i not in {5, 6, 7, 100, 299}]
    parser = FrameParser()
    assert len(parser.feed(b"".join(kept))) == 295
    assert (parser.stats.sequence_gaps, parser.stats.frames_lost) == (2, 4)
    assert parser.stats.crc_errors == parser.stats.resyncs == 0
