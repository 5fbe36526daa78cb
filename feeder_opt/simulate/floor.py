"""The belt's friction on the part's feet: Coulomb's law per foot, applied as a force.

MuJoCo's soft contacts are a convex relaxation: a foot sliding on a frictional
floor contact gets a separating normal speed of about ``mu_floor`` times its
sliding speed, so a pushed part hopped on its feet and the belt's friction
acted only in some steps (all four feet down in about 40 % of the steps). So
MuJoCo does not carry the belt's friction: the scenes of :mod:`.scene` have no
MuJoCo floor and no gravity at all, so the force below acts in every step (given
a model with gravity and a geom named ``floor`` that carries the weight only, it
acts while the part touches that floor). Every foot ``i`` instead gets the
Coulomb force

    F_i = -mu_floor * N_i * v_i / max(|v_i|, eps),    N_i = m g / n

(``v_i`` the foot's velocity over the belt; the feet share the weight equally,
as MuJoCo shared it among the feet of a part that cannot tip). Below ``eps``
the force grows linearly with the speed; ``eps = 2 mu_floor g dt`` (7.8 mm/s at
the defaults) is the least for which the explicit step of this force is stable. The
sum and its moment about the centre of mass go to ``mjData.xfrc_applied`` before
every step.

Speed: computed with numpy this force costs about three times ``mj_step``
itself (33 against 10 microseconds a step here). :meth:`FloorFriction.step`
therefore runs the same loop -- force, ``xfrc_applied``, ``mj_step`` -- in C
(:mod:`.floorkernel`, linked to the wheel's ``libmujoco``), the same
trajectory bit for bit; the Python loop stays as the fallback (no C compiler,
or ``FEEDER_OPT_KERNEL=numpy``) and as the reference the tests compare with.
A passive-force callback (``mujoco.set_mjcb_passive`` takes a compiled ctypes
function) was the other candidate, not taken: it is one global for every
model in the process, and it runs after the step's collision detection, so it
would see this step's contacts where the loop here sees the last step's -- a
different trajectory, and ``qfrc_passive`` in joint coordinates instead of the
body force.
"""

from __future__ import annotations

import math

import numpy as np

from .floorkernel import MAX_FEET_C, compiled as compiled_function

__all__ = ["FloorFriction", "GRAVITY"]

GRAVITY = 9.81
MIN_EPS = 1e-9  # m/s: floor of the regularising slip speed eps (only for a zero timestep or mu)


class FloorFriction:
    """Per-foot Coulomb friction of the belt on a planar part (see the module docstring).

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    mu : float
        The belt's friction coefficient.
    part_q, part_v : int
        Addresses of the part's ``x`` joint in ``qpos`` / ``qvel`` (then ``y``, ``z``, yaw).
    compiled : bool, optional
        False keeps the Python loop; otherwise the compiled loop of :mod:`.floorkernel` runs
        when it can be built (``kernel`` is then not None).
    """

    def __init__(self, mujoco, model, data, mu: float, part_q: int, part_v: int, compiled: bool | None = None):
        self.mj, self.model, self.data, self.mu = mujoco, model, data, float(mu)
        self.body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "part")
        # no gravity in MuJoCo: the planar model, whose part never leaves the belt (-1: on the floor always)
        self.grounded = not np.any(model.opt.gravity)
        self.floor = -1 if self.grounded else mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self.mass = float(model.body_subtreemass[self.body])
        self.eps = max(2.0 * self.mu * GRAVITY * float(model.opt.timestep), MIN_EPS)
        self.q, self.v = part_q, part_v
        self.feet = np.zeros((0, 2))
        raw = hasattr(model, "_address") and hasattr(data, "_address")  # the bindings' C pointers
        self.kernel = compiled_function("floor_steps") if compiled is not False and raw else None
        self._args: tuple = ()

    def place(self, feet_m: np.ndarray) -> None:
        """The feet of the next trial, body frame, metres.

        Parameters
        ----------
        feet_m : numpy.ndarray
            Foot positions, shape ``(n, 2)``, in metres, body frame (centre of mass at the origin).

        Returns
        -------
        None
            The feet are kept for the following :meth:`step` calls.
        """
        self.feet = np.ascontiguousarray(feet_m, dtype=float)
        n = len(self.feet)
        if self.kernel is not None and n <= MAX_FEET_C:  # the C loop's arguments after n, converted once
            k = self.mu * self.mass * GRAVITY / n if n else 0.0
            self._args = (self.body, self.floor, self.q, self.v, n, self.feet.ctypes.data, k, self.eps)
        else:
            self._args = ()

    def _on_floor(self) -> bool:
        d = self.data
        if self.grounded:
            return True
        if d.ncon == 0:
            return False
        return bool((np.asarray(d.contact.geom[:d.ncon]) == self.floor).any())

    def force(self) -> tuple[np.ndarray, float]:
        """The belt's total friction force (world ``x``, ``y``) and its moment about the centre of mass.

        Returns
        -------
        force : numpy.ndarray
            The summed friction force on the part in newtons, world ``(x, y)``; zero off the floor.
        torque : float
            Its moment about the centre of mass in newton metres (counter-clockwise positive).
        """
        d = self.data
        if not self._on_floor() or len(self.feet) == 0:
            return np.zeros(2), 0.0
        th = float(d.qpos[self.q + 3])
        c, s = math.cos(th), math.sin(th)
        r = self.feet @ np.array([[c, s], [-s, c]])
        w = float(d.qvel[self.v + 3])
        vel = d.qvel[self.v:self.v + 2] + w * np.column_stack([-r[:, 1], r[:, 0]])
        speed = np.maximum(np.hypot(vel[:, 0], vel[:, 1]), self.eps)
        f = -(self.mu * self.mass * GRAVITY / len(self.feet)) * vel / speed[:, None]
        return f.sum(axis=0), float((r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]).sum())

    def step(self, n: int) -> None:
        """``n`` MuJoCo steps, the belt's friction applied before each.

        Parameters
        ----------
        n : int
            Number of steps.

        Returns
        -------
        None
            The MuJoCo ``data`` has advanced ``n`` steps.
        """
        m, d, b = self.model, self.data, self.body
        if self._args and self.kernel is not None:  # _args are set only with a kernel
            self.kernel(m._address, d._address, n, *self._args)
            return
        for _ in range(n):
            f, torque = self.force()
            d.xfrc_applied[b, :2] = f
            d.xfrc_applied[b, 5] = torque
            self.mj.mj_step(m, d)
