"""The simulator's commands refuse bad input before any simulation: one line, exit status 2."""

import time

import pytest

from knotasp.cli import main

BAD = [
    ["simulate", "ravel", "overhand", "--seed", "-1"],
    ["simulate", "ravel", "overhand", "--seed", "x"],
    ["simulate", "ravel", "overhand", "--video", "/proc/no/such/dir/x.gif"],
    ["simulate", "ravel", "overhand", "--video", "out.webm"],
    ["simulate", "ravel", "overhand", "--video", "{tmp}/missing/x.gif"],
    ["simulate", "ravel", "bowknot"],
    ["simulate", "ravel", "1u+ 2u+ 1l+ 2l+"],
    ["simulate", "ravel", "overhand", "--ops"],
    ["simulate", "ravel", "overhand", "--ops", "UO_V"],
    ["simulate", "tie", "fig7", "--fix-left"],
    ["simulate", "convert", "overhand"],
    ["simulate", "convert", "overhand", "figure-eight", "--fix-right"],
    ["simulate", "convert", "overhand", "bowknot"],
    ["simulate", "ravel", "overhand", "figure-eight"],
    ["simulate", "ravel", "overhand", "--max-wall", "-1"],
    ["scene", "overhand", "--settle", "-3"],
    ["scene", "overhand", "--settle", "nan"],
    ["scene", "overhand", "-o", "{tmp}/frame.jpg"],
    ["draw", "overhand", "-o", "{tmp}/missing/x.png"],
    ["trials", "ravel", "overhand", "--trials", "0"],
    ["trials", "ravel", "overhand", "--workers", "0"],
    ["trials", "ravel", "overhand", "--first-seed", "-5"],
    ["trials", "ravel", "overhand", "--json", "{tmp}/missing/t.json"],
    ["trials", "ravel", "overhand", "--csv", "{tmp}/t.txt"],
    ["trials", "ravel", "overhand", "--videos", "{tmp}/missing"],
    ["trials", "ravel", "overhand", "fig7"],
    ["trials", "convert", "overhand"],
    ["trials", "tie", "fig7", "--address", "127.0.0.1:6379"],
    ["trials", "ravel", "no-such-knot"],
    ["simulate", "ravel", "overhand", "--faults", "slip,wobble"],
    ["simulate", "ravel", "overhand", "--faults", ","],
    ["simulate", "ravel", "overhand", "--faults", "slip", "--fault-rate", "0"],
    ["simulate", "ravel", "overhand", "--fault-rate", "-1"],
    ["simulate", "ravel", "overhand", "--fault-rate", "nan"],
    ["trials", "ravel", "overhand", "--faults", "drop_frame"],
    ["trials", "ravel", "overhand", "--faults", "unreachable", "--fault-rate", "often"],
]


@pytest.mark.parametrize("argv", BAD, ids=[" ".join(a) for a in BAD])
def test_bad_input_is_refused_at_once(argv, tmp_path, capsys) -> None:
    started = time.monotonic()
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    assert time.monotonic() - started < 10.0  # refused, not simulated
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("knotasp: "), err
    assert not (tmp_path / "missing").exists()  # no folder made for an output
