"""Fuzz and time the RoboCup 3D perception parser.

Parses N (default 100,000) seeded random mutations of the captured server
messages (truncations, character flips, parenthesis insertions and
deletions, spliced fragments), counts how many parsed and how many raised
ProtocolError, and fails (exit 1) on any other exception. Then it times the
parse of each server's largest real perception.

    PYTHONPATH=src python bench/parser_fuzz.py [--count N] [--seed S] [--samples DIR]
"""

from __future__ import annotations

import argparse
import logging
import platform
import random
import sys
import time
import traceback
from pathlib import Path

from _samples import samples_dir  # bench/_samples.py: run the benches from anywhere as scripts
from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.fakeserver import read_capture
from gaitforge.rcss.framing import FrameDecoder, encode
from gaitforge.rcss.perception import parse_perception
from gaitforge.rcss.sexpr import parse

CAPTURES = {
    "rcssservermj (K1)": "rcssservermj-k1-perceptions.txt",
    "rcssserver3d (Nao)": "rcssserver3d-nao-perceptions.txt",
}
_NOISE = "()() \t\n0123456789.-eaxnN\u00e9\u2003\x00"


def main() -> int:
    """Run the fuzz and the timings; 0 if only ProtocolError was ever raised."""
    args = _arguments()
    folder = samples_dir(args.samples)
    captures = {server: read_capture(folder / name) for server, name in CAPTURES.items()}
    samples = [msg for msgs in captures.values() for msg in msgs]
    # Skipped parts are logged as warnings; 100,000 of them would drown the figures.
    logging.getLogger("gaitforge.rcss").disabled = True
    print(
        f"python {platform.python_version()} ({platform.python_implementation()}), {len(samples)} samples from {folder}"
    )
    failures = _fuzz_parser(samples, args.count, args.seed)
    failures += _fuzz_decoder(samples, max(args.count // 10, 1), args.seed)
    for server, msgs in captures.items():
        _time_real(f"{server}: largest real perception", max(msgs, key=len))
    game = full_game_perception(max(captures["rcssservermj (K1)"], key=len))
    _time_real("rcssservermj (K1): same with 10 robots in view", game)
    if failures:
        print(f"FAIL: {failures} inputs raised something other than ProtocolError")
        return 1
    print("OK: nothing but ProtocolError was raised")
    return 0


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="mutated messages to parse (default 100000)")
    parser.add_argument("--seed", type=int, default=20240601, help="random seed (default 20240601)")
    parser.add_argument("--samples", type=Path, default=None, help="folder with the captured *-perceptions.txt")
    return parser.parse_args()


_ODD_ATOMS = ["nan", "inf", "1e999", "-", "abc", "0x1F", "1_0", "\u00e9", "()", "(", ")", "(pol 1 2)", "(n)"]
_KINDS = ["truncate", "flip", "paren", "cut", "drop_paren", "splice", "atom", "atom", "atom"]


def mutate(text: str, rng: random.Random, samples: list[str]) -> str:
    """``text`` after 1-4 random edits of the kinds a broken link or a buggy server produces.

    Most edits break the parentheses (the message is then rejected as a
    whole); the ``atom`` edits keep them balanced, so the perception layer
    sees well-formed trees with bad values, missing fields and odd nesting.
    """
    for _ in range(rng.randint(1, 4)):
        at = rng.randrange(len(text) + 1)
        kind = rng.choice(_KINDS)
        if kind == "truncate":
            text = text[:at]
        elif kind == "flip":
            text = text[:at] + rng.choice(_NOISE) + text[at + 1 :]
        elif kind == "paren":
            text = text[:at] + rng.choice("()") + text[at:]
        elif kind == "cut":
            text = text[:at] + text[at + rng.randint(1, 8) :]
        elif kind == "drop_paren":
            spots = [i for i, c in enumerate(text) if c in "()"]
            if spots:
                spot = rng.choice(spots)
                text = text[:spot] + text[spot + 1 :]
        elif kind == "splice":
            donor = rng.choice(samples)
            start = rng.randrange(len(donor))
            text = text[:at] + donor[start : start + rng.randint(1, 60)] + text[at:]
        else:
            text = _replace_atom(text, at, rng)
    return text


def _replace_atom(text: str, at: int, rng: random.Random) -> str:
    """Replace the atom at or after ``at`` by an odd one (or by nothing)."""
    start = at
    while start < len(text) and text[start] in "() ":
        start += 1
    end = start
    while end < len(text) and text[end] not in "() ":
        end += 1
    return text[:start] + rng.choice([*_ODD_ATOMS, ""]) + text[end:]


def full_game_perception(text: str, players: int = 10) -> str:
    """A real K1 perception with ``players`` robots added to its ``See``, as in a full game (~3 KB)."""
    if not text.endswith("))") or "(See " not in text:
        return text
    robots = "".join(
        f"(P (team them)(id {i})(head (pol {3 + i}.41 {i * 7 - 30}.5 -4.12))"
        f"(lfoot (pol {3 + i}.52 {i * 7 - 31}.25 -9.87))(rfoot (pol {3 + i}.55 {i * 7 - 29}.75 -9.91)))"
        for i in range(1, players + 1)
    )
    return text[:-1] + robots + ")"


def _fuzz_parser(samples: list[str], count: int, seed: int) -> int:
    """Parse ``count`` mutations; print the tallies and the rate; return the number of bad exceptions."""
    rng = random.Random(seed)
    inputs = [mutate(rng.choice(samples), rng, samples) for _ in range(count)]
    parsed = rejected = with_skips = bad = 0
    start = time.perf_counter()
    for text in inputs:
        try:
            perception = parse_perception(text)
        except ProtocolError:
            rejected += 1
            continue
        except Exception:  # the point of the bench is to catch these
            bad += 1
            if bad <= 3:
                print(f"UNEXPECTED on {text[:120]!r}:\n{traceback.format_exc()}")
            continue
        parsed += 1
        with_skips += bool(perception.malformed)
    elapsed = time.perf_counter() - start
    print(f"perceptions: {count} mutated messages in {elapsed:.2f} s = {count / elapsed:,.0f} messages/s")
    print(f"  parsed {parsed} ({with_skips} with skipped parts), ProtocolError {rejected}, other exceptions {bad}")
    return bad


def _fuzz_decoder(samples: list[str], count: int, seed: int) -> int:
    """Feed ``count`` mutated frame streams to FrameDecoder, strict and resyncing."""
    rng = random.Random(seed + 1)
    good = errors = bad = 0
    for i in range(count):
        stream = bytearray(b"".join(encode(rng.choice(samples)) for _ in range(3)))
        for _ in range(rng.randint(1, 3)):
            stream[rng.randrange(len(stream))] = rng.randrange(256)
        decoder = FrameDecoder(resync=bool(i % 2))
        try:
            at = rng.randrange(len(stream))
            good += len(list(decoder.feed(stream[:at]))) + len(list(decoder.feed(stream[at:])))
        except ProtocolError:
            errors += 1
        except Exception:  # caught to be counted and reported
            bad += 1
            if bad <= 3:
                print(f"UNEXPECTED in FrameDecoder:\n{traceback.format_exc()}")
    print(f"frames: {count} mutated 3-frame streams, {good} frames decoded,", end=" ")
    print(f"ProtocolError {errors}, other exceptions {bad}")
    return bad


def _time_real(label: str, text: str, runs: int = 3000) -> None:
    """Mean time of parse_perception (and of the bare S-expression parse) on one real message."""
    means = {}
    for name, func in (("parse_perception", parse_perception), ("sexpr.parse", parse)):
        func(text)  # warm up
        best = float("inf")
        for _ in range(5):  # best of 5 means: the figure least disturbed by other processes
            start = time.perf_counter()
            for _ in range(runs):
                func(text)
            best = min(best, (time.perf_counter() - start) / runs)
        means[name] = best * 1e6
    print(
        f"{label} ({len(text)} chars): parse_perception {means['parse_perception']:.1f} µs,"
        f" sexpr.parse alone {means['sexpr.parse']:.1f} µs"
    )


if __name__ == "__main__":
    sys.exit(main())
