"""The MuJoCo scene of a whole feeder, built in code (no MuJoCo import here).

Frames and sizes follow docs/model.md section 1 (see ``docs/model.md``): ``x``
across the belt, ``y`` upstream, ``z`` up. The simulation runs in the **belt
frame**: the floor is at rest and everything fixed to the ground -- fences,
their tails and the two side walls -- moves upstream (``+y``) at belt speed.
All of it hangs from one body on a ``y`` slide joint with a mass 10^8 times the
part's, started at belt speed: it moves at constant speed to within 1e-8 of it,
like a kinematic body, but, unlike a mocap body, it has a real velocity, so
contact sliding velocities (and therefore friction directions) are right.

The fences and their tails are the report's belt layout
(:func:`feeder_opt.layout.belt.belt_layout`): positions, lengths (docs/model.md
section 7), sides, belt width and, under ``exit="belt"``, every fence's curved
tail (:mod:`feeder_opt.layout.tail`, the one tail geometry: an arc of
:data:`TAIL_SEGMENTS` chords to 1 degree short of belt-parallel, then a straight
guide of 4 part radii at that angle; README, "Curved tails", says why not
parallel). A fence without a tail is a box; a fence with its tail is one convex
mesh whose face on the part's side is the layout's polyline, straight part and
tail (:func:`_fence_mesh` says why not a box per piece); no position is
computed here.

The part is its convex hull extruded to a thin prism (height 0.15 a) on
slide joints in ``x``, ``y``, ``z`` and a yaw hinge: it cannot tip
(docs/model.md is planar). MuJoCo carries no weight: gravity is off, nothing
acts on ``z`` and the part stays at its height, and the belt's friction is
applied per support foot by :mod:`feeder_opt.simulate.feet` and
:mod:`feeder_opt.simulate.floor` (the feet are load points, not colliding
geoms). The prism touches only the fences and
walls, through explicit pairs. (A MuJoCo floor under spherical feet made the
part hop on every push and so let go of a jamming fence: README, "Jams".)

Friction: MuJoCo combines two geoms' contact parameters by priority -- the
geom with the higher ``priority`` gives the contact its friction, ``condim``,
``solref`` and ``solimp``; only at equal priority are frictions combined by
their element-wise maximum (and ``solmix`` weights solref/solimp).
Part-fence contacts are therefore explicit ``<pair>`` elements with exactly
``mu`` and the scene's ``solref``/``solimp`` (a pair takes neither from its
geoms: left alone it has MuJoCo's defaults, ten times softer);
``tests/test_simulate.py`` reads them back from ``mjData.contact``. (The
frame also carries ``parked``, a small sphere far below the belt that no
bounding sphere reaches: the compiled trial loop puts it in place of a wall
the part cannot reach, :mod:`feeder_opt.simulate.floorkernel`.) Cones are
elliptic (``cone="elliptic"``): pyramidal cones make the friction force, and so
pushing, depend on the direction of sliding.

Solver: the constraint solver runs to a tolerance of :data:`SOLVER_TOLERANCE`
(MuJoCo's default, 1e-8, ends the warm-started Newton iterations early enough
that a part pressed flat on a fence rocks from end to end and slides off a
fence that must hold it; README, "Jams").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from ..geometry.angles import deg
from ..layout.belt import belt_layout, placed_outline  # the one layout, tails included
from ..layout.tail import TAIL_SEGMENTS

__all__ = ["Segment", "Scene", "build_scene", "scene_xml", "placed_outline", "UNIT_METRES", "metres_per_unit",
           "TAIL_SEGMENTS"]

UNIT_METRES = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "in": 0.0254, "inch": 0.0254}


def metres_per_unit(units: str) -> float:
    """Metres per unit of length ``units`` (:data:`UNIT_METRES`; any other unit is taken as mm).

    Parameters
    ----------
    units : str
        The part's unit name, e.g. ``"mm"`` or ``"in"``.

    Returns
    -------
    float
        The length of one unit in metres.
    """
    return UNIT_METRES.get(units, 1e-3)
HEIGHT = 0.15  # prism height, in part radii
FOOT = 0.05  # foot radius, in part radii
THICK = 0.08  # fence thickness, in part radii
FRAME_MASS_RATIO = 1e8
Z_DAMPING = 10.0  # vertical damping of the part, in part masses per timestep
SOLVER_TOLERANCE = 1e-12  # MuJoCo's default 1e-8 stops too early for a part held by friction (module docstring)


@dataclass(frozen=True)
class Segment:
    """One straight wall piece: ``fence`` is its fence index (0-based; -1 for a side wall).

    ``p0 -> p1`` runs along the face the part touches (layout frame, part units);
    ``side`` is +1 when the part is on its left, -1 on its right. ``tail`` marks tail pieces.
    """

    fence: int
    p0: tuple
    p1: tuple
    side: int
    tail: bool = False


@dataclass(frozen=True)
class _LayoutRequest:
    """What :func:`belt_layout` reads from a design, for any fence sequence."""

    part: object
    model: object
    fences: tuple
    final_edge: int
    final_orientation: float
    feasible: bool = True


@dataclass(frozen=True)
class Scene:
    """A feeder scene in the layout frame (part units), ready for :func:`scene_xml`."""

    gammas: tuple
    segments: tuple
    width: float
    top: float
    bottom: float
    radius: float
    drop_x: tuple
    drop_y: float
    units: str
    exit: str


def _pieces(fg, exit: str) -> list:
    """Fence ``fg``'s wall pieces: its straight part, then (``belt``) one piece per edge of its tail polyline."""
    side = 1 if fg.gamma > 0 else -1
    pieces = [Segment(fg.index - 1, fg.wall_end, fg.free_end, side)]
    if exit == "belt":
        pieces += [Segment(fg.index - 1, p, q, side, True) for p, q in pairwise(fg.tail)]
    return pieces


