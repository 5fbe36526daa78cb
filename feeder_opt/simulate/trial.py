"""One trial: drop the part, run the belt, watch which edge rests on each fence.

Checked every :data:`CHUNK` steps (state, contacts). While the part rests on
the belt touching nothing that moves (it is then at rest in the belt frame and
would stay so), the fences are moved on at once to just short of the next
contact: the skipped time is spent in pure rest, so the outcome is the same,
and a trial costs only its contact phases. The chunks that can only continue
run in compiled code (``chunks`` in :mod:`.floorkernel`, same records bit for
bit); the Python loop below handles the others, and all of them under
``FEEDER_OPT_KERNEL=numpy`` or when a trial is recorded.

Outcomes (see :mod:`feeder_opt.simulate.result`): ``success``, ``wrong_edge``,
``jammed`` (at rest on the ground for :data:`JAM_SECONDS` with a fence touched in the
last :data:`TOUCH_SECONDS`),
``tumbled`` (off the belt: the planar part cannot tip) and
``unresolved`` (not settled past the last fence within the time limit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..constants import tol
from ..geometry.angles import deg, wrap180, wrap360
from ..search.bfs import _bits as _bit_list
from .floor import FloorFriction
from .floorkernel import MAX_FENCES_C, compiled
from .scene import Scene, metres_per_unit

__all__ = ["TrialSpec", "TrialRecord", "Simulator", "CHUNK", "FLUSH_DEG", "JAM_SECONDS", "JAM_SPEED"]

CHUNK = 10
FLUSH_DEG = 1.0  # an edge within this of the fence's direction is resting on it
JAM_SECONDS = 1.5
TOUCH_SECONDS = 0.25  # a fence touched this recently still holds the part (contacts flicker)
REST_SPEED = 0.01  # fraction of the belt speed
JAM_SPEED = 0.02  # fraction of the belt speed: slower along a touched fence for JAM_SECONDS is a jam
REST_SPIN = 0.05  # rad/s


@dataclass(frozen=True)
class TrialSpec:
    """Everything a worker needs to run trials (picklable; built once per run)."""

    xml: str
    scene: Scene
    q: np.ndarray
    eta: tuple
    belt_speed: float  # part units per second
    mu_floor: float = 0.4  # the belt's friction on the feet (applied by :mod:`.floor`)


@dataclass(frozen=True)
class TrialRecord:
    """What one trial did. ``edges[i]``: hull edge last flush on fence ``i`` (None: never)."""

    index: int
    theta0: float
    x0: float
    support: str
    outcome: str
    edges: tuple
    final_theta: float | None
    fence: int | None
    seconds: float
    poses: tuple = ()


def _seg_dist(p, a, b) -> float:
    d = b - a
    t = min(1.0, max(0.0, float(np.dot(p - a, d) / np.dot(d, d))))
    return float(np.hypot(*(p - (a + t * d))))


def _slide_factor(gamma: float, mu: float) -> float:
    """How fast, at least, a part slides along a fence of angle ``gamma``, in belt speeds.

    Quasi-static, flush and translating: ``sin|gamma| - mu cos|gamma|`` (the belt drags
    the part along its velocity over the belt, the fence holds it at the edge of its
    friction cone); never below :data:`JAM_SPEED`, under which a part counts as jammed.
    """
    g = math.radians(abs(gamma))
    return max(math.sin(g) - mu * math.cos(g), JAM_SPEED)


class Simulator:
    """A compiled scene, reused for every trial of a worker."""

    def __init__(self, spec: TrialSpec):
        import mujoco

        self.mj = mujoco
        self.spec = spec
        m = self.model = mujoco.MjModel.from_xml_string(spec.xml)
        self.data = mujoco.MjData(m)
        self.s = s = metres_per_unit(spec.scene.units)
        geom = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
        joint = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)  # noqa: E731
        self.prism = geom("prism")
        segs = spec.scene.segments
        self.seg_of = np.full(m.ngeom, -2, dtype=int)  # fence index of a geom; -1 walls; -2 not the frame
        self.straight = np.zeros(m.ngeom, dtype=int)  # 1 straight, 0 tail, 2 fence with tail: by position
        self.line = np.zeros((m.ngeom, 5))  # for 2: the straight part's start, direction, length (metres)
        for i, g in enumerate(segs):
            box = geom(f"seg{i}")  # a fence without a tail is a box; with its tail, one mesh (scene.py)
            mesh = geom(f"fence{g.fence}")
            if box >= 0:
                self.seg_of[box], self.straight[box] = g.fence, int(not g.tail)
            elif mesh >= 0 and not g.tail:
                t = np.subtract(g.p1, g.p0) / math.dist(g.p0, g.p1)
                self.seg_of[mesh], self.straight[mesh] = g.fence, 2
                self.line[mesh] = (g.p0[0] * s, g.p0[1] * s, t[0], t[1], math.dist(g.p0, g.p1) * s + tol.tie_m)
        self.seg_of[geom("wall_left")] = self.seg_of[geom("wall_right")] = -1
        self.seg_pts = [(np.array(g.p0) * s, np.array(g.p1) * s) for g in segs]
        self.belt_q, self.belt_v = int(m.jnt_qposadr[joint("belt")]), int(m.jnt_dofadr[joint("belt")])
        self.part_q, self.part_v = int(m.jnt_qposadr[joint("part")]), int(m.jnt_dofadr[joint("part")])
        a = spec.scene.radius
        self.a, self.v, self.width = a * s, spec.belt_speed * s, spec.scene.width * s
        mu = float(m.pair_friction[0, 0]) if m.npair else 0.0
        travel = sum(math.dist(g.p0, g.p1) / _slide_factor(spec.scene.gammas[g.fence], mu) for g in segs if not g.tail)
        self.time_limit = 10.0 + 4.0 * travel / spec.belt_speed
        self.seg_ymin = min(min(p0[1], p1[1]) for p0, p1 in self.seg_pts)
        self.eta = np.asarray(spec.eta, dtype=float)
        self.floor = FloorFriction(mujoco, m, self.data, spec.mu_floor, self.part_q, self.part_v)
        self._fast_lookups(len(spec.scene.gammas))
        self._pair_geoms, self._parked = (m.pair_geom1.copy(), m.pair_geom2.copy()), geom("parked")
        self._park = self._footprints(float(np.hypot(*np.asarray(spec.q, float).T).max()) * s)

    def _footprints(self, r: float):
        """``park_far_pairs``'s arrays (:mod:`.floorkernel`): every pair's wall as half-planes, frame at rest.

        A wall's footprint is the convex hull of its geom's vertices seen from above (MuJoCo
        collides a mesh as its convex hull; a box is its eight corners), taken from the
        compiled model with the frame at rest. None when a pair is not the prism and a wall.
        """
        from scipy.spatial import ConvexHull

        m, mj = self.model, self.mj
        g1, g2 = self._pair_geoms
        if m.npair == 0 or self._parked < 0 or ((g1 == self.prism) == (g2 == self.prism)).any():
            return None
        d = mj.MjData(m)
        mj.mj_kinematics(m, d)  # qpos0: the frame at rest, shift 0
        rows: list = []
        index: list = []
        for g, slot in zip(np.where(g1 == self.prism, g2, g1), np.where(g1 == self.prism, 2, 1), strict=True):
            if m.geom_type[g] == mj.mjtGeom.mjGEOM_BOX:
                local = np.array([(i, j, k) for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * m.geom_size[g]
            else:
                mesh = m.geom_dataid[g]
                local = m.mesh_vert[m.mesh_vertadr[mesh]:m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]]
            xy = (d.geom_xpos[g] + local @ d.geom_xmat[g].reshape(3, 3).T)[:, :2]
            eq = ConvexHull(xy).equations  # n.x + c <= 0 inside, n unit
            index.append((int(g), len(rows), len(eq), int(slot)))
            rows.extend(eq.tolist())
        return (np.array(index, dtype=np.int32), np.array(rows, dtype=float), r, 0.25 * self.a)

    def _fast_lookups(self, n_fences: int) -> None:
        """Arrays for :meth:`_touching`, :meth:`_flush_edge` and :meth:`_gap` (the same answers, fewer calls)."""
        fits = n_fences <= MAX_FENCES_C and self.floor.kernel is not None  # the C pointers are there
        self._touch = compiled("touching") if fits else None
        self._chunks = compiled("chunks") if fits else None
        self._gammas = np.array(self.spec.scene.gammas, dtype=float)
        self._edges_buf = np.full(max(n_fences, 1), -1, dtype=np.int64)
        self._state_buf = np.zeros(3)
        self._seg_of32 = self.seg_of.astype(np.int32)
        self._straight32 = self.straight.astype(np.int32)
        self._masks = np.zeros(2, dtype=np.int64)
        self._eta_list = [float(e) for e in self.eta]
        self._seg_lo = np.array([min(p0[1], p1[1]) for p0, p1 in self.seg_pts])
        self._p0 = np.array([p0 for p0, _ in self.seg_pts])
        self._p1 = np.array([p1 for _, p1 in self.seg_pts])

    def _reset(self, feet: np.ndarray, theta0: float, x0: float) -> None:
        m, d, s = self.model, self.data, self.s
        self.mj.mj_resetData(m, d)
        self.floor.place(np.asarray(feet, dtype=float) * s)
        pq = self.part_q
        d.qpos[pq:pq + 4] = (x0 * s, self.spec.scene.drop_y * s, 0.0, math.radians(theta0))  # z: at its height
        d.qvel[self.belt_v] = self.v
        m.pair_geom1[:], m.pair_geom2[:] = self._pair_geoms  # the C chunk loop parks far pairs (``_chunk_args``)

    def _theta(self) -> float:
        """Orientation theta of the part in degrees."""
        return wrap360(deg(float(self.data.qpos[self.part_q + 3])))

    def _touching(self):
        """Fences in contact with the prism: (all touched fence indices, straight-fence ones, any frame geom)."""
        d = self.data
        if d.ncon == 0:
            return set(), set(), False
        if self._touch is not None:
            any_frame = self._touch(d._address, self.prism, self._seg_of32.ctypes.data, self._straight32.ctypes.data,
                                    self.line.ctypes.data, float(d.qpos[self.belt_q]), self._masks.ctypes.data)
            return set(_bit_list(int(self._masks[0]))), set(_bit_list(int(self._masks[1]))), bool(any_frame)
        g = np.asarray(d.contact.geom[:d.ncon])
        mine = (g[:, 0] == self.prism) | (g[:, 1] == self.prism)
        other = np.where(g[:, 0] == self.prism, g[:, 1], g[:, 0])[mine]
        fences = self.seg_of[other]
        touched = {int(f) for f in fences if f >= 0}
        on = self.straight[other] == 1
        by_pos = self.straight[other] == 2
        if by_pos.any():  # a fence with its tail: on its straight part where the contact lies within its length
            p = np.asarray(d.contact.pos[:d.ncon])[mine]
            ln = self.line[other]
            u = (p[:, 0] - ln[:, 0]) * ln[:, 2] + (p[:, 1] - float(d.qpos[self.belt_q]) - ln[:, 1]) * ln[:, 3]
            on = on | (by_pos & (u <= ln[:, 4]))
        straight = {int(f) for f, o in zip(fences, on, strict=True) if f >= 0 and o}
        return touched, straight, bool((fences >= -1).any())

    def _flush_edge(self, gamma: float, theta: float):
        """The hull edge flush on a fence of angle ``gamma`` (within :data:`FLUSH_DEG`), or None.

        Per edge in Python floats: the same numbers as numpy's ``wrap180`` of the array, faster for a few edges.
        """
        base = 270.0 - gamma - theta
        off = [abs(wrap180(base - e)) for e in self._eta_list]
        j = min(range(len(off)), key=off.__getitem__)
        return j if off[j] < FLUSH_DEG else None

    def _gap(self, centre: np.ndarray, shift: float) -> float:
        """How far the frame can move upstream before a fence ahead comes within reach of the part.

        A vectorised first pass finds the nearest segments (to ``tol.tie_m``); :func:`_seg_dist` then gives the
        nearest one's distance exactly as it gave every segment's before.
        """
        ahead = np.flatnonzero(self._seg_lo + shift < centre[1])
        if len(ahead) == 0:
            return 0.0
        a0 = self._p0[ahead] + (0, shift)
        dd = (self._p1[ahead] + (0, shift)) - a0
        t = np.clip(((centre - a0) * dd).sum(axis=1) / (dd * dd).sum(axis=1), 0.0, 1.0)
        rough = np.hypot(*(centre - (a0 + t[:, None] * dd)).T)
        near = ahead[rough <= rough.min() + tol.tie_m]
        return min(_seg_dist(centre, self.seg_pts[i][0] + (0, shift), self.seg_pts[i][1] + (0, shift)) - self.a
                   for i in near)

    def _chunk_args(self, record: bool):
        """The arguments of the C chunk loop for this trial, or None for Python's loop.

        Python's loop runs when recording, without a compiler, or with too many
        fences or feet.
        """
        if record or self._chunks is None or not self.floor._args:
            return None
        body, floor, q, v, n_feet, feet, k, eps = self.floor._args
        pk, hp, r, margin = self._park or (np.zeros((1, 4), np.int32), np.zeros((1, 3)), 0.0, 0.0)
        ints = np.array([body, floor, q, v, n_feet, self.prism, len(self._gammas), len(self.eta), self.belt_v, CHUNK,
                         self.belt_q, len(pk) if self._park else 0, self._parked], dtype=np.int32)
        reals = np.array([k, eps, self.v, self.time_limit, -self.a, self.width + self.a, -self.a, TOUCH_SECONDS,
                          JAM_SPEED * self.v, REST_SPEED * self.v, REST_SPIN, FLUSH_DEG, r, margin])
        arrays = (ints, reals, self._seg_of32, self._straight32, self.line, self._gammas, self.eta, pk, hp)
        ptrs = [x.ctypes.data for x in arrays]
        return arrays, ptrs[:7] + [feet] + ptrs[7:]

    def _plain_chunks(self, fast, edges: list, last_touch: float, last_fence):
        """Step on in C (``chunks`` of :mod:`.floorkernel`) while a chunk would only book edges and touches.

        Updates ``edges`` in place. Returns ``(pending, last_touch, last_fence, booked)``: ``pending``
        when the last chunk stepped is left to the Python loop; ``booked`` chunks were done in C.
        """
        e, st = self._edges_buf, self._state_buf
        assert self._chunks is not None  # _chunk_args gives None without it
        e[:len(edges)] = [-1 if j is None else j for j in edges]
        st[:2] = last_touch, -1.0 if last_fence is None else last_fence
        ptrs = fast[1]
        code = self._chunks(self.model._address, self.data._address, *ptrs[:8], e.ctypes.data, st.ctypes.data,
                            *ptrs[8:], 1000)
        edges[:] = [None if j < 0 else int(j) for j in e[:len(edges)]]
        return code == 1, float(st[0]), (None if st[1] < 0 else int(st[1])), int(st[2])

    def run(self, index: int, feet: np.ndarray, theta0: float, x0: float, support: str, *,
            record: bool = False) -> TrialRecord:
        """Run one trial; ``theta0`` in degrees, ``x0`` the drop position across the belt (part units).

        ``record`` keeps the part's pose ``(t, x, y, theta)`` in the layout frame every chunk.

        Parameters
        ----------
        index : int
            Trial number (written into the record).
        feet : numpy.ndarray
            Support feet, shape ``(n, 2)``, part units, body frame.
        theta0 : float
            Initial world orientation in degrees.
        x0 : float
            Drop position across the belt, part units.
        support : str
            The feet's family (written into the record).
        record : bool, optional
            True keeps the poses.

        Returns
        -------
        TrialRecord
            The outcome (settled, jammed, tumbled, unresolved), the edge resting on each fence, the
            final orientation in degrees and, with ``record``, the poses.
        """
        d, s, v = self.data, self.s, self.v
        self._reset(feet, theta0, x0)
        k = len(self.spec.scene.gammas)
        poses: list = []
        edges, jam_since, last_touch, last_fence = [None] * k, None, -1.0, None
        pq, pv, gammas = self.part_q, self.part_v, self.spec.scene.gammas

        def done(outcome, fence=None, theta=None):
            return TrialRecord(index, theta0, x0, support, outcome, tuple(edges), theta, fence,
                               float(d.time), tuple(poses))

        fast = self._chunk_args(record)
        while d.time < self.time_limit:
            if fast is None:
                self.floor.step(CHUNK)
            else:  # the chunks that only book edges and touches run in C; the others come back here
                pending, last_touch, last_fence, booked = self._plain_chunks(fast, edges, last_touch, last_fence)
                jam_since = None if booked else jam_since
                if not pending:
                    continue
            d.qvel[self.belt_v] = v
            pos, shift = d.qpos[pq:pq + 3], float(d.qpos[self.belt_q])
            theta = self._theta()
            if record:
                poses.append((float(d.time), pos[0] / s, (pos[1] - shift) / s, theta))
            if not (-self.a < pos[0] < self.width + self.a) or pos[2] < -self.a:
                return done("tumbled")
            touched, straight, any_frame = self._touching()
            for i in straight:
                j = self._flush_edge(gammas[i], theta)
                edges[i] = j if j is not None else edges[i]
            vel, spin = d.qvel[pv:pv + 3], float(d.qvel[pv + 3])
            if touched:
                last_touch, last_fence = d.time, max(touched)
            if d.time - last_touch < TOUCH_SECONDS and math.hypot(vel[0], vel[1] - v) < JAM_SPEED * v:
                jam_since = d.time if jam_since is None else jam_since  # contact may flicker: keep counting
                if d.time - jam_since > JAM_SECONDS:
                    return done("jammed", fence=last_fence)
            else:
                jam_since = None
            if any_frame or math.hypot(vel[0], vel[1]) > REST_SPEED * v or abs(spin) > REST_SPIN:
                continue
            if self.seg_ymin + shift > pos[1] + 1.5 * self.a:
                return done("settled", theta=theta)
            gap = self._gap(np.array(pos[:2]), shift)
            if gap > 0.1 * self.a:
                d.qpos[self.belt_q] += gap - 0.05 * self.a
        return done("unresolved")
