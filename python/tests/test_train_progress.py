"""Training progress in a log (issue 23, defect 4): no tqdm carriage returns,
a line at most every N seconds with samples/s and the epoch's time left.
Needs no PyTorch."""
import re

from libtrav import train


def test_log_progress_lines(capsys, monkeypatch):
    clock = iter(range(0, 1000, 7))              # each batch takes 7 "seconds"
    monkeypatch.setattr(train.time, "time", lambda: float(next(clock)))
    out = list(train._log_progress(iter(range(20)), 20, "epoch 2/9", batch=256, every_s=30))
    assert out == list(range(20))                # every item passes through
    lines = capsys.readouterr().err.splitlines()
    assert lines and "\r" not in "".join(lines)
    assert all(re.fullmatch(r"epoch 2/9: \d+/20 batches, \d+ samples/s, ETA \d+m\d\ds", s)
               for s in lines), lines
    assert 3 <= len(lines) <= 5                  # 20 x 7 s = 140 s: one line per >= 30 s
    k = int(lines[0].split(": ")[1].split("/")[0])
    assert lines[0].endswith(f"{256 / 7:.0f} samples/s, ETA {(20 - k) * 7 // 60}m{(20 - k) * 7 % 60:02d}s")


def test_quiet_and_terminal(monkeypatch, capsys):
    assert list(train._progress(iter([1, 2]), 2, "e", True, 8)) == [1, 2]
    assert capsys.readouterr().err == ""
