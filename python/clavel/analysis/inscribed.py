"""Firmware limits: the largest upright cylinder (:func:`inscribed_cylinder`, a :class:`Cylinder`)
and the largest axis-aligned box (:func:`inscribed_box`, an :class:`InscribedBox`) about the z
axis inside the certified envelope (:mod:`clavel.analysis.envelope`): every point of them is
proven reachable on the branch, within the joint limits, with singularity measure >=
``measure_min`` and, with ``condition_max``, condition number <= ``condition_max``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..robot import BranchLike, Delta, branch_index
from .envelope import MEASURE_MIN, Envelope, envelope

__all__ = ["Cylinder", "InscribedBox", "inscribed_cylinder", "inscribed_box"]


@dataclass(frozen=True)
class Cylinder:
    """The largest upright cylinder about the z axis inside the workspace (:func:`inscribed_cylinder`).

    ``radius``, ``z_min``, ``z_max`` (m), ``volume`` (m^3). ``accuracy`` (m): the envelope's
    resolution, its slab height (the ends lie on slab boundaries). ``binding``: (z, NaN), the
    height of the slab that limits the radius. ``verified``: certified, every point proven
    (the envelope's ``checked_points`` proven cells). ``condition_max``, ``branch``, ``side`` as
    given; ``envelope`` the certified envelope it lies in.
    """

    radius: float
    z_min: float
    z_max: float
    volume: float
    accuracy: float
    binding: tuple[float, float]
    verified: bool
    checked_points: int
    condition_max: Optional[float]
    branch: int
    side: str
    envelope: Optional[Envelope] = None


@dataclass(frozen=True)
class InscribedBox:
    """The largest axis-aligned box centred on the z axis inside the workspace (:func:`inscribed_box`).

    ``half_widths`` (2,): (hx, hy), m; ``z_min``, ``z_max`` (m); ``volume`` = 4 hx hy (z_max -
    z_min) (m^3). ``accuracy``, ``verified``, ``checked_points`` as for :class:`Cylinder`;
    ``square``: hx = hy was imposed.
    """

    half_widths: np.ndarray
    z_min: float
    z_max: float
    volume: float
    accuracy: float
    verified: bool
    checked_points: int
    square: bool
    condition_max: Optional[float]
    branch: int
    side: str
    envelope: Optional[Envelope] = None


def _envelope(robot: Delta, branch: BranchLike, condition_max: Optional[float], side: str, measure_min: float,
              slabs: int, sectors: int) -> Envelope:
    return envelope(robot, condition_max=condition_max, measure_min=measure_min, branch=branch, side=side,
                    slabs=slabs, sectors=sectors)


def inscribed_cylinder(robot: Delta, branch: BranchLike = "out", condition_max: Optional[float] = None,
                       side: str = "below", measure_min: float = MEASURE_MIN, slabs: int = 32,
                       sectors: int = 32, env: Optional[Envelope] = None) -> Cylinder:
    """The largest upright cylinder about the z axis inside the certified envelope of ``robot``
    (:func:`clavel.analysis.envelope`, with ``condition_max`` (None: the singularity measure
    alone), ``measure_min``, ``slabs`` and ``sectors``; or the envelope ``env`` given): a run of
    whole slabs, the radius the smallest disc radius over them (:meth:`Envelope.cylinder`).
    Every point of it is proven; it is smaller than the largest reachable cylinder by up to a slab
    at each end and by what the measure and the bound exclude."""
    e = env if env is not None else _envelope(robot, branch, condition_max, side, measure_min, slabs, sectors)
    c = e.cylinder()
    r = e.slab_radii
    k = int(np.argmin(np.where(r > 0, r, np.inf))) if np.any(r > 0) else 0
    return Cylinder(radius=c.radius, z_min=c.z_min, z_max=c.z_max, volume=c.volume, accuracy=e.dz,
                    binding=(e.z0 + (k + 0.5) * e.dz, math.nan), verified=c.radius > 0,
                    checked_points=len(e.certificate), condition_max=condition_max, branch=branch_index(branch),
                    side=side, envelope=e)


def inscribed_box(robot: Delta, branch: BranchLike = "out", condition_max: Optional[float] = None,
                  side: str = "below", square: bool = False, measure_min: float = MEASURE_MIN, slabs: int = 32,
                  sectors: int = 32, env: Optional[Envelope] = None) -> InscribedBox:
    """The largest axis-aligned box [-hx, hx] x [-hy, hy] x [z_min, z_max] centred on the z axis
    inside the certified envelope (as for :func:`inscribed_cylinder`; :meth:`Envelope.box`, the
    aspect hy / hx searched over [1/4, 4], or 1 with ``square``)."""
    e = env if env is not None else _envelope(robot, branch, condition_max, side, measure_min, slabs, sectors)
    b = e.box(square=square)
    return InscribedBox(half_widths=b.half_widths, z_min=b.z_min, z_max=b.z_max, volume=float(b.volume),
                        accuracy=e.dz, verified=b.volume > 0, checked_points=len(e.certificate), square=square,
                        condition_max=condition_max, branch=branch_index(branch), side=side, envelope=e)
