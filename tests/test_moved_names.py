"""The names that moved to clavel.firmware keep working where users import them today, for one
release: ``clavel.conventions.from_klipper`` (and the rest of Klipper's and RepRapFirmware's, and
``workspace_settings``), ``clavel.export.grbl.*`` (FluidNC's and grblHAL's). Each alias is the
moved object itself, not a copy."""

from __future__ import annotations

import pickle

import pytest

import clavel
from clavel import conventions as cv
from clavel import firmware as fw
from clavel.export import grbl

KLIPPER = ["KlipperConfig", "KlipperRobot", "read_klipper", "from_klipper", "to_klipper", "klipper_angles_to_theta1",
           "theta1_to_klipper_angles", "klipper_position_mm_to_p", "p_to_klipper_position_mm",
           "KLIPPER_DEFAULT_ANGLES_DEG"]
RRF = ["RRFConfig", "RRF_TOWER_ANGLES_DEG", "RRF_DEFAULTS", "read_rrf", "from_rrf", "to_rrf"]


def test_the_firmware_names_of_conventions_are_those_of_clavel_firmware():
    for name in KLIPPER:
        assert getattr(cv, name) is getattr(fw.klipper, name), name
    for name in RRF:
        assert getattr(cv, name) is getattr(fw.rrf, name), name
    assert cv.FirmwareConfigError is fw.FirmwareConfigError
    assert cv.workspace_settings is fw.workspace_settings
    assert set(cv.MOVED_TO_FIRMWARE) == set(KLIPPER + RRF + ["FirmwareConfigError", "workspace_settings"])
    from clavel.conventions import FirmwareConfigError, from_klipper, read_rrf
    assert (from_klipper, read_rrf, FirmwareConfigError) == (fw.klipper.from_klipper, fw.rrf.read_rrf,
                                                             fw.FirmwareConfigError)
    namespace: dict[str, object] = {}
    exec("from clavel.conventions import *", namespace)
    assert namespace["to_klipper"] is fw.klipper.to_klipper and namespace["from_paper"] is cv.from_paper
    with pytest.raises(AttributeError, match="has no attribute 'from_marlin'"):
        cv.from_marlin  # noqa: B018


def test_the_names_of_export_grbl_are_those_of_the_firmware_modules():
    for name in grbl.__all__:
        moved = getattr(fw.fluidnc, name, None) or getattr(fw.grblhal, name, None) or getattr(fw._shared, name)
        assert getattr(grbl, name) is moved, name
    assert grbl.FirmwareRangeWarning is fw.FirmwareRangeWarning
    assert {"read_fluidnc", "to_grblhal", "side_to_radius"} <= set(dir(grbl))


def test_the_firmwares_are_registered_in_one_place():
    assert list(fw.FIRMWARES) == ["klipper", "rrf", "fluidnc", "grblhal"]
    assert list(cv.CONVENTIONS) == ["clavel", "paper", "williams", "tutorial", "klipper", "rrf", "fluidnc", "grblhal"]
    for name, module in fw.FIRMWARES.items():
        assert cv.convention(name) is module.CONVENTION
    formats = [f.name for f in clavel.robotfile.registered_formats()]
    assert formats == ["klipper", "rrf", "fluidnc", "grblhal"]
    # A robot is spoken to in a firmware's convention through the Delta (clavel.robot imports no convention).
    view = clavel.preset("default").in_convention("klipper", shoulder_height=1.2)
    assert isinstance(view, cv.InConvention) and view.convention is fw.klipper.CONVENTION


def test_an_exported_parameter_pickled_before_the_move_still_loads():
    robot = clavel.preset("default")
    williams = cv.to_williams(robot)
    # What pickle wrote for s_B when its class was clavel.conventions._Exact.
    old = pickle.dumps(williams["s_B"], protocol=0)
    assert b"cclavel._convert\nExact\n" in old
    back = pickle.loads(old.replace(b"cclavel._convert\nExact\n", b"cclavel.conventions\n_Exact\n"))
    assert cv.from_williams(**{**williams, "s_B": back}).base_radius == robot.base_radius