def build_scene(part, gammas, mu: float, exit: str) -> Scene:
    """The scene of fences ``gammas`` (signed degrees, alternating sides) for ``part``.

    The inlet: parts are dropped one radius and a half upstream of fence 1,
    laterally within ``GAP`` radii of fence 1's wall, where the layout's
    fence lengths hold (docs/model.md section 7).

    Parameters
    ----------
    part : Part
        The part.
    gammas : sequence of float
        Signed fence angles in degrees, first fence first.
    mu : float
        Fence friction (the layout's fence lengths depend on it).
    exit : {"band", "belt", "fence"}
        The exit model; ``belt`` gives every fence a curved tail.

    Returns
    -------
    Scene
        The belt, fence segments and drop region, in part units (layout frame).
    """
    from ..search.design import Fence
    from ..search.model import FeederModel

    gammas = tuple(float(g) for g in gammas)
    req = _LayoutRequest(part, FeederModel(friction=mu, exit=exit), tuple(Fence(g) for g in gammas), 0,
                         float(270.0 - gammas[-1] - part.geometry.eta[0]))
    lay = belt_layout(req)
    a = lay.radius
    segments = [s for fg in lay.fences for s in _pieces(fg, exit)]
    first = lay.fences[0]
    wall_x = first.wall_end[0]
    inward = 1.0 if first.gamma > 0 else -1.0
    lo, hi = wall_x + inward * 1.3 * a, wall_x + inward * (1.3 + 1.2) * a
    bottom = min(min(s.p0[1], s.p1[1]) for s in segments) - 4.0 * a
    return Scene(gammas=gammas, segments=tuple(segments), width=lay.width, top=lay.top, bottom=bottom,
                 radius=a, drop_x=(min(lo, hi), max(lo, hi)), drop_y=2.5 * a, units=part.units, exit=exit)


def _box(name: str, p0, p1, side: int, th: float, height: float, s: float) -> str:
    """A straight wall whose face on the part's side is exactly the segment ``p0 -> p1``.

    Used for fences without a tail and the side walls; a fence with a tail is one
    convex mesh (:func:`_fence_mesh`), since boxes that meet at a kink expose the
    corner of an end face there.
    """
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = float(np.hypot(*d))
    centre = 0.5 * (p0 + p1) + _back(p0, p1, side, th) / 2.0
    ang = float(deg(math.atan2(d[1], d[0])))
    return (f'<geom name="{name}" type="box" size="{s * length / 2:.6g} {s * th / 2:.6g} '
            f'{s * height / 2:.6g}" pos="{s * centre[0]:.6g} {s * centre[1]:.6g} {s * height / 2:.6g}" '
            f'euler="0 0 {ang:.9g}" contype="0" conaffinity="0"/>')


