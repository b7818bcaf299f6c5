"""Execution schemes: how a skill's force error becomes a robot command, one class per scheme.

:func:`sim.insertion.execution.execute` owns the control loop (reading the observation, the
expected wrench at the current progress, phase stopping, termination, recording); a scheme
owns everything between the force error and the command sent to the robot. A scheme is any
object with the members of :class:`ExecutionScheme`; two are built in:

:class:`CartesianAdmittance` (``"cartesian_admittance"``; Kramberger et al. 2016, §III-C)
    The Cartesian DMP gives the desired pose. The wrench error between the skill's expected
    wrench and the measured one, both in the tool frame, is rotated by the current tool
    orientation (eqs. 14-15) and fed to an :class:`asm.admittance.AdmittanceAdapter`, whose
    position and orientation offsets are added to the DMP's pose, together with the learned
    feed-forward offsets of an :class:`asm.ilc.IterativeOffsetLearner` when one is given. The
    sum is sent to the robot's Cartesian controller (``env.step(pose)``).

:class:`JointCoupling` (``"joint_coupling"``; Girgin and Ugur, eqs. 5-6)
    A joint-space DMP is fitted to the joint trajectory that realises the skill's Cartesian
    trajectory (inverse kinematics through the environment), and the coupling term
    ``zeta = K1 J^T K2 (F - F_des)`` (:class:`asm.coupling.ForceCoupling`) is added to its
    transformation system; the joint targets go to ``env.step_joints(q)``. Frames: ``J`` is
    the environment's world-frame Jacobian of the tool centre point (rows ``v, omega``), ``F``
    the measured wrench in the world frame at the tool centre point (``obs.wrench_world``) and
    ``F_des`` the sensory model's tool-frame prediction rotated into the world frame by the
    current tool orientation, so all three live in one frame. ``F`` is the wrench of the
    environment on the tool, so positive gains yield to unexpected contact forces.

A third scheme needs no change to the loop: implement the six members of
:class:`ExecutionScheme` (see ``tests/test_insertion_schemes.py`` for an open-loop one) and
pass the object as ``execute(env, skill, scheme=obj)``.
"""

from __future__ import annotations

import copy
import math
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from asm.admittance import AdmittanceAdapter, quat_to_matrix
from asm.control import AdmittanceLoop
from asm.coupling import ForceCoupling
from asm.ilc import IterativeOffsetLearner

__all__ = [
    "DEFAULT_JOINT_K1",
    "SCHEMES",
    "CartesianAdmittance",
    "Command",
    "ExecutionScheme",
    "JointCoupling",
    "dmp_start_pose",
    "joint_trajectory",
    "make_scheme",
    "observation_field",
]

SCHEMES = ("cartesian_admittance", "joint_coupling")
"""Names of the built-in schemes (:func:`make_scheme`)."""

DEFAULT_JOINT_K1 = 0.05
"""Default joint-space gain ``K1`` of the coupling term for stiff peg-in-hole contact.

Girgin and Ugur used ``K1 = 10 I`` for pushing a box with a compliant Baxter; against a bore
whose contact stiffness is ~1e5 N/m a unit force error must move the joints by far less, so
the default here is small (rad per N·m of ``J^T (F - F_des)``, through the DMP's spring).
"""

_ZERO6 = np.zeros(6)
_ZERO6.setflags(write=False)


class Command(NamedTuple):
    """What a scheme decided in one control period.

    Attributes
    ----------
    target : array-like
        What :meth:`ExecutionScheme.send` gives the robot (a pose (7,) or joints (n,)).
    pose : array-like of shape (7,)
        The pose recorded as :attr:`ExecutionResult.pose_command` for this period.
    dmp_pose : array-like of shape (7,)
        The movement's own (unadapted) pose; recorded in the last row of an execution.
    offsets : ndarray of shape (6,)
        Total pose offsets applied ``[dp (m), drot (rad)]`` (zeros if none).
    adapter_offsets : ndarray of shape (6,)
        The part of ``offsets`` produced by an on-line adaptation law (what an iterative
        learner learns); zeros if none.
    """

    target: Any
    pose: Any
    dmp_pose: Any
    offsets: NDArray[np.float64] = _ZERO6
    adapter_offsets: NDArray[np.float64] = _ZERO6


_new_tuple = tuple.__new__  # builds a Command from its five fields (all given)


