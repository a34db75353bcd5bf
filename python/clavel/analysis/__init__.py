"""Workspace and singularity maps at scale: volumes, slices, boundaries, singular loci, firmware
limits, the paper's named postures and its claims checked for the robot at hand.

Every function takes a :class:`~clavel.Delta` and returns numpy arrays or small frozen
dataclasses; SI units throughout (metres, radians, m^3). The heavy lifting runs through the
batch kernels (:meth:`Delta.map_grid`, :meth:`Delta.analyse`, :meth:`Delta.ik`,
:meth:`Delta.fk_chain`): grids are evaluated in one call, and every bisection advances all of
its edges or rays at once. What each function computes and how accurately is stated in its
docstring and in ``docs/ANALYSIS.md``.

One module per concept; every public name is importable from ``clavel.analysis`` itself:

* ``workspace``: :func:`bounding_box`, :func:`workspace` (volume and usable volume), :class:`Workspace`.
* ``slices``: :func:`horizontal_slice`, :func:`vertical_slice` (:class:`Slice`) and
  :func:`slice_boundary` (:class:`Boundary`).
* ``loci``: the singular loci on a slice, :func:`inverse_locus` (type 1, condition (16)) and
  :func:`direct_locus` (type 2) (:class:`Locus`); in joint space :func:`joint_space_map`
  (:class:`JointSpaceMap`) and :func:`joint_space_locus` (:class:`JointLocus`).
* ``envelope``: the certified envelope, :func:`envelope` (:class:`Envelope`): the region proven
  reachable, free of singularities and within a condition bound, as an O(1) table with
  ``contains``, ``clip`` and ``radius``, and its certificate (:class:`Certificate`).
* ``inscribed``: the firmware limits, :func:`inscribed_cylinder` (:class:`Cylinder`) and
  :func:`inscribed_box` (:class:`InscribedBox`), and their section machinery.
* ``postures``: the named postures (Figs. 3-5, conditions (17) and (20)) :func:`fully_extended`,
  :func:`fully_contracted`, :func:`forearms_in_platform_plane`, :func:`named_postures`
  (:class:`Posture`), and the complete searches :func:`condition18_postures`,
  :func:`condition19_postures`, :func:`condition20_postures`.
* ``claims``: :func:`paper_claims` (conditions (16)-(20), (26)-(28), one :class:`ClaimRow` each)
  and :func:`format_claims`.
* ``_common``: the private helpers the modules share (dimensions and leg frames, argument checks,
  reachability, the vectorised bisection and golden section).

A new analysis goes in the module of its concept, or in a new module of its own re-exported
here. (``clavel.analysis.workspace`` is the function; its module is
``sys.modules["clavel.analysis.workspace"]``.)

Facts the functions rely on (derived in ``docs/ANALYSIS.md``, checked in ``tests/analysis/``):

* Reachability of a position does not depend on the branch; it depends on p_z only through
  p_z^2, so the reachable set is symmetric about the base plane. "The workspace" here is one side
  of it (``side="below"`` by default: p_z <= 0, the platform under the base); ``"above"`` and
  ``"both"`` are available.
* Every point of the workspace boundary is a type-1 (inverse) singularity of every branch: the
  boundary of leg i's reachable set is where its two knees merge (theta2 = 0 or pi, condition
  17) or its forearm lies along y_i (condition 18). On a fixed branch det J_theta keeps its sign
  inside the workspace.
* A type-2 (direct) singularity with every leg regular is an interior point, and in joint space
  the type-2 locus is the boundary of the set of actuated angles for which the direct kinematics
  has a solution (there the two assembly modes merge).

>>> import clavel
>>> from clavel import analysis
>>> robot = clavel.default_robot()
>>> ext = analysis.fully_extended(robot)
>>> ext.reachable, ext.satisfied, ext.kind
(True, True, 'inverse')
>>> round(float(ext.p[2]), 6)
-1.089725
"""

from __future__ import annotations

from .claims import ClaimRow, format_claims, paper_claims
from .envelope import CONDITION_MAX, MEASURE_MIN, Certificate, Envelope, envelope
from .inscribed import Cylinder, InscribedBox, inscribed_box, inscribed_cylinder
from .loci import JointLocus, JointSpaceMap, Locus, direct_locus, inverse_locus, joint_space_locus, joint_space_map
from .postures import (Posture, condition18_postures, condition19_postures, condition20_postures,
                       forearms_in_platform_plane, fully_contracted, fully_extended, named_postures)
from .slices import Boundary, Slice, horizontal_slice, slice_boundary, vertical_slice
# Last: the name ``workspace`` is the function, not its module (which the imports above bind).
from .workspace import Workspace, bounding_box, workspace

__all__ = [
    "Workspace", "Slice", "Boundary", "Locus", "JointSpaceMap", "JointLocus", "Cylinder",
    "InscribedBox", "Posture", "ClaimRow",
    "bounding_box", "workspace", "horizontal_slice", "vertical_slice", "slice_boundary",
    "inverse_locus", "direct_locus", "joint_space_map", "joint_space_locus",
    "inscribed_cylinder", "inscribed_box",
    "fully_extended", "fully_contracted", "forearms_in_platform_plane", "named_postures",
    "condition18_postures", "condition19_postures", "condition20_postures",
    "paper_claims", "format_claims", "Envelope", "Certificate", "envelope", "CONDITION_MAX", "MEASURE_MIN",
]
