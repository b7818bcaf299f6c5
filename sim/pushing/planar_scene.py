"""The pymunk scene of the planar pushing env: box, table friction, gripper, wrist spring.

A 5 kg box (8 x 8 cm footprint) on a table seen from above, with Coulomb support friction
(``support="points"``: four friction points at ``(±d, ±d)``, ``d = 0.2706 side``, so that the
largest friction force is ``mu m g`` and the largest friction torque ``mu m g 0.383 side``,
the values of a uniformly loaded square; ``"center"``: one pivot and a gear joint), and the
closed gripper, either a dynamic body on a stiff spring-damper to the arm's flange (the wrist
force/torque sensor reads the spring) or a kinematic body moved along the forward kinematics
(the wrench then comes from the contact impulses). :meth:`PlanarScene.advance` integrates
one control tick in physics sub-steps.

Unlike the single pivot + gear joint of ``support="center"`` (the planar-friction recipe
kept for comparison), the friction points couple sliding and turning like a real
footprint (a box pushed off-centre turns), which the curved push needs. The iterative solver
clamps each point's impulse direction approximately: pure sliding comes out with an
effective friction about 4 % below ``mu`` (measured, 14.07 N instead of 14.72 N for the
defaults). pymunk multiplies the two shapes' friction coefficients; the gripper-box
coefficient is ``mu_contact`` (the gripper shape gets friction 1). ``collision_slop`` is
1e-4 m.

pymunk exposes the total contact impulse of an arbiter but not its split over the contact
points, so the moment is computed as if the total force acted at the centroid of the contact
points: exact for a single contact point and for a symmetric face contact.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pymunk
from numpy.typing import NDArray

from sim.faults import SafetyStop
from sim.pushing import pymunk_adapter as _pa

__all__ = ["GRAVITY", "PlanarScene"]

GRAVITY = 9.81
_CP = _pa.functions()  # pymunk's C functions (None without them: the public API only)


class PlanarScene:
    """The bodies of one planar pushing episode in a :class:`pymunk.Space`.

    Parameters
    ----------
    env : PlanarPushingEnv
        Supplies the scene parameters (box mass and side, friction coefficients, support
        model, gripper size, wrist stiffness, gripper mass and inertia, solver iterations).
    box_pose : ndarray of shape (3,)
        Box ``(x, y, yaw)`` (m, rad).
    gripper_pose : tuple of 3 floats
        Gripper pushing-face centre and heading ``(x, y, phi)`` (m, rad).
    """

    def __init__(self, env: Any, box_pose: NDArray[np.float64], gripper_pose: tuple) -> None:
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.collision_slop = 1e-4
        space.iterations = env.iterations
        space.sleep_time_threshold = float("inf")
        m, a = env.box_mass, env.box_side
        box = pymunk.Body(m, pymunk.moment_for_box(m, (a, a)))
        box.position = (float(box_pose[0]), float(box_pose[1]))
        box.angle = float(box_pose[2])
        box_shape = pymunk.Poly.create_box(box, (a, a))
        box_shape.friction = env.mu_contact
        space.add(box, box_shape)
        _add_support(space, box, env.mu_table * m * GRAVITY, a, env.support)
        w, dpt = env.gripper_width, env.gripper_depth
        if env.wrist_stiffness is None:
            grip = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        else:
            grip = pymunk.Body(env.gripper_mass, env.gripper_inertia)
        # face centre at the body origin, the gripper extends behind it (-x)
        verts = [(0.0, -w / 2), (0.0, w / 2), (-dpt, w / 2), (-dpt, -w / 2)]
        grip_shape = pymunk.Poly(grip, verts)
        grip_shape.friction = 1.0
        x, y, phi = gripper_pose
        grip.position = (x, y)
        grip.angle = phi
        space.add(grip, grip_shape)
        box_shape.collision_type = 1
        grip_shape.collision_type = 2
        self.n_contacts = 0

        def begin(arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
            self.n_contacts += 1

        def separate(arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
            self.n_contacts -= 1

        space.on_collision(1, 2, begin=begin, separate=separate)
        self.space, self.box, self.grip = space, box, grip
        self.box_shape, self.grip_shape = box_shape, grip_shape
        self.compliant = env.wrist_stiffness is not None
        if self.compliant:
            self.stiffness = kl, kr = env.wrist_stiffness
            # damping ratio 0.7 of the gripper on its wrist spring
            self.damping = (
                1.4 * math.sqrt(kl * env.gripper_mass),
                1.4 * math.sqrt(kr * env.gripper_inertia),
            )
        # pymunk's C functions directly where they apply (sim.pushing.pymunk_adapter)
        self.direct = _pa.supports(space, box, grip)

    # ---------------------------------------------------------------- queries
    def penetration(self) -> float:
        """Deepest gripper-box overlap now (m), 0 if they do not overlap (a geometric query)."""
        pen = 0.0
        for info in self.space.shape_query(self.grip_shape):
            if info.shape is self.box_shape:
                pen = max([pen, *(-p.distance for p in info.contact_point_set.points)])
        return pen

    def contact_impulse(self, x: float, y: float) -> tuple[float, float, float, float] | None:
        """Impulse on the gripper in the last step and the deepest penetration.

        Returns ``(jx, jy, moment about (x, y), penetration)`` (N·s, N·s, N·m·s, m) summed
        over the gripper's arbiters, or None without contact points.
        """
        out: list[tuple[float, float, float, float]] = []

        def visit(arb: pymunk.Arbiter) -> None:
            pts = arb.contact_point_set.points
            if not pts:
                return
            j = arb.total_impulse  # impulse on the gripper (the visited body)
            cx = sum(p.point_a.x + p.point_b.x for p in pts) / (2 * len(pts))
            cy = sum(p.point_a.y + p.point_b.y for p in pts) / (2 * len(pts))
            m = (cx - x) * j.y - (cy - y) * j.x
            pen = max(-p.distance for p in pts)
            out.append((j.x, j.y, m, pen))

        self.grip.each_arbiter(visit)
        if not out:
            return None
        return (
            sum(o[0] for o in out),
            sum(o[1] for o in out),
            sum(o[2] for o in out),
            max(o[3] for o in out),
        )

    def box_state(self) -> tuple[float, float, float, float, float]:
        """Box ``(x, y, yaw, vx, vy)`` (m, rad, m/s)."""
        box = self.box
        if self.direct:
            cp, bb = _CP, _pa.body_handle(box)
            v = cp.cpBodyGetPosition(bb)
            bpx, bpy = v.x, v.y
            v = cp.cpBodyGetVelocity(bb)
            return bpx, bpy, cp.cpBodyGetAngle(bb), v.x, v.y
        bpx, bpy = box.position
        bvx, bvy = box.velocity
        return bpx, bpy, box.angle, bvx, bvy

    def grip_pose(self) -> tuple[float, float, float]:
        """Gripper ``(x, y, phi)`` (m, rad)."""
        grip = self.grip
        if self.direct:
            cp, gb = _CP, _pa.body_handle(grip)
            v = cp.cpBodyGetPosition(gb)
            return v.x, v.y, cp.cpBodyGetAngle(gb)
        gx, gy = grip.position
        return gx, gy, grip.angle

    def remove_box(self) -> None:
        """Take the box out of the space (the free-motion run)."""
        if self.box in self.space.bodies:
            self.space.remove(self.box, *self.box.shapes, *self.box.constraints)

    # ---------------------------------------------------------------- stepping
    def advance(
        self,
        fk: tuple[Callable[..., tuple[float, ...]], Callable[..., tuple[float, ...]]],
        q: tuple[float, float, float],
        qd: tuple[float, float, float],
        dt: float,
        n_sub: int,
        start: tuple[float, float, float],
        probe: bool,
        max_force: float,
        t_now: float,
    ) -> tuple[float, float, float, float, tuple[float, ...] | None]:
        """Move the flange along the joints' straight-line motion for one tick, in sub-steps.

        Parameters
        ----------
        fk : (callable, callable)
            Scalar forward kinematics ``(q0, q1, q2) -> (x, y, phi)`` and the same with the
            Jacobian terms (:meth:`~sim.pushing.planar_arm.PlanarArm.fk_jac`).
        q, qd : tuple of 3 floats
            Joints at the start of the tick (rad) and their constant speed (rad/s).
        dt : float
            Control period (s).
        n_sub : int
            Physics sub-steps.
        start : tuple of 3 floats
            Flange pose at the start of the tick (m, rad).
        probe : bool
            Measure the gripper-box penetration at the last sub-step (compliant wrist).
        max_force : float
            Force limit (N) on the instantaneous wrench at the intermediate sub-steps.
        t_now : float
            Time at the start of the tick (s), for the stop's message.

        Returns
        -------
        impulse_x, impulse_y, moment, penetration, kin
            The wrench impulse on the gripper over the tick (N·s, N·m·s), the deepest
            penetration (m) and ``fk_jac`` at the end of the tick if it was computed there
            (else None).

        Raises
        ------
        SafetyStop
            The instantaneous force exceeded ``max_force`` at an intermediate sub-step.
        """
        tick = self._compliant_tick if self.compliant else self._rigid_tick
        return tick(fk, q, qd, dt, n_sub, start, probe, max_force, t_now)

    def _compliant_tick(self, fk, q, qd, dt, n_sub, start, probe, max_force, t_now):
        """:meth:`advance` with the gripper on the wrist spring (its wrench: the spring's)."""
        grip = self.grip
        space = self.space
        h = dt / n_sub
        impulse_x = impulse_y = moment = 0.0
        penetration = 0.0
        # pymunk's C functions directly (the same calls as its Python wrappers, whose
        # Space.step extras - deferred adds/removes, post-step callbacks, the first step's body
        # checks - have nothing to do here; otherwise the wrappers are used)
        direct = self.direct and _pa.idle(space)
        kl, kr = self.stiffness
        cl, cr = self.damping
        if direct:
            cp, gb, sc = _CP, _pa.body_handle(grip), _pa.space_handle(space)
            get_pos, get_vel = cp.cpBodyGetPosition, cp.cpBodyGetVelocity
            get_angle, get_avel = cp.cpBodyGetAngle, cp.cpBodyGetAngularVelocity
        max_f2 = max_force * max_force
        fk_fast, fk_jac = fk
        q0, q1, q2 = q
        qd0, qd1, qd2 = qd
        x0, y0, phi0 = start
        for k in range(1, n_sub + 1):
            f = dt * k / n_sub
            if k == n_sub:  # the last sub-step's kinematics: also the Jacobian terms
                kin = fk_jac(q0 + qd0 * f, q1 + qd1 * f, q2 + qd2 * f)
                x1, y1, phi1 = kin[:3]
            else:
                x1, y1, phi1 = fk_fast(q0 + qd0 * f, q1 + qd1 * f, q2 + qd2 * f)
            vx, vy, w = (x1 - x0) / h, (y1 - y0) / h, (phi1 - phi0) / h
            if direct:
                gp = get_pos(gb)
                gv = get_vel(gb)
                gpx, gpy = gp.x, gp.y
                fx = kl * (x1 - gpx) + cl * (vx - gv.x)
                fy = kl * (y1 - gpy) + cl * (vy - gv.y)
                tz = kr * (phi1 - get_angle(gb)) + cr * (w - get_avel(gb))
                cp.cpBodyApplyForceAtWorldPoint(gb, (fx, fy), (gpx, gpy))
                cp.cpBodySetTorque(gb, cp.cpBodyGetTorque(gb) + tz)
                cp.cpSpaceStep(sc, h)
            else:
                gp = grip.position
                gv = grip.velocity
                gpx, gpy = gp
                fx = kl * (x1 - gpx) + cl * (vx - gv.x)
                fy = kl * (y1 - gpy) + cl * (vy - gv.y)
                tz = kr * (phi1 - grip.angle) + cr * (w - grip.angular_velocity)
                grip.apply_force_at_world_point((fx, fy), (gpx, gpy))
                grip.torque += tz
                space.step(h)
            # the environment's wrench on the end effector balances the wrist spring
            impulse_x -= fx * h
            impulse_y -= fy * h
            moment -= tz * h
            if probe and k == n_sub and self.n_contacts:
                gx, gy = (get_pos(gb).x, get_pos(gb).y) if direct else grip.position
                acc = self.contact_impulse(gx, gy)
                if acc is not None:
                    penetration = max(penetration, acc[3])
            if k < n_sub and fx * fx + fy * fy > max_f2:
                _force_stop(fx, fy, max_force, k, n_sub, t_now + f)
            x0, y0, phi0 = x1, y1, phi1
        return impulse_x, impulse_y, moment, penetration, kin if f == dt else None

    def _rigid_tick(self, fk, q, qd, dt, n_sub, start, probe, max_force, t_now):
        """:meth:`advance` with a kinematic gripper (its wrench: the contact impulses)."""
        grip = self.grip
        space = self.space
        h = dt / n_sub
        impulse_x = impulse_y = moment = 0.0
        penetration = 0.0
        max_f2 = max_force * max_force
        for k, f, x1, y1, phi1, vx, vy, w in _flange_motion(fk[0], q, qd, dt, n_sub, start):
            grip.velocity = (vx, vy)
            grip.angular_velocity = w
            space.step(h)
            grip.position = (x1, y1)
            grip.angle = phi1
            if self.n_contacts:
                acc = self.contact_impulse(x1, y1)
                if acc is not None:
                    impulse_x += acc[0]
                    impulse_y += acc[1]
                    moment += acc[2]
                    penetration = max(penetration, acc[3])
                    fx, fy = acc[0] / h, acc[1] / h
                    if k < n_sub and fx * fx + fy * fy > max_f2:
                        _force_stop(fx, fy, max_force, k, n_sub, t_now + f)
        return impulse_x, impulse_y, moment, penetration, None


def _flange_motion(fk, q, qd, dt: float, n_sub: int, start):
    """Yield ``(k, f, x, y, phi, vx, vy, wz)`` of the flange at each sub-step ``k`` of a tick.

    The joints move at the constant speeds ``qd`` from ``q``; ``f`` is the time into the tick
    (s), the pose follows by ``fk`` and the velocity by the difference to the previous pose
    (from ``start``) over the sub-step.
    """
    q0, q1, q2 = q
    qd0, qd1, qd2 = qd
    h = dt / n_sub
    x0, y0, phi0 = start
    for k in range(1, n_sub + 1):
        f = dt * k / n_sub
        x1, y1, phi1 = fk(q0 + qd0 * f, q1 + qd1 * f, q2 + qd2 * f)
        yield k, f, x1, y1, phi1, (x1 - x0) / h, (y1 - y0) / h, (phi1 - phi0) / h
        x0, y0, phi0 = x1, y1, phi1


def _force_stop(fx: float, fy: float, max_force: float, k: int, n_sub: int, t: float) -> None:
    """Raise the protective stop of an instantaneous force over ``max_force`` (N)."""
    raise SafetyStop(
        f"instantaneous force {math.hypot(fx, fy):.1f} N exceeds {max_force:g} N "
        f"(sub-step {k} of {n_sub})",
        t,
    )


def _add_support(space: pymunk.Space, box: pymunk.Body, fmax: float, a: float, support: str):
    """Add the box's table friction (``fmax`` N in total) to ``space``."""
    if support == "points":
        d = 0.2706 * a
        for dx, dy in ((-d, -d), (-d, d), (d, -d), (d, d)):
            j = pymunk.PivotJoint(space.static_body, box, (0.0, 0.0), (dx, dy))
            j.max_bias = 0.0
            j.max_force = fmax / 4.0
            space.add(j)
    else:
        j = pymunk.PivotJoint(space.static_body, box, (0.0, 0.0), (0.0, 0.0))
        j.max_bias = 0.0
        j.max_force = fmax
        g = pymunk.GearJoint(space.static_body, box, 0.0, 1.0)
        g.max_bias = 0.0
        g.max_force = fmax * 0.383 * a
        space.add(j, g)
