"""``python -m gaitforge.servers.rcssservermj_entry [--gaitforge-no-referee] <rcssservermj options>``.

rcsssmj's own ``rcssservermj`` entry point, optionally with the referee off.
rcsssmj 0.2.1 has no switch for that, so this wrapper swaps in a referee that
only keeps the clock (as the original does first each step) and never
judges: no fouls, no play-mode changes, no repositioned players. The play mode
stays BeforeKickOff, so ``(beam x y θ)`` keeps working for a lone walker.
"""

from __future__ import annotations

import sys

NO_REFEREE_FLAG = "--gaitforge-no-referee"


def main() -> None:
    argv = sys.argv[1:]
    referee = NO_REFEREE_FLAG not in argv
    # Imported here, not at the top: importing rcsssmj.__main__ opens ./console.log (as its script does).
    import rcsssmj.__main__ as mj_main  # noqa: PLC0415 - side effect on import, see above
    from rcsssmj.games.soccer.play_mode import PlayMode  # noqa: PLC0415 - same package, same reason
    from rcsssmj.games.soccer.sim.soccer_referee import SoccerReferee  # noqa: PLC0415 - same reason

    if not referee:

        class ClockOnlyReferee(SoccerReferee):
            """Keeps the game clock (as SoccerReferee.referee does first), judges nothing."""

            def referee(self) -> None:
                self._fouls.clear()
                state = self.game.game_state
                state.update(
                    self.game.sim_time,
                    progress_play_time=state.play_mode not in (PlayMode.BEFORE_KICK_OFF, PlayMode.GAME_OVER),
                )
                self._did_act = False

        mj_main.SoccerReferee = ClockOnlyReferee  # type: ignore[misc]  # soccer_sim() looks the name up here
    sys.argv = ["rcssservermj", *(a for a in argv if a != NO_REFEREE_FLAG)]
    mj_main.soccer_sim()


if __name__ == "__main__":
    main()