@runtime_checkable
class ExecutionScheme(Protocol):
    """The protocol of an execution scheme (what :func:`execute` calls, in this order).

    Attributes
    ----------
    name : str
        Label stored in :attr:`ExecutionResult.scheme`.

    Examples
    --------
    >>> from sim.insertion.schemes import ExecutionScheme, make_scheme
    >>> isinstance(make_scheme("joint_coupling"), ExecutionScheme)
    True
    """

    name: str

    def start(self, env: Any, skill: Any, obs: Any, dt: float) -> None:
        """Prepare one execution (fresh state); the tool is at the DMP's start pose.

        Parameters
        ----------
        env : InsertionEnv-like
            The environment (already reset, the approach done).
        skill : asm.Skill-like
            ``skill.dmp`` is the Cartesian DMP of the movement.
        obs : observation
            The current observation (``tcp_pose``, ``q``, ``wrench``, ...).
        dt : float
            Control period (s).
        """

    def progress(self) -> float:
        """Return the movement's progress ``s`` in [0, 1] (``s = -ln(x) / alpha_x``)."""

    def command(
        self,
        obs: Any,
        s: float,
        expected: NDArray[np.float64],
        error: NDArray[np.float64],
        dt_dmp: float,
    ) -> Command:
        """Advance the movement by ``dt_dmp`` of its own time and decide the next command.

        Parameters
        ----------
        obs : observation
            The current observation.
        s : float
            Progress at this observation.
        expected : ndarray of shape (6,)
            Expected wrench at ``s`` (tool frame, N, N·m).
        error : ndarray of shape (6,)
            ``expected - measured`` (tool frame, N, N·m).
        dt_dmp : float
            DMP time to integrate (s): the control period divided by the phase-stopping
            slow-down factor.

        Returns
        -------
        Command
        """

    def send(self, env: Any, target: Any) -> Any:
        """Send ``Command.target`` to the robot for one control period; return the observation."""

    def finish(self) -> dict[str, Any]:
        """End the execution; return extra result fields (e.g. ``{"n_saturated": 3}``)."""


def _offsets(v: Any) -> NDArray[np.float64]:
    """Return learned offsets as a C-contiguous float64 array of shape (6,)."""
    a = np.ascontiguousarray(v, dtype=np.float64)
    if a.shape != (6,):
        raise ValueError(f"feedforward: expected offsets of shape (6,), got {a.shape}")
    return a


def observation_field(obs: Any, name: str) -> Any:
    """Return the field ``name`` of an observation, a dict or an object with attributes.

    Parameters
    ----------
    obs : dict or observation
        What the environment's ``reset``/``step`` returned.
    name : str
        The field, e.g. ``"tcp_pose"``, ``"wrench"``, ``"t"``.

    Returns
    -------
    object
        ``obs[name]`` for a dict, else ``getattr(obs, name)``.

    Examples
    --------
    >>> from sim.insertion.schemes import observation_field
    >>> observation_field({"t": 0.5}, "t")
    0.5
    """
    return obs[name] if isinstance(obs, dict) else getattr(obs, name)


def _cached_copy(dmp):
    """Return a private copy of a DMP for one execution.

    The copy caches its own step plans (per ``(dt, tau)``, see :class:`asm.dmp.DMP`), so the
    few intervals the execution's quantised slow-down produces while phase stopping are
    integrated with plans built once; copying carries the plans the original had already
    built.
    """
    return copy.deepcopy(dmp)


def _private_dmp(dmp):
    """Return a reset private copy of a DMP (with its plan cache, :func:`_cached_copy`)."""
    d = _cached_copy(dmp)
    d.reset()
    return d


def dmp_start_pose(dmp: Any) -> NDArray[np.float64]:
    """Return a copy of a Cartesian DMP's start pose ``[x, y, z, qw, qx, qy, qz]`` (7,).

    Read from ``start_`` (:class:`asm.dmp.CartesianDMP`) or, for other movements, ``y0_``,
    ``start`` or ``y0``; ValueError when none holds 7 numbers.

    Examples
    --------
    >>> from asm.dmp import CartesianDMP
    >>> from asm.synthetic import make_insertion_trajectories
    >>> from sim.insertion.schemes import dmp_start_pose
    >>> (t, pose), = make_insertion_trajectories([0.1], n_samples=50)
    >>> dmp_start_pose(CartesianDMP(n_basis=10).fit(t, pose)).shape
    (7,)
    """
    for name in ("start_", "y0_", "start", "y0"):
        v = getattr(dmp, name, None)
        if v is not None and np.size(v) == 7:
            return np.asarray(v, dtype=np.float64).copy()
    raise ValueError("skill.dmp: cannot find the start pose (expected attribute start_ or y0_)")


