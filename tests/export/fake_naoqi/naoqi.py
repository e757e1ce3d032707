"""A fake NAOqi SDK for the exported script: ``ALProxy("ALMotion" | "ALRobotPosture", ip, port)``.

The fake ALMotion checks ``angleInterpolation(names, angleLists, timeLists, isAbsolute)`` the way
the real one takes it — names a list of known joint names, one angle list and one time list per
joint, each time list as long as its angle list, times positive and strictly increasing — and
further, against the limits given in ``FAKE_NAOQI_LIMITS`` (a JSON file {name: {"range": [lo, hi],
"max_speed": v}}): every key within the joint's range and the average speed from the previous key
(from the angles ``getAngles`` reported, for the first) within the limit. A failed check raises
RuntimeError, as NAOqi does; every call is appended to the JSON log ``FAKE_NAOQI_LOG``.
``FAKE_NAOQI_START`` (JSON {name: angle}) sets the leg angles the robot stands at after StandInit.
"""

# ruff: noqa: UP031 - %-formatting, as the Python 2 NAOqi SDK the script also runs with
import json
import os

STAND_INIT = {"HipYawPitch": 0.0, "HipRoll": 0.0, "HipPitch": -0.45, "KneePitch": 0.70, "AnklePitch": -0.35,
              "AnkleRoll": 0.0}


def _log(entry):
    path = os.environ["FAKE_NAOQI_LOG"]
    calls = json.load(open(path)) if os.path.exists(path) else []
    calls.append(entry)
    with open(path, "w") as handle:
        json.dump(calls, handle)


def _limits():
    with open(os.environ["FAKE_NAOQI_LIMITS"]) as handle:
        return json.load(handle)


class FakeMotion:
    def __init__(self):
        self.limits = _limits()
        start = json.loads(os.environ.get("FAKE_NAOQI_START", "{}"))
        self.angles = {}
        for name in self.limits:
            self.angles[name] = start.get(name, STAND_INIT.get(name[1:], 0.0))

    def wakeUp(self):
        _log({"call": "ALMotion.wakeUp"})

    def rest(self):
        _log({"call": "ALMotion.rest"})

    def getAngles(self, names, use_sensors):
        _log({"call": "ALMotion.getAngles", "names": list(names), "useSensors": use_sensors})
        return [self.angles[n] for n in names]

    def angleInterpolation(self, names, angle_lists, time_lists, is_absolute):
        if not (isinstance(names, list) and all(isinstance(n, str) for n in names) and names):
            raise RuntimeError("names must be a non-empty list of joint names")
        unknown = [n for n in names if n not in self.limits]
        if unknown:
            raise RuntimeError("unknown joints %s" % unknown)
        if len(set(names)) != len(names):
            raise RuntimeError("a joint is named twice")
        if not (isinstance(angle_lists, list) and len(angle_lists) == len(names)):
            raise RuntimeError("one angle list per joint: %d names, %d lists" % (len(names), len(angle_lists)))
        if not (isinstance(time_lists, list) and len(time_lists) == len(names)):
            raise RuntimeError("one time list per joint: %d names, %d lists" % (len(names), len(time_lists)))
        if is_absolute is not True:
            raise RuntimeError("isAbsolute must be True")
        for name, angles, times in zip(names, angle_lists, time_lists):
            if len(angles) != len(times) or not angles:
                raise RuntimeError("%s: %d angles for %d times" % (name, len(angles), len(times)))
            low, high = self.limits[name]["range"]
            speed_limit = self.limits[name]["max_speed"]
            previous_t, previous_q = 0.0, self.angles[name]
            for t, q in zip(times, angles):
                if not t > previous_t:
                    raise RuntimeError("%s: time %r after %r is not increasing" % (name, t, previous_t))
                if not low - 1e-9 <= q <= high + 1e-9:
                    raise RuntimeError("%s: %r rad outside %r..%r" % (name, q, low, high))
                speed = abs(q - previous_q) / (t - previous_t)
                if speed > speed_limit * (1 + 1e-9):
                    raise RuntimeError("%s: %.3f rad/s before t = %.3f s, above %.3f" % (name, speed, t, speed_limit))
                previous_t, previous_q = t, q
            self.angles[name] = angles[-1]
        _log({"call": "ALMotion.angleInterpolation", "names": names, "angleLists": angle_lists,
              "timeLists": time_lists, "isAbsolute": is_absolute})


class FakePosture:
    def goToPosture(self, name, speed):
        _log({"call": "ALRobotPosture.goToPosture", "posture": name, "speed": speed})
        return True


def ALProxy(module, ip, port):
    _log({"call": "ALProxy", "module": module, "ip": ip, "port": port})
    if module == "ALMotion":
        return FakeMotion()
    if module == "ALRobotPosture":
        return FakePosture()
    raise RuntimeError("no module %s" % module)