def _back(p0, p1, side: int, th: float) -> np.ndarray:
    """The vector ``th`` long, square to the segment ``p0 -> p1``, pointing away from the part (``side``)."""
    d = np.asarray(p1, float) - np.asarray(p0, float)
    t = d / float(np.hypot(*d))
    return -side * np.array([-t[1], t[0]]) * th


def _fence_mesh(f: int, pieces, th: float, height: float, s: float) -> tuple[str, str]:
    """One fence with its tail as one convex prism: ``(mesh asset, geom)``.

    Its face on the part's side is exactly the pieces' polyline (the straight fence,
    then the tail), which turns one way only, away from the part, so the polyline
    and the same points moved ``th`` behind it span a convex hull whose front is
    that polyline (MuJoCo collides a mesh as its convex hull). Boxes, one per
    piece, met at each kink with the corner of an end face on the part's side, and
    MuJoCo's contact there could take that end face's normal, pointing back along
    the wall: a part sliding onto the tail stopped at the first kink as if jammed
    (the quadrilateral's 21-degree fence, 2 of 40 trials; docs/simulation-history.md, "Fifth round").
    """
    front = [tuple(pieces[0].p0)] + [tuple(g.p1) for g in pieces]
    back = [np.asarray(q, float) + _back(g.p0, g.p1, g.side, th) for g in pieces for q in (g.p0, g.p1)]
    pts = [np.asarray(p, float) for p in front] + back
    verts = " ".join(f"{s * x:.9g} {s * y:.9g} {s * z:.9g}" for z in (0.0, height) for x, y in pts)
    return (f'<mesh name="fence{f}" vertex="{verts}"/>',
            f'<geom name="fence{f}" type="mesh" mesh="fence{f}" contype="0" conaffinity="0"/>')


def _pairs(names, mu: float, solref: str, solimp: str) -> str:
    """Explicit part-fence contact pairs with friction ``mu`` (isotropic, elliptic cone).

    Pairs bypass MuJoCo's combination of geom frictions (priority, else the
    element-wise maximum) so a part-fence contact has exactly the model's ``mu``.
    They do not take the geoms' ``solref``/``solimp`` either, so they are given
    the scene's here (left alone, a pair has MuJoCo's defaults, 20 ms and 1 mm:
    ten times softer, and a jammed part crept along the fence at 3-11 mm/s).
    (An anisotropic cone with no vertical friction cannot be had reliably: MuJoCo
    builds the contact frame from the normal alone, and its first tangent is
    vertical only when ``|n_y| >= 0.5``, i.e. for fences flatter than 60 degrees.)
    """
    return "\n".join(f'<pair geom1="prism" geom2="{n}" condim="3" friction="{mu:.9g} {mu:.9g} 0 0 0" '
                     f'solref="{solref}" solimp="{solimp}"/>' for n in names)


