"""``python -m gaitforge.servers.rcssservermj_entry``: rcsssmj's server, with the referee swapped for a clock.

rcsssmj's ``__main__`` opens ``./console.log`` and configures logging when
imported, so each check runs in a fresh interpreter in a temporary folder,
with rcsssmj's ``soccer_sim`` replaced by a recorder (no server starts).
The real server with the referee off: ``tests/servers/test_launcher.py`` (slow).
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from gaitforge.servers.rcssservermj_entry import NO_REFEREE_FLAG

pytestmark = pytest.mark.skipif(importlib.util.find_spec("rcsssmj") is None,
                                reason="rcsssmj (the optional extra 'rcss') is not installed")  # fmt: skip

PROBE = textwrap.dedent("""
    import json, sys
    from types import SimpleNamespace
    import rcsssmj.__main__ as mj
    from rcsssmj.games.soccer.play_mode import PlayMode
    from rcsssmj.games.soccer.sim.soccer_referee import SoccerReferee
    seen = {}

    def soccer_sim():
        seen["argv"] = sys.argv[:]
        seen["referee"] = mj.SoccerReferee

    mj.soccer_sim = soccer_sim
    from gaitforge.servers import rcssservermj_entry
    sys.argv = ["rcssservermj_entry", *json.loads(sys.argv[1])]
    rcssservermj_entry.main()
    referee_class = seen["referee"]
    report = {"argv": seen["argv"], "swapped": referee_class is not SoccerReferee,
              "subclass": issubclass(referee_class, SoccerReferee)}
    if report["swapped"]:
        # One referee step on a game in BeforeKickOff: the clock is updated, without play time; fouls forgotten.
        calls = []
        state = SimpleNamespace(play_mode=PlayMode.BEFORE_KICK_OFF,
                                update=lambda t, progress_play_time: calls.append((t, progress_play_time)))
        referee = referee_class(SimpleNamespace(game_state=state, sim_time=1.5))
        referee.fouls["someone"] = ["a foul"]
        referee.referee()
        report.update(calls=calls, fouls=len(referee.fouls))
    print(json.dumps(report))
""")


def _probe(tmp_path: Path, argv: list[str]) -> dict:
    done = subprocess.run([sys.executable, "-c", PROBE, json.dumps(argv)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_without_the_flag_it_is_rcsssmj_itself(tmp_path: Path) -> None:
    report = _probe(tmp_path, ["--aport", "4000", "--sync"])
    assert report["argv"] == ["rcssservermj", "--aport", "4000", "--sync"]
    assert not report["swapped"]


def test_the_flag_swaps_in_a_referee_that_only_keeps_the_clock(tmp_path: Path) -> None:
    report = _probe(tmp_path, ["--host", "127.0.0.1", NO_REFEREE_FLAG, "--sync"])
    assert report["argv"] == ["rcssservermj", "--host", "127.0.0.1", "--sync"]  # the flag is not passed on
    assert report["swapped"] and report["subclass"]
    assert report["calls"] == [[1.5, False]] and report["fouls"] == 0