def _nominal_rollout(dmp, dt: float) -> tuple[NDArray, NDArray]:
    """Step a copy of the Cartesian DMP at ``dt`` without coupling: times (s) and poses (T, 7).

    The first sample (t = 0) is the DMP's start pose.
    """
    d = copy.deepcopy(dmp)
    d.reset()
    start = dmp_start_pose(d)
    n = math.ceil(float(d.tau_) / dt)
    ts = [0.0]
    poses = [start]
    for i in range(1, n + 1):
        y, _, _ = d.step(dt)
        ts.append(i * dt)
        poses.append(np.asarray(y, dtype=np.float64).copy())
    return np.asarray(ts), np.asarray(poses)


def joint_trajectory(env, poses: NDArray[np.float64], q0: NDArray | None = None) -> NDArray:
    """Joint angles realising a sequence of tool poses, by the environment's inverse kinematics.

    Parameters
    ----------
    env : InsertionEnv
        Must provide ``inverse_kinematics(pose7, q_init) -> q`` (damped least squares on the
        robot's kinematics, no physics step).
    poses : ndarray of shape (T, 7)
        Tool poses ``[x, y, z, qw, qx, qy, qz]``.
    q0 : ndarray, optional
        Initial guess for the first pose (default: the environment's current joints).

    Returns
    -------
    ndarray of shape (T, n_joints)
    """
    ik = getattr(env, "inverse_kinematics", None)
    if ik is None:
        raise ValueError(
            "env: the joint_coupling scheme needs env.inverse_kinematics(pose, q_init) -> q"
        )
    q = np.asarray(q0 if q0 is not None else env.q, dtype=np.float64)
    out = []
    for p in poses:
        q = np.asarray(ik(p, q), dtype=np.float64)
        out.append(q)
    return np.asarray(out)


def _callable(name: str, value: Any, what: str) -> Any:
    """Return ``value`` (None or callable), else raise a TypeError naming ``name``."""
    if value is not None and not callable(value):
        raise TypeError(f"{name}: expected {what} (a callable) or None, got {value!r}")
    return value


def _member(name: str, value: Any, what: str, methods: tuple[str, ...]) -> Any:
    """Return ``value`` (None or an object with ``methods``), else raise naming ``name``."""
    if value is not None and not all(callable(getattr(value, m, None)) for m in methods):
        raise TypeError(
            f"{name}: expected {what} (with {', '.join(methods)}) or None, got {value!r}"
        )
    return value


