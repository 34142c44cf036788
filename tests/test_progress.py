"""Progress reporter: formats, rate and ETA arithmetic, log lines vs terminal bar."""

import fcntl
import io
import os
import pty
import select
import struct
import subprocess
import sys
import termios

import pytest

from fricjam.progress import BAR_WIDTH, Progress, format_duration, format_rate


class Clock:
    """A clock the test advances by hand."""

    def __init__(self, t=100.0):
        self.t = t

    def __call__(self):
        return self.t


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_format_duration():
    assert format_duration(0.0) == "0.00s"
    assert format_duration(59.994) == "59.99s"
    assert format_duration(90.0) == "1.5min"
    assert format_duration(7236.0) == "2.01h"
    assert format_duration(None) == "?"
    assert format_duration(float("nan")) == "?"
    assert format_duration(float("inf")) == "?"


def test_format_rate_picks_a_unit_with_a_number_above_one():
    assert format_rate(2.5) == "2.5/s"
    assert format_rate(1.0) == "1/s"
    assert format_rate(0.25) == "15/min"  # 4 s per item
    assert format_rate(1 / 120) == "30/h"  # 2 min per item
    assert format_rate(None) == "?/s"


def test_rate_and_eta_follow_the_mean_time_per_item():
    clock = Clock()
    progress = Progress(5, "job", stream=io.StringIO(), tty=False, clock=clock)
    assert progress.rate() is None and progress.remaining() is None  # nothing done yet
    clock.t += 4.0
    progress.update()
    assert progress.rate() == pytest.approx(1 / 4)
    assert progress.remaining() == pytest.approx(4 * 4.0)
    clock.t += 6.0  # two items in 10 s: 5 s each, three left
    progress.update()
    assert progress.elapsed == pytest.approx(10.0)
    assert progress.rate() == pytest.approx(0.2)
    assert progress.remaining() == pytest.approx(15.0)
    clock.t += 5.0  # time passing without an item lowers the rate
    assert progress.remaining() == pytest.approx(3 / (2 / 15))
    progress.update(n=3)
    assert progress.remaining() == 0.0


def test_log_lines_one_per_item_with_every_number():
    clock, stream = Clock(), io.StringIO()
    progress = Progress(4, "fricjam pack", stream=stream, tty=False, clock=clock)
    clock.t += 2.0
    progress.update(note="ok phi=0.830000")
    clock.t += 2.0
    progress.update(note="not_converged phi=0.800000")
    lines = stream.getvalue().splitlines(keepends=True)
    assert lines == [
        "fricjam pack: 1/4 ok phi=0.830000 (25%, 30/min, elapsed 2.00s, ETA 6.00s)\n",
        "fricjam pack: 2/4 not_converged phi=0.800000 (50%, 30/min, elapsed 4.00s, "
        "ETA 4.00s)\n",
    ]
    progress.close()  # adds nothing to a log
    assert stream.getvalue().count("\n") == 2 and "\r" not in stream.getvalue()


def test_terminal_bar_is_redrawn_in_place_and_ended_by_close(monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")  # a StringIO has no size of its own
    clock, stream = Clock(), Terminal()
    with Progress(4, "pack", stream=stream, clock=clock, min_interval=0.0) as progress:
        assert progress.tty  # detected from isatty()
        clock.t += 1.0
        progress.update(note="a long note about the first item")
        first = stream.getvalue()
        assert first.startswith("\rpack [" + "#" * (BAR_WIDTH // 4) + "-" * (BAR_WIDTH * 3 // 4)
                                + "] 1/4 25% 1/s elapsed 1.00s ETA 3.00s a long note")
        assert "\n" not in first
        clock.t += 1.0
        progress.update(note="short")
        second = stream.getvalue()[len(first):]
        # the shorter line is padded so no character of the previous one is left over
        assert second.startswith("\r") and len(second) == len(first)
        assert "2/4 50%" in second and second.rstrip().endswith("short")
    assert stream.getvalue().endswith("\n") and stream.getvalue().count("\n") == 1


def test_terminal_bar_fits_in_one_row(monkeypatch):
    monkeypatch.setenv("COLUMNS", "50")
    stream = Terminal()
    progress = Progress(3, "fricjam pack", stream=stream, clock=Clock())
    progress.update(note="a note that would wrap onto a second row of the terminal")
    assert len(progress.bar()) > 50
    assert stream.getvalue() == "\r" + progress.bar()[:49]


def test_terminal_redraws_are_throttled_but_the_last_item_is_always_drawn():
    clock, stream = Clock(), Terminal()
    progress = Progress(3, "p", stream=stream, clock=clock, min_interval=1.0)
    progress.update()  # drawn
    clock.t += 0.1
    progress.update()  # too soon: skipped
    assert stream.getvalue().count("\r") == 1
    clock.t += 0.1
    progress.update()  # the last one
    assert stream.getvalue().count("\r") == 2 and "3/3 100%" in stream.getvalue()


def test_tty_flag_overrides_the_stream():
    assert not Progress(1, "p", stream=Terminal(), tty=False).tty
    assert Progress(1, "p", stream=io.StringIO(), tty=True).tty
    assert not Progress(1, "p", stream=io.StringIO()).tty


def test_empty_and_bad_totals():
    progress = Progress(0, "p", stream=io.StringIO(), tty=False)
    assert progress.remaining() == 0.0 and "0/0" in progress.line()
    with pytest.raises(ValueError, match="total"):
        Progress(-1, "p")


PACK = ["-m", "fricjam", "pack", "--model", "frictionless", "--N", "6", "--seed", "3",
        "--count", "2"]


def test_pack_logs_lines_to_a_file(tmp_path):
    log = tmp_path / "pack.log"
    with open(log, "w") as handle:
        result = subprocess.run([sys.executable, *PACK, "-o", str(tmp_path / "a.nc")],
                                stdout=subprocess.DEVNULL, stderr=handle, timeout=300)
    assert result.returncode == 0, log.read_text()
    text = log.read_text()
    assert "\r" not in text
    lines = [line for line in text.splitlines() if " ETA " in line]
    assert [line.split()[2] for line in lines] == ["1/2", "2/2"]
    assert "(100%," in lines[-1] and lines[-1].endswith("ETA 0.00s)")


def test_pack_draws_a_bar_on_a_terminal(tmp_path):
    master, slave = pty.openpty()
    # a fresh pseudo-terminal reports 0 columns; give it a width that fits the bar
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 160, 0, 0))
    process = subprocess.Popen([sys.executable, *PACK, "-o", str(tmp_path / "a.nc")],
                               stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], 300)
        if not ready:
            process.kill()
            pytest.fail("fricjam pack wrote nothing for 300 s")
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(master)
    assert process.wait(timeout=60) == 0
    text = b"".join(chunks).decode()
    assert f"fricjam pack [{'#' * BAR_WIDTH}] 2/2 100%" in text
    bar_line = text.split("\r\n")[0]  # the terminal turns "\n" into "\r\n"
    assert bar_line.count("\r") == 2  # two redraws on one terminal line
    assert "fricjam pack: wrote" in text
