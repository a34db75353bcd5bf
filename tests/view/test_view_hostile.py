"""Hostile input to the live view: a host this machine cannot serve on is a named error before
the server starts (``--host 256.256.256.256`` hung: the server retried name resolution on every
port), and a crafted GUI message (a knee "sideways", a NaN motor angle, a string payload) is
refused: the control is set back to its last valid value and the view keeps working."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import clavel
from clavel import cli
from clavel.errors import InputError
from clavel.view import Viewer
from clavel.view.scene import check_host

BROWSER = SimpleNamespace(client=object())


def crafted(handle, value) -> None:
    """Sets ``handle`` as a browser's message does: the server casts the value to the control's
    type (float("nan") passes; float("heavy") is the server's own error) and keeps it, whatever
    the control's options or range."""
    handle._impl.value = type(handle._impl.value)(value)


@pytest.fixture(scope="module")
def viewer():
    v = Viewer(clavel.preset("default"), "default", port=0, background=False)
    yield v
    v.stop()


@pytest.mark.parametrize("host, message", [("256.256.256.256", "does not resolve"),
                                           ("no such host", "does not resolve"),
                                           ("192.0.2.1", "cannot serve on host")])  # TEST-NET-1: not this machine
def test_a_host_this_machine_cannot_serve_on_is_an_input_error(host, message):
    with pytest.raises(InputError, match=message):
        check_host(host)


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost", "0.0.0.0", ""])
def test_the_hosts_of_this_machine_pass(host):
    check_host(host)


def test_the_command_line_says_so_with_exit_2(capsys):
    code = cli.main(["view", "--no-browser", "--port", "0", "--duration", "0", "--host", "256.256.256.256"])
    err = capsys.readouterr().err
    assert code == 2 and "host '256.256.256.256' does not resolve" in err


def test_a_knee_set_sideways_is_refused_and_the_view_keeps_moving(viewer):
    viewer.move_to([0.0, 0.0, -0.7], knees="out")
    crafted(viewer.knees[1], "sideways")  # not an option of the dropdown: the server keeps it
    viewer._on_knee(BROWSER)
    assert viewer.knees[1].value == "out"  # set back, for every client
    # Every later move works (before: each raised InputError until the view was restarted).
    r = viewer.move_to([0.02, 0.0, -0.72])
    assert r.reachable and r.knees == ("out", "out", "out")
    viewer.knees[2].value = "in"
    viewer._on_knee(BROWSER)
    assert viewer.readout.knees == ("out", "out", "in")
    viewer.knees[2].value = "out"
    viewer._on_knee(BROWSER)


@pytest.mark.parametrize("value", [math.nan, math.inf, 720.0, -1e308])
def test_a_motor_angle_out_of_the_slider_is_refused(viewer, value):
    viewer.set_angles(np.radians([10.0, -20.0, -5.0]))
    before = viewer.readout
    crafted(viewer.motors[0], value)
    viewer._on_motor(BROWSER)
    assert viewer.motors[0].value == pytest.approx(10.0)
    assert viewer.readout is before


def test_an_assembly_mode_not_offered_is_refused(viewer):
    crafted(viewer.assembly, "sideways")
    viewer._on_motor(BROWSER)
    assert viewer.assembly.value in ("below", "above")


@pytest.mark.parametrize("value", [math.nan, -1.0, math.inf])
def test_a_payload_not_a_mass_is_refused(viewer, value):
    viewer.move_to([0.0, 0.0, -0.7])
    crafted(viewer.payload, value)
    viewer._on_load(BROWSER)
    assert viewer.payload.value == 1.0 and np.isfinite(viewer.readout.torques).all()


@pytest.mark.parametrize("value", [math.nan, 1e308, -math.inf])
def test_a_target_not_a_length_is_refused(viewer, value):
    viewer.move_to([0.0, 0.0, -0.7])
    before = viewer.readout
    crafted(viewer.target[0], value)
    viewer._on_target(BROWSER)
    assert viewer.target[0].value == 0.0 and viewer.readout is before


def test_a_drag_to_nowhere_is_ignored(viewer):
    viewer.move_to([0.0, 0.0, -0.7])
    before = viewer.readout
    for position in ((math.nan, 0.0, 0.0), (1e308, 0.0, 0.0), (0.0, 0.0), "abc"):
        viewer._on_drag(SimpleNamespace(client=BROWSER.client, target=SimpleNamespace(position=position)))
        assert viewer.readout is before


@pytest.mark.parametrize("value", [math.nan, 1e9])
def test_a_slice_off_the_slider_is_refused(viewer, value):
    z = viewer.slice_z.value
    crafted(viewer.slice_z, value)
    viewer._on_slice(BROWSER)
    assert viewer.slice_z.value == z
