"""The raw serial record: gzip on disk, replayable, readable after a crash, old plain files still read."""

import gzip
import struct

import pytest

from bench.checked_toml import ConfigError
from bench.sgunit.recorder import MAGIC, TO_UNIT, Recorder, read_records, received_bytes

CHUNKS = [bytes([i % 251]) * (50 + i % 300) for i in range(400)]


def test_a_record_is_a_standard_gzip_stream_with_every_chunk(tmp_path):
    path = tmp_path / "unit.sgraw"
    recorder = Recorder(path)
    for i, chunk in enumerate(CHUNKS):
        recorder.write(chunk, time_ns=1000 + i)
    recorder.write(b"\x01\x02", TO_UNIT, time_ns=5)
    recorder.close()
    plain = gzip.decompress(path.read_bytes())          # any gzip tool reads it
    assert plain.startswith(MAGIC)
    assert path.stat().st_size < len(plain) / 3            # and it is much smaller
    records = list(read_records(path))
    assert [r.data for r in records[:-1]] == CHUNKS and records[-1] == (5, TO_UNIT, b"\x01\x02")
    assert received_bytes(path) == b"".join(CHUNKS)


def test_every_chunk_is_on_disk_as_it_is_written_without_a_close(tmp_path):
    """A crash (the recorder never closed, no gzip trailer) loses nothing written: what is on disk replays."""
    path = tmp_path / "unit.sgraw"
    recorder = Recorder(path)
    for chunk in CHUNKS[:50]:
        recorder.write(chunk)
    snapshot = tmp_path / "crash.sgraw"
    snapshot.write_bytes(path.read_bytes())                # the file as a crash would leave it
    recorder.close()
    assert received_bytes(snapshot) == b"".join(CHUNKS[:50])


def test_a_stream_cut_mid_record_ends_quietly(tmp_path):
    path = tmp_path / "unit.sgraw"
    recorder = Recorder(path)
    for chunk in CHUNKS:
        recorder.write(chunk)
    recorder.close()
    cut = tmp_path / "cut.sgraw"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    got = received_bytes(cut)
    assert 0 < len(got) < len(b"".join(CHUNKS)) and b"".join(CHUNKS).startswith(got)


def test_an_uncompressed_recording_is_still_read(tmp_path):
    path = tmp_path / "old.sgraw"
    path.write_bytes(MAGIC + struct.pack("<qBI", 7, 0, 3) + b"abc")
    assert list(read_records(path)) == [(7, 0, b"abc")]


def test_a_file_that_is_no_recording_is_named(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("hello")
    with pytest.raises(ConfigError, match="notes.txt"):
        list(read_records(path))