class CartesianAdmittance:
    """Cartesian admittance adaptation with learned feed-forward (Kramberger et al. 2016).

    Parameters
    ----------
    adapter : AdmittanceAdapter, optional
        The admittance law (default ``AdmittanceAdapter()``); it is reset at every
        :meth:`start` and its ``n_saturated_`` is reported by :meth:`finish`.
    feedforward : IterativeOffsetLearner, optional
        Learned offsets ``[dp (m), drot (rad)]`` added over the phase. It is *not* updated
        here: call ``feedforward.update(result.progress, result.adapter_offsets)`` after the
        run.
    std : callable, optional
        ``sigma(s)`` -> ndarray of shape (6,): the sensory model's predicted standard
        deviation of the tool-frame wrench (N, N·m) at progress ``s``, passed to the
        adapter at every step (for its ``variance_scaling`` / ``deadband_k`` options; see
        :mod:`sim.insertion.variance`). None (default): no sigma, the constant-gain law.

    Notes
    -----
    Each period is one step of :class:`asm.control.AdmittanceLoop` (the adapter and a
    private copy of the DMP): with the library's own :class:`~asm.admittance.AdmittanceAdapter`
    and :class:`~asm.dmp.CartesianDMP` (not subclasses overriding ``step``) one compiled
    kernel, the same arithmetic as the composition of their ``step`` methods and
    :func:`~asm.admittance.apply_offsets` (tested equal in ``tests/test_control.py``).

    References
    ----------
    Kramberger et al. 2016, §III-C, eqs. 14-15: the force/torque error, rotated into the
    tool frame, drives admittance offsets of the DMP's pose; phase stopping and the learned
    feed-forward term complete the adaptation.

    Examples
    --------
    >>> from asm import AdmittanceAdapter
    >>> from sim.insertion.schemes import CartesianAdmittance, ExecutionScheme
    >>> scheme = CartesianAdmittance(adapter=AdmittanceAdapter(stiffness=1000.0))
    >>> print(scheme.name, isinstance(scheme, ExecutionScheme))
    cartesian_admittance True
    """

    name = "cartesian_admittance"

    def __init__(
        self,
        adapter: AdmittanceAdapter | None = None,
        feedforward: IterativeOffsetLearner | None = None,
        std: Any = None,
    ) -> None:
        self.adapter = _member("adapter", adapter, "an AdmittanceAdapter", ("step", "reset"))
        self.feedforward = _callable("feedforward", feedforward, "an IterativeOffsetLearner")
        self.std = _callable("std", std, "a callable sigma(s)")

    def start(self, env: Any, skill: Any, obs: Any, dt: float) -> None:
        """Reset the admittance law and take a private copy of the movement."""
        self.adapter_ = AdmittanceAdapter() if self.adapter is None else self.adapter
        self.adapter_.reset()
        self.dmp_ = _private_dmp(skill.dmp)
        # one fused kernel per period when both parts are the library's own (not overridden)
        self.loop_ = AdmittanceLoop(self.adapter_, self.dmp_, dt)
        self.dt_ = self.loop_.dt
        self._period = self.loop_.step  # bound once: the control loop's fast path

    def progress(self) -> float:
        """Return the Cartesian DMP's progress ``s`` in [0, 1]."""
        return float(self.dmp_.progress)

    def command(
        self,
        obs: Any,
        s: float,
        expected: NDArray[np.float64],
        error: NDArray[np.float64],
        dt_dmp: float,
    ) -> Command:
        """Admittance offsets from the rotated error, added to the DMP's next pose.

        One period of :class:`asm.control.AdmittanceLoop`: with the built-in adapter and
        Cartesian DMP (and no :meth:`~asm.dmp.CartesianDMP.set_offset` offsets) one compiled
        kernel, otherwise the adapter's step, the DMP's step and
        :func:`~asm.admittance.apply_offsets`.
        """
        tcp = obs["tcp_pose"] if isinstance(obs, dict) else obs.tcp_pose
        sigma = None if self.std is None else self.std(min(max(float(s), 0.0), 1.0))
        ff = None if self.feedforward is None else _offsets(self.feedforward(s))
        cmd, pose_d, off, ad_off = self._period(tcp, error, dt_dmp, ff, sigma)
        # Command(cmd, cmd, pose_d, off, ad_off) without the frame of its __new__ (hot path)
        return _new_tuple(Command, (cmd, cmd, pose_d, off, ad_off))

    def send(self, env: Any, target: Any) -> Any:
        """Send the pose to the robot's Cartesian controller (``env.step``)."""
        return env.step(target)

    def finish(self) -> dict[str, Any]:
        """Report the number of control periods with a saturated admittance offset."""
        return {"n_saturated": int(self.adapter_.n_saturated_)}


