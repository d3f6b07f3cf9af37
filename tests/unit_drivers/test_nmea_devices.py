"""Heading devices as they really talk (issue 30), from captures written here from each device's documented
sentences and replayed over a pseudo-terminal to ``bench unit stream`` on a hardware station file:

* a satellite compass: $GPHDT + $PASHR at 25 Hz, with GGA each second and Trimble's documented $PTNL,VHD,
  valid proprietary sentences longer than IEC 61162-1's 82 characters (overlong, not used, no checksum error);
* a marine gyrocompass: $HEHDT + $HEROT at 10 Hz;
* a GNSS receiver that sends only GGA, RMC and GSV: no heading at all, named with what it does send.

Each row of the stream's CSV comes once, in the order sent."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import threading
import tty
from functools import reduce
from operator import xor
from pathlib import Path

from bench.cli.main import main
from bench.station import REPO_ROOT


def sentence(body: str) -> str:
    return f"${body}*{reduce(xor, body.encode(), 0):02X}"


def satellite_compass(seconds: int, rate: int = 25) -> list[str]:
    """Hemisphere/Trimble-style output: HDT then PASHR each cycle; GGA and a VHD (88 characters) each second."""
    lines = []
    for n in range(seconds * rate):
        t = n / rate
        hms = f"{10 + int(t) // 3600:02d}{int(t) // 60 % 60:02d}{t % 60:06.3f}"
        heading = (123.4 + 0.01 * n) % 360
        if n % rate == 0:
            lines.append(sentence(f"GPGGA,{hms[:9]},5130.0000,N,00000.0000,W,4,14,0.8,45.2,M,47.0,M,1.0,0000"))
            lines.append(sentence(f"PTNL,VHD,{hms[:9]},122526,{heading:.4f},-0.0012,-1.2345,0.0001,1.2345,"
                                  f"-0.0001,3,14,1.2,M,extended"))
        lines.append(sentence(f"GPHDT,{heading:.3f},T"))
        lines.append(sentence(f"PASHR,{hms},{heading:.3f},T,0.512,-0.231,0.00,0.020,0.020,0.050,2,1"))
    return lines


def gyrocompass(seconds: int, rate: int = 10) -> list[str]:
    """A marine gyrocompass: true heading and rate of turn, each cycle."""
    lines = []
    for n in range(seconds * rate):
        lines.append(sentence(f"HEHDT,{(87.5 + 0.05 * n) % 360:.2f},T"))
        lines.append(sentence("HEROT,3.0,A"))
    return lines


def gnss_receiver(seconds: int) -> list[str]:
    """A GNSS receiver with no heading: GGA, RMC and three GSV a second."""
    lines = []
    for s in range(seconds):
        hms = f"1200{s:02d}.00"
        lines.append(sentence(f"GPGGA,{hms},5130.0000,N,00000.0000,W,1,08,0.9,45.2,M,47.0,M,,"))
        lines.append(sentence(f"GPRMC,{hms},A,5130.0000,N,00000.0000,W,0.0,0.0,251226,,,A"))
        for k in range(1, 4):
            lines.append(sentence(f"GPGSV,3,{k},11,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45"))
    return lines


def station_file(tmp_path: Path, port: str, **unit: object) -> Path:
    """The hardware example with an NMEA unit on ``port`` (the CAN bus is not opened by `bench unit`)."""
    text = (REPO_ROOT / "fixtures/stations/socketcan-lab.toml").read_text()
    text = text[:text.index("[unit]")]
    keys = {"protocol": "nmea", "port": port, "baudrate": 115200, "serial_number": "DEVICE-1", "model": "device",
            "data_time": "cycles", **unit}
    body = "\n".join(f"{k} = {v!r}".replace("'", '"') if isinstance(v, str) else
                     f"{k} = {str(v).lower() if isinstance(v, bool) else v}" for k, v in keys.items())
    path = tmp_path / "device.toml"
    path.write_text(text + "[unit]\n" + body + "\n")
    return path


PACE_S = 0.005
"""Wall seconds between lines sent: a capture replays at several times real time, its data time being its
cycles (``data_time = "cycles"``), yet never all at once (the stream's window begins after the port opens)."""


@contextlib.contextmanager
def device(lines: list[str], repeat: bool = False):
    """A pty whose far end sends ``lines`` (again and again with ``repeat``) until closed."""
    master, slave = os.openpty()
    tty.setraw(slave)
    stop = threading.Event()

    def send() -> None:
        while not stop.is_set():
            for line in lines:
                if stop.wait(PACE_S):
                    return
                try:
                    os.write(master, (line + "\r\n").encode())
                except OSError:
                    return
            if not repeat:
                stop.wait()

    writer = threading.Thread(target=send, daemon=True)
    writer.start()
    try:
        yield os.ttyname(slave)
    finally:
        stop.set()
        os.close(slave)
        os.close(master)
        writer.join(timeout=5)


def bench(*argv: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def test_a_satellite_compass_s_long_proprietary_sentences_are_overlong_not_checksum_errors(tmp_path):
    lines = satellite_compass(30)
    assert all(len(line) + 2 > 82 for line in lines if line.startswith("$PTNL"))
    with device(lines) as port:
        station = station_file(tmp_path, port, rate_hz=25, heading_sentence="HDT", attitude_sentence="PASHR")
        rows = tmp_path / "stream.csv"
        code, out, err = bench("unit", "stream", "--station", station, "--seconds", "4", "--csv", rows)
    assert code == 0, err
    assert "checksum errors 0," in out and "overlong " in out and "overlong 0," not in out, out
    table = list(csv.DictReader(rows.open()))
    attitudes = [r for r in table if r["kind"] == "attitude"]
    assert len(attitudes) >= 4 * 25 - 1
    keys = [(r["kind"], r["time_s"], r["text"]) for r in table]
    assert len(keys) == len(set(keys)), "a row written twice"
    times = [float(r["time_s"]) for r in attitudes]
    assert times == sorted(times) and len(set(times)) == len(times)
    sent = [line for line in lines if not line.startswith("$PTNL")]
    texts = [r["text"] for r in table if r["kind"] == "nmea"]
    start = sent.index(texts[0])
    assert texts == sent[start:start + len(texts)]  # every sentence once, in order, the overlong ones left out
    headings = [round(float(r["heading_deg"]), 3) for r in attitudes]
    hdt = [float(line.split(",")[1]) for line in lines if line.startswith("$GPHDT")]
    first = hdt.index(headings[0])
    assert headings == hdt[first:first + len(headings)]  # each cycle's heading once, in order
    assert {(r["pitch_deg"], r["roll_deg"]) for r in attitudes} == {("-0.2310000", "0.5120000")}


def test_a_gyrocompass_s_heading_and_rate_of_turn(tmp_path):
    lines = gyrocompass(30)
    with device(lines) as port:
        station = station_file(tmp_path, port, rate_hz=10, heading_sentence="HDT", rate_of_turn=True)
        rows = tmp_path / "stream.csv"
        code, out, err = bench("unit", "stream", "--station", station, "--seconds", "3", "--csv", rows)
    assert code == 0, err
    table = list(csv.DictReader(rows.open()))
    headings = [float(r["heading_deg"]) for r in table if r["kind"] == "attitude"]
    sent = [float(line.split(",")[1]) for line in lines if line.startswith("$HEHDT")]
    start = sent.index(headings[0])
    assert headings == sent[start:start + len(headings)] and len(headings) >= 29
    assert {r["rate_of_turn_deg_min"] for r in table if r["kind"] == "rot"} == {"3.000"}
    assert "checksum errors 0, overlong 0," in out


def test_a_gnss_receiver_without_heading_is_named_with_what_it_sends(tmp_path):
    with device(gnss_receiver(3), repeat=True) as port:
        station = station_file(tmp_path, port, rate_hz=1, heading_sentence="HDT")
        code, out, err = bench("unit", "stream", "--station", station, "--seconds", "2")
    assert code == 2 and out == ""
    [line] = err.splitlines()
    assert line.startswith(f"bench: error: the NMEA device on {port} sends none of the configured sentences (HDT")
    assert "GPGSV x" in line and "GPGGA x" in line and "GPRMC x" in line and "no unit time stamps" not in line
