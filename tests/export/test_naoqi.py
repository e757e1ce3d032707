"""``gaitforge export --format naoqi``: the script against a fake ALMotion, the limits, the refusals."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.robot import load_robot

FAKE = Path(__file__).parent / "fake_naoqi"
NAO_LEGS = ["LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
            "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("naoqi")
    assert main(["export", "--format", "naoqi", "--steps", "6", "--out", str(out)]) == 0
    return out


def run_script(folder, tmp_path, *extra, start=None):
    nao = load_robot("nao")
    limits = {j.name: {"range": list(j.range), "max_speed": j.max_speed} for j in nao.joints}
    (tmp_path / "limits.json").write_text(json.dumps(limits))
    log = tmp_path / "calls.json"
    log.unlink(missing_ok=True)
    env = dict(os.environ, PYTHONPATH=str(FAKE), FAKE_NAOQI_LOG=str(log),
               FAKE_NAOQI_LIMITS=str(tmp_path / "limits.json"),
               FAKE_NAOQI_START=json.dumps(start or {}))
    done = subprocess.run([sys.executable, str(folder / "walk_naoqi.py"), "--ip", "192.0.2.1", *extra],
                          env=env, capture_output=True, text=True, timeout=60)
    calls = json.loads(log.read_text()) if log.exists() else []
    return done, calls


def test_script_makes_one_checked_angle_interpolation_call(exported, tmp_path):
    done, calls = run_script(exported, tmp_path, "--rest")
    assert done.returncode == 0, done.stderr
    order = [c["call"] for c in calls if c["call"] != "ALProxy"]
    assert order == ["ALMotion.wakeUp", "ALRobotPosture.goToPosture", "ALMotion.getAngles",
                     "ALMotion.angleInterpolation", "ALMotion.rest"]
    posture = next(c for c in calls if c["call"] == "ALRobotPosture.goToPosture")
    assert posture["posture"] == "StandInit"
    call = next(c for c in calls if c["call"] == "ALMotion.angleInterpolation")
    assert call["names"] == NAO_LEGS  # the real Nao's names; RHipYawPitch follows LHipYawPitch's motor
    keys = {len(a) for a in call["angleLists"]} | {len(t) for t in call["timeLists"]}
    assert len(keys) == 1
    times = np.array(call["timeLists"][0])
    assert np.all(np.diff(times) > 0) and times[0] > 0


def test_keyframes_stand_up_walk_and_stop_to_stand(exported):
    doc = json.loads((exported / "gait_naoqi.json").read_text())
    angles = np.array(doc["angleLists"])
    times = np.array(doc["timeLists"][0])
    assert doc["limits_from"] == "nao" and doc["isAbsolute"] is True
    # the first walk key comes after the stand-up ramp; the last key returns to the first posture
    assert times[0] == pytest.approx(doc["ramp_in_s"]) and doc["ramp_in_s"] >= 1.5
    assert times[-1] - times[-2] == pytest.approx(doc["ramp_out_s"])
    np.testing.assert_allclose(angles[:, -1], angles[:, 0])
    # the walk keys are at 50 Hz, and the knees bend while walking
    assert np.diff(times[:-1]) == pytest.approx(np.full(len(times) - 2, 0.02))
    knee = doc["names"].index("LKneePitch")
    assert angles[knee].max() - angles[knee].min() > 0.2
    # each ramp averages at most 20 % of every joint's speed limit
    start = np.array([doc["stand_init"][n] for n in doc["names"]])
    limit = np.array([doc["max_speed"][n] for n in doc["names"]])
    assert np.all(np.abs(angles[:, 0] - start) / times[0] <= 0.2 * limit + 1e-12)
    assert np.all(np.abs(angles[:, -1] - angles[:, -2]) / doc["ramp_out_s"] <= 0.2 * limit + 1e-12)


def copy_export(exported, folder, doc):
    folder.mkdir()
    (folder / "gait_naoqi.json").write_text(json.dumps(doc))
    (folder / "walk_naoqi.py").write_text((exported / "walk_naoqi.py").read_text())
    return folder


def test_script_waits_longer_when_the_robot_stands_far_from_the_first_posture(exported, tmp_path):
    # knees straight after StandInit, and a stand-up bound of 5 % of the speed limits: the first
    # move needs 0.99 rad / (0.05 · 6.4 rad/s) ≈ 3.1 s, longer than the file's 1.5 s, so the script delays
    doc = json.loads((exported / "gait_naoqi.json").read_text())
    doc["ramp_speed_fraction"] = 0.05
    folder = copy_export(exported, tmp_path / "slow", doc)
    done, calls = run_script(folder, tmp_path, start={"LKneePitch": 0.0, "RKneePitch": 0.0})
    assert done.returncode == 0, done.stderr
    assert "starting" in done.stdout
    call = next(c for c in calls if c["call"] == "ALMotion.angleInterpolation")
    knee = doc["names"].index("LKneePitch")
    first = call["timeLists"][knee][0]
    assert first > doc["timeLists"][0][0]
    assert doc["angleLists"][knee][0] / first == pytest.approx(0.05 * 6.4)
    # the delay shifts every key alike
    np.testing.assert_allclose(np.diff(call["timeLists"][0]), np.diff(doc["timeLists"][0]))


def test_the_fake_rejects_a_call_beyond_the_limits(exported, tmp_path):
    # the fake is a real check: keys squeezed into a tenth of the time break the speed limits
    doc = json.loads((exported / "gait_naoqi.json").read_text())
    doc["timeLists"] = [[t / 10 for t in row] for row in doc["timeLists"]]
    doc["ramp_in_s"] /= 10
    doc["ramp_speed_fraction"] = 10.0  # so the script does not delay the squeezed keys
    done, calls = run_script(copy_export(exported, tmp_path / "bad", doc), tmp_path)
    assert done.returncode != 0 and "above" in done.stderr


def test_dry_run_needs_no_robot(exported):
    done = subprocess.run([sys.executable, str(exported / "walk_naoqi.py"), "--dry-run"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "ALMotion.angleInterpolation(['LHipYawPitch'" in done.stdout


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--period", "0.5"], "robot 'nao' cannot follow this gait: "),
        (["--hip-yaw-pitch", "free"], "one motor drives both"),
        (["--robot", "K1"], "the Nao does not"),
    ],
)
def test_a_gait_the_nao_cannot_follow_is_refused_in_one_line(tmp_path, capsys, argv, message):
    assert main(["export", "--format", "naoqi", "--steps", "4", *argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "walk_naoqi.py").exists()