def _prism_inertia(q: np.ndarray, h: float, density: float):
    """Mass and full inertia (about the origin) of the hull ``q`` extruded to height ``h``."""
    x, y = q[:, 0], q[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    area = cr.sum() / 2.0
    ixx = ((y * y + y * yn + yn * yn) * cr).sum() / 12.0  # integral of y^2
    iyy = ((x * x + x * xn + xn * xn) * cr).sum() / 12.0  # integral of x^2
    ixy = ((x * yn + 2 * x * y + 2 * xn * yn + xn * y) * cr).sum() / 24.0
    m = density * area * h
    k = density * h
    return m, (k * ixx + m * h * h / 12, k * iyy + m * h * h / 12, k * (ixx + iyy), -k * ixy, 0.0, 0.0)


def _part_joints(z_damping: float) -> str:
    """Slide joints in ``x``, ``y``, ``z`` and a yaw hinge: the planar part (``z`` held, nothing acts on it)."""
    return ('<joint name="part" type="slide" axis="1 0 0"/><joint name="part_y" type="slide" axis="0 1 0"/>'
            f'<joint name="part_z" type="slide" axis="0 0 1" damping="{z_damping:.6g}"/>'
            '<joint name="part_yaw" type="hinge" axis="0 0 1"/>')


def scene_xml(scene: Scene, q: np.ndarray, *, mu_fence: float, timestep: float,
              density: float = 1200.0) -> str:
    """MJCF text of ``scene`` with the part of hull ``q`` (body frame, part units).

    The support feet are not in it: there is no floor in MuJoCo and no gravity (module
    docstring), and the feet are only the points where :mod:`.floor` applies the belt's
    friction, placed per trial. (Foot geoms that never collided cost about a twentieth of a step in
    MuJoCo's kinematics and were dropped.)

    Parameters
    ----------
    scene : Scene
        The scene from :func:`build_scene`.
    q : numpy.ndarray
        The part's hull vertices, shape ``(m, 2)``, body frame with the centre of mass at the origin.
    mu_fence : float
        Coulomb friction of the fences (the belt's is applied by :mod:`.floor`).
    timestep : float
        MuJoCo time step in seconds.
    density : float, optional
        Part density in kg per cubic metre.

    Returns
    -------
    str
        The MJCF document (lengths converted to metres).
    """
    s = metres_per_unit(scene.units)
    a = scene.radius
    h, rf, th = HEIGHT * a, FOOT * a, THICK * a
    wall_h = 2.5 * (h + 2 * rf)
    verts = " ".join(f"{s * x:.9g} {s * y:.9g} {s * z:.9g}" for z in (-h / 2, h / 2) for x, y in q)
    m, inertia = _prism_inertia(np.asarray(q, float) * s, h * s, density)
    geoms, names, meshes = [], [], []
    for f in sorted({g.fence for g in scene.segments}):
        pieces = [(i, g) for i, g in enumerate(scene.segments) if g.fence == f]
        if len(pieces) == 1:  # a straight fence: a box
            i, g = pieces[0]
            geoms.append(_box(f"seg{i}", g.p0, g.p1, g.side, th, wall_h, s))
            names.append(f"seg{i}")
        else:  # with its tail: one convex mesh
            mesh, geom = _fence_mesh(f, [g for _, g in pieces], th, wall_h, s)
            meshes.append(mesh)
            geoms.append(geom)
            names.append(f"fence{f}")
    names += ["wall_left", "wall_right"]
    y0, y1 = scene.bottom - 2 * a, scene.top + 2 * a
    geoms.append(_box("wall_left", (0.0, y1), (0.0, y0), 1, th, wall_h, s))
    geoms.append(_box("wall_right", (scene.width, y0), (scene.width, y1), 1, th, wall_h, s))
    solref, solimp = f"{2 * timestep:.6g} 1", f"0.95 0.99 {s * 0.01 * a:.6g}"
    full = " ".join(f"{v:.9g}" for v in inertia)
    return f"""<mujoco model="feeder">
 <compiler angle="degree"/>
 <option timestep="{timestep:.6g}" cone="elliptic" integrator="implicitfast" gravity="0 0 0"
         tolerance="{SOLVER_TOLERANCE:.3g}"/>
 <default><geom solref="{solref}" solimp="{solimp}"/></default>
 <asset><mesh name="hull" vertex="{verts}"/>{"".join(meshes)}</asset>
 <worldbody>
  <body name="frame">
   <joint name="belt" type="slide" axis="0 1 0" damping="0" armature="0"/>
   <inertial pos="0 0 0" mass="{m * FRAME_MASS_RATIO:.6g}" diaginertia="1 1 1"/>
   {chr(10).join(geoms)}
   <geom name="parked" type="sphere" size="{s * rf:.6g}" pos="0 0 {-20 * s * a:.6g}" contype="0" conaffinity="0" mass="0"/>
  </body>
  <body name="part" pos="0 0 {s * (h / 2 + 2 * rf):.6g}">
   {_part_joints(Z_DAMPING * m / timestep)}
   <inertial pos="0 0 0" mass="{m:.9g}" fullinertia="{full}"/>
   <geom name="prism" type="mesh" mesh="hull" contype="2" conaffinity="0" mass="0" friction="0 0 0"/>
  </body>
 </worldbody>
 <contact>
{_pairs(names, mu_fence, solref, solimp)}
 </contact>
</mujoco>"""
