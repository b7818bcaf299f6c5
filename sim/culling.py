"""Contact culling: a conservative broad phase for a peg in a bore of box segments.

A round hole is built from many box segments (``sim.insertion.holes``); MuJoCo tests the
peg against every one of them at every physics step. :class:`ContactCuller` switches off,
before each step, the collision checks with the side, chamfer and top-ring segments that the
peg cannot reach (by setting their ``geom_conaffinity`` to 0), by one separating-plane test
per segment. Excluded pairs would produce no contact, so the contact set, its order and the
simulation are the same as with every check on (``tests/test_insertion_env.py`` checks it at
1 kHz and with sub-steps); with the peg in the bore only the few segments on the side it
leans to stay on, which halves ``mj_step``.

The numba kernel :func:`sim.insertion.kernels.pre_step` repeats the test operation by
operation (:meth:`ContactCuller.kernel_args` gives it the planes).
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["ContactCuller"]

_add_reduce = np.add.reduce  # ndarray.sum without the Python-level wrapper


class ContactCuller:
    """Switch off collision checks with hole segments the peg cannot touch.

    For every side and chamfer box of the fixture, the plane through its corner nearest the
    bore axis, normal to the horizontal direction from the axis to the box, separates the
    box from the bore. The peg (its axis end points, from the geom poses of the last
    kinematics pass, in the fixture's frame, plus its radius and a 10 µm slack) is tested
    against each plane; a box it cannot reach is excluded from the next physics step's
    collision detection. When the geom poses lag the state by a physics step (between the
    sub-steps of a control period, and while settling), the slack grows by a bound on how
    far the peg moved in that step (joint speeds times the chain's length, times the time
    step).

    Parameters
    ----------
    model : mujoco.MjModel
        Holds a capsule or box geom ``peg`` and a body ``fixture`` whose box geoms off the
        bore axis are the culled segments (the bottom plate, on the axis, is always on).
    data : mujoco.MjData
    peg : str, default="peg"
    fixture : str, default="hole"

    Attributes
    ----------
    n_culled : int
        Segments the last :meth:`update` switched off (diagnostics).
    ids : ndarray of int, shape (k,)
        The culled geoms.
    """

    #: slack of the test (m) when the geom poses are those of the current state
    tolerance = 1e-5

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, peg: str = "peg", fixture: str = "hole"
    ) -> None:
        self.model = model
        self.data = data
        self.n_culled = 0
        g_peg = model.geom(peg)
        if g_peg.type[0] == mujoco.mjtGeom.mjGEOM_CAPSULE:
            radius, half = float(g_peg.size[0]), float(g_peg.size[1])
        else:  # box peg: the cylinder around its axis through the cross-section's corners
            radius, half = float(np.hypot(g_peg.size[0], g_peg.size[1])), float(g_peg.size[2])
        self._peg_gid = g_peg.id
        self.peg_half = half
        body = model.body(fixture).id
        self.ids, self.normals, self.reach = self._planes(body, radius)
        self._key: bytes | None = np.ones(len(self.ids), dtype=bool).tobytes()  # mask now set
        self._none = np.zeros(len(self.ids), dtype=bool).tobytes()  # every segment off
        self._ends = np.zeros((2, 2))
        self._proj = np.zeros((2, len(self.ids)))
        self.reach_fresh = self.reach - self.tolerance
        self._v_peg_xpos = data.geom_xpos[self._peg_gid]
        self._v_peg_xmat = data.geom_xmat[self._peg_gid]
        self._v_hole_xpos = data.xpos[body]
        self._v_hole_xmat = data.xmat[body]
        # bound on the distance of any point of the peg from any joint (m): the chain's
        # body offsets plus the peg, for the pose lag bound
        chain, b = 0.0, int(model.geom_bodyid[self._peg_gid])
        while b > 0:
            chain += float(np.linalg.norm(model.body_pos[b]))
            b = int(model.body_parentid[b])
        chain += float(np.linalg.norm(model.jnt_pos, axis=1).sum())  # joints off their origin
        peg_reach = float(np.linalg.norm(model.geom_pos[self._peg_gid])) + half + radius
        self.lag = float(model.opt.timestep) * (max(1.0, chain) + peg_reach)
        self.min_reach = float(self.reach.min())

    def _planes(self, body: int, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the culled geoms, their plane normals (2, k) and reach thresholds (k,)."""
        m = self.model
        ids, normals, reach = [], [], []
        signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != body or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
                continue
            centre = m.geom_pos[g]
            if np.hypot(centre[0], centre[1]) < 1e-9:
                continue  # the bottom plate, centred on the axis: always on
            rot = np.empty(9)
            mujoco.mju_quat2Mat(rot, m.geom_quat[g])
            verts = centre + (signs * m.geom_size[g]) @ rot.reshape(3, 3).T  # body frame
            n = centre[:2] / np.hypot(centre[0], centre[1])  # horizontal, away from the axis
            ids.append(g)
            normals.append(n)
            # the box lies in {x : x . n >= min over its corners}; the peg reaches that
            # half-space only if an end of its axis does, within the peg's radius
            reach.append(float((verts[:, :2] @ n).min()) - radius)
        return np.array(ids, dtype=np.intp), np.array(normals).T.copy(), np.array(reach)

    def kernel_args(self) -> tuple:
        """Return the arguments of the culling part of :func:`sim.insertion.kernels.pre_step`."""
        return (
            self._v_peg_xpos,
            self._v_peg_xmat,
            self._v_hole_xpos,
            self._v_hole_xmat,
            self.peg_half,
            self.min_reach - self.tolerance,
            self.normals,
            self.reach_fresh,
            self.ids,
        )

    def enable_all(self) -> None:
        """Switch every segment's collision checks on (e.g. to see every contact at reset)."""
        self.model.geom_conaffinity[self.ids] = 1
        self._key = np.ones(len(self.ids), dtype=bool).tobytes()
        self.n_culled = 0

    def set_by_kernel(self, n_off: int) -> None:
        """Record that a kernel wrote the mask itself (``n_off`` segments off)."""
        self.n_culled = n_off
        self._key = None  # the model's mask changed behind update's back

    def update(self, fresh: bool, force: bool = False) -> None:
        """Set the mask for the next physics step.

        Parameters
        ----------
        fresh : bool
            Whether the geom poses in ``data`` are those of the current state (else they lag
            it by one physics step, and the slack grows by the motion bound).
        force : bool, default=False
            Write the mask even if it did not change.
        """
        px, py, pz = self._v_peg_xpos.tolist()
        _, _, ax, _, _, ay, _, _, az = self._v_peg_xmat.tolist()  # the peg's axis (geom z)
        hx, hy, hz = self._v_hole_xpos.tolist()
        r0, r1, _, r3, r4, _, r6, r7, _ = self._v_hole_xmat.tolist()
        h = self.peg_half
        wx, wy, wz = px - hx, py - hy, pz - hz
        cx, cy = r0 * wx + r3 * wy + r6 * wz, r1 * wx + r4 * wy + r7 * wz  # R^T w: fixture frame
        dx, dy = h * (r0 * ax + r3 * ay + r6 * az), h * (r1 * ax + r4 * ay + r7 * az)
        ex0, ey0, ex1, ey1 = cx + dx, cy + dy, cx - dx, cy - dy  # the axis' end points
        tol = self.tolerance
        if not fresh:
            tol += self.lag * float(_add_reduce(np.abs(self.data.qvel)))  # sum |qvel|
        # both ends closer to the axis than every plane: nothing to check (the peg in the bore)
        lim = self.min_reach - tol
        if lim > 0.0 and ex0 * ex0 + ey0 * ey0 < lim * lim and ex1 * ex1 + ey1 * ey1 < lim * lim:
            if force or self._key != self._none:
                self.model.geom_conaffinity[self.ids] = 0
                self._key = self._none
                self.n_culled = int(self.ids.size)
            return
        e = self._ends
        e[0, 0], e[0, 1], e[1, 0], e[1, 1] = ex0, ey0, ex1, ey1
        proj = self._proj
        np.matmul(e, self.normals, out=proj)  # both ends on every plane normal
        reach = self.reach_fresh if tol == self.tolerance else self.reach - tol
        mask = np.maximum(proj[0], proj[1]) >= reach
        key = mask.tobytes()
        if force or key != self._key:
            self.model.geom_conaffinity[self.ids] = mask
            self._key = key
            self.n_culled = int(mask.size - np.count_nonzero(mask))
