"""Lazy package exports: a name comes from its home on first use, and only then."""

from __future__ import annotations

import inspect
import math
import subprocess
import sys

import pytest

import gaitforge.engine
import gaitforge.export
import gaitforge.kinematics
import gaitforge.optimize
import gaitforge.optimize.experiment
import gaitforge.plan
import gaitforge.stability
from gaitforge.lazy import lazy_exports


def test_a_name_is_imported_from_its_home_and_kept():
    namespace: dict = {}
    getattr_, dir_, all_ = lazy_exports("pkg", {"sqrt": "math"}, namespace)


    assert getattr_("sqrt") is math.sqrt and namespace["sqrt"] is math.sqrt
    assert all_ == ["sqrt"] and "sqrt" in dir_()


def test_an_unknown_name_is_an_attribute_error_naming_it():
    getattr_, _, _ = lazy_exports("pkg", {}, {})
    with pytest.raises(AttributeError, match="module 'pkg' has no attribute 'nope'"):
        getattr_("nope")


LAZY_PACKAGES = [gaitforge.engine, gaitforge.export, gaitforge.kinematics, gaitforge.optimize,
                 gaitforge.optimize.experiment, gaitforge.plan, gaitforge.stability]


@pytest.mark.parametrize("package", LAZY_PACKAGES, ids=lambda package: package.__name__)
def test_every_exported_name_resolves(package):
    for name in package.__all__:
        value = getattr(package, name)
        # a submodule of the same name, imported first, would shadow the name (module attributes win)
        assert value is not None and not inspect.ismodule(value), name


def test_one_planner_module_does_not_load_scipy():
    code = "import sys, gaitforge.plan.trajectory, gaitforge.stability.accelerations; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
