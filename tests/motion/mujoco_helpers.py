"""MuJoCo's rigid-body dynamics of clavel's MJCF export, with the loops closed exactly: the
constrained inverse dynamics of the closed chain from MuJoCo's mass matrix, bias forces and
constraint Jacobians alone (mj_forward), independent of clavel's formulas.

MuJoCo's own mj_inverse treats the loop closures as soft constraints, whose forces depend on the
constraint impedance; here the equations of the rigid closed chain are solved instead:
M qacc + c = S^T tau + J^T lambda with J qvel = 0 and J qacc = -J_dot qvel (J_dot qvel by a
central difference of J along qvel, error ~1e-10 relative), the shoulders' qvel and qacc given.
"""

from __future__ import annotations

import numpy as np

import mujoco


class ClosedChain:
    def __init__(self, xml: str) -> None:
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        self.d = mujoco.MjData(self.m)
        mujoco.mj_resetDataKeyframe(self.m, self.d, 0)
        self.sh_q = np.array([self.m.joint(f"shoulder_{i + 1}").qposadr[0] for i in range(3)])
        self.sh_v = np.array([self.m.joint(f"shoulder_{i + 1}").dofadr[0] for i in range(3)])
        self.other = np.setdiff1d(np.arange(self.m.nv), self.sh_v)
        self.plat_q = self.m.joint("platform").qposadr[0]
        self.plat_v = self.m.joint("platform").dofadr[0]

    def _jac(self, qpos: np.ndarray) -> np.ndarray:
        self.d.qpos[:] = qpos
        mujoco.mj_forward(self.m, self.d)
        rows = self.d.efc_type[:self.d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        self._rows = rows
        return self.d.efc_J[:self.d.nefc * self.m.nv].reshape(self.d.nefc, self.m.nv)[rows].copy()

    def pose(self, theta: np.ndarray) -> np.ndarray:
        """qpos with the shoulders at theta and the loops closed (Gauss-Newton on the other joints)."""
        q = self.d.qpos.copy()
        q[self.sh_q] = theta
        for _ in range(50):
            J = self._jac(q)
            r = self.d.efc_pos[:self.d.nefc][self._rows].copy()
            if np.abs(r).max() < 1e-14:
                break
            step = np.zeros(self.m.nv)
            step[self.other] = -np.linalg.lstsq(J[:, self.other], r, rcond=None)[0]
            mujoco.mj_integratePos(self.m, q, step, 1.0)
        self.d.qpos[:] = q
        return q

    def torques(self, theta, theta_dot, theta_ddot) -> tuple[np.ndarray, np.ndarray]:
        """(tau (3,), the platform's acceleration (3,)) at one joint-space sample."""
        q = self.pose(np.asarray(theta, float))
        J = self._jac(q)
        Jo = J[:, self.other]
        qvel = np.zeros(self.m.nv)
        qvel[self.sh_v] = theta_dot
        qvel[self.other] = np.linalg.solve(Jo, -J[:, self.sh_v] @ theta_dot)
        h = 1e-6
        qp, qm = q.copy(), q.copy()
        mujoco.mj_integratePos(self.m, qp, qvel, h)
        mujoco.mj_integratePos(self.m, qm, qvel, -h)
        jdot_v = (self._jac(qp) - self._jac(qm)) @ qvel / (2 * h)
        qacc = np.zeros(self.m.nv)
        qacc[self.sh_v] = theta_ddot
        qacc[self.other] = np.linalg.solve(Jo, -jdot_v - J[:, self.sh_v] @ theta_ddot)
        self.d.qpos[:] = q
        self.d.qvel[:] = qvel
        mujoco.mj_forward(self.m, self.d)
        M = np.zeros((self.m.nv, self.m.nv))
        mujoco.mj_fullM(self.m, self.d, M)
        rhs = M @ qacc + self.d.qfrc_bias
        S = np.zeros((self.m.nv, 3))
        S[self.sh_v, np.arange(3)] = 1.0
        sol = np.linalg.lstsq(np.hstack([S, J.T]), rhs, rcond=None)[0]
        return sol[:3], qacc[self.plat_v:self.plat_v + 3].copy()