class JointCoupling:
    """Joint-space DMP with the force coupling term of Girgin and Ugur.

    Parameters
    ----------
    coupling : ForceCoupling, optional
        The coupling term (default ``ForceCoupling(K1=DEFAULT_JOINT_K1, K2=1)``, a gain
        suited to stiff contact, see :data:`DEFAULT_JOINT_K1`).
    joint_dmp_kwargs : dict, optional
        Keyword arguments of the joint-space :class:`asm.dmp.DMP`.

    References
    ----------
    Girgin and Ugur, eqs. 5-6: ``zeta = K1 J^T K2 (F - F_des)`` is added to the DMP's
    transformation system (its acceleration).

    Examples
    --------
    >>> from asm import ForceCoupling
    >>> from sim.insertion.schemes import ExecutionScheme, JointCoupling
    >>> scheme = JointCoupling(coupling=ForceCoupling(K1=2.0))
    >>> print(scheme.name, isinstance(scheme, ExecutionScheme))
    joint_coupling True
    """

    name = "joint_coupling"

    def __init__(
        self, coupling: ForceCoupling | None = None, joint_dmp_kwargs: dict | None = None
    ) -> None:
        self.coupling = _callable("coupling", coupling, "a ForceCoupling")
        if joint_dmp_kwargs is not None and not isinstance(joint_dmp_kwargs, dict):
            raise TypeError(
                f"joint_dmp_kwargs: expected a dict of DMP keyword arguments or None, "
                f"got {type(joint_dmp_kwargs).__name__}"
            )
        if joint_dmp_kwargs:
            from asm.dmp import DMP

            try:
                DMP(**joint_dmp_kwargs)  # the DMP names a bad one (checked here, not at start)
            except TypeError as exc:
                raise TypeError(f"joint_dmp_kwargs: {exc}") from exc
        self.joint_dmp_kwargs = joint_dmp_kwargs

    def start(self, env: Any, skill: Any, obs: Any, dt: float) -> None:
        """Fit the joint-space DMP to the inverse kinematics of the nominal Cartesian path."""
        from asm.dmp import DMP

        self.coupling_ = (
            ForceCoupling(K1=DEFAULT_JOINT_K1, K2=1.0) if self.coupling is None else self.coupling
        )
        self.dmp_ = _private_dmp(skill.dmp)
        q0 = np.asarray(observation_field(obs, "q"), dtype=np.float64)
        ts, poses = _nominal_rollout(skill.dmp, dt)
        qs = joint_trajectory(env, poses, q0)
        jdmp = DMP(**(self.joint_dmp_kwargs or {}))
        jdmp.fit(ts, qs)
        self.joint_dmp_ = _cached_copy(jdmp)
        self.joint_dmp_.reset(start=np.asarray(observation_field(obs, "q"), dtype=np.float64))

    def progress(self) -> float:
        """Return the joint-space DMP's progress ``s`` in [0, 1]."""
        return float(self.joint_dmp_.progress)

    def command(
        self,
        obs: Any,
        s: float,
        expected: NDArray[np.float64],
        error: NDArray[np.float64],
        dt_dmp: float,
    ) -> Command:
        """Coupling term from the world-frame wrenches, integrated by the joint DMP."""
        tcp = np.asarray(observation_field(obs, "tcp_pose"), dtype=np.float64)
        R = quat_to_matrix(tcp[3:7])
        f_des_w = np.concatenate([R @ expected[:3], R @ expected[3:]])
        J = np.asarray(observation_field(obs, "jacobian"), dtype=np.float64)
        w_world = np.asarray(observation_field(obs, "wrench_world"), dtype=np.float64)
        zeta = self.coupling_(J, w_world, f_des_w)
        pose_d, _, _ = self.dmp_.step(dt_dmp)
        q_d, _, _ = self.joint_dmp_.step(dt_dmp, coupling=zeta)
        return Command(q_d, pose_d, pose_d)

    def send(self, env: Any, target: Any) -> Any:
        """Send the joint targets to the robot's joint controller (``env.step_joints``)."""
        return env.step_joints(target)

    def finish(self) -> dict[str, Any]:
        """Report nothing extra (no saturation in this scheme)."""
        return {"n_saturated": 0}


def make_scheme(
    scheme: str | ExecutionScheme,
    *,
    adapter: AdmittanceAdapter | None = None,
    feedforward: IterativeOffsetLearner | None = None,
    coupling: ForceCoupling | None = None,
    joint_dmp_kwargs: dict | None = None,
) -> ExecutionScheme:
    """Build a built-in scheme by name, or check and return a scheme object.

    Parameters
    ----------
    scheme : {"cartesian_admittance", "joint_coupling"} or ExecutionScheme
        A name of :data:`SCHEMES` or an object with the members of :class:`ExecutionScheme`.
    adapter, feedforward : optional
        Parameters of :class:`CartesianAdmittance` (ignored by ``"joint_coupling"``).
    coupling, joint_dmp_kwargs : optional
        Parameters of :class:`JointCoupling` (ignored by ``"cartesian_admittance"``).

    Returns
    -------
    ExecutionScheme

    Raises
    ------
    ValueError
        If ``scheme`` is an unknown name or an object lacking a member of the protocol, or if
        an object is combined with any of the keyword arguments (they belong to the object).

    Examples
    --------
    >>> from sim.insertion.schemes import make_scheme
    >>> make_scheme("cartesian_admittance").name, make_scheme("joint_coupling").name
    ('cartesian_admittance', 'joint_coupling')
    """
    if isinstance(scheme, str):
        if scheme == "cartesian_admittance":
            return CartesianAdmittance(adapter=adapter, feedforward=feedforward)
        if scheme == "joint_coupling":
            return JointCoupling(coupling=coupling, joint_dmp_kwargs=joint_dmp_kwargs)
        raise ValueError(f"scheme: expected one of {SCHEMES} or a scheme object, got {scheme!r}")
    if not isinstance(scheme, ExecutionScheme):
        members = "name, start, progress, command, send, finish"
        raise ValueError(
            f"scheme: expected a name from {SCHEMES} or an object with {members}, "
            f"got {type(scheme).__name__}"
        )
    given = [
        k
        for k, v in (
            ("adapter", adapter),
            ("feedforward", feedforward),
            ("coupling", coupling),
            ("joint_dmp_kwargs", joint_dmp_kwargs),
        )
        if v is not None
    ]
    if given:
        raise ValueError(
            f"{given[0]}: pass it to the scheme object's constructor, not to execute() "
            f"(scheme={type(scheme).__name__})"
        )
    return scheme
