"""The belt's per-foot friction and ``mj_step`` as one compiled loop (see :mod:`.floor`).

:meth:`.floor.FloorFriction.step` spends three quarters of a trial's time in
Python: computing the force of a few feet with numpy before every ``mj_step``
costs about three times the step itself. This module does the same loop in C:
``floor_steps`` reads ``mjData`` (contacts, ``qpos``, ``qvel``), writes the force
to ``xfrc_applied`` and calls ``mj_step`` of the ``libmujoco`` that ships in the
``mujoco`` wheel (its headers ship there too), ``n`` times per call.

The C code evaluates the force in numpy's order: the rotation of the feet as
``feet @ R`` (OpenBLAS's kernel on an FMA machine: ``fma(y, -s, x c)``), the
sum of the moments pairwise like ``numpy.sum`` and the sum of the forces row by
row; compiled with ``-ffp-contract=off``. On this machine both paths give the
same trajectory bit for bit (``tests/test_simulate.py`` checks to 1e-12); where
BLAS rounds differently they agree to rounding.

``touching`` answers :meth:`.trial.Simulator._touching` (which fences the part
touches) from ``mjData.contact`` in C, where numpy on a handful of contacts
cost as much as ten steps. ``chunks`` goes one further: it steps chunk after
chunk and does the bookkeeping of :meth:`.trial.Simulator.run` itself (the
edge flush on each straight fence touched, the last touch) for as long as a
chunk can only end in the loop's ``continue`` -- the part inside the belt,
not slow on the ground within a touch (no jam), not at rest clear of the
frame. Any other chunk, and any comparison within 1e-9 of its threshold (C's
``hypot`` and Python's may differ in the last bit), goes back to the Python
loop unbooked, which then treats it exactly as before; so the records stay the
same bit for bit (``tests/test_simulate_speed.py``).

Before every chunk, ``chunks`` also parks the contact pairs of walls the part
cannot reach within it (``park_far_pairs``): MuJoCo tests a pair's bounding
spheres only, and a fence or side wall is long, so every step ran the
narrow phase of the prism against all of them (some 2.6 of 12 microseconds a
step). A pair is parked only while the part stands off the wall's footprint by
its own radius, a quarter of it and four chunks of its speed; such a pair
gives no contact, so nothing else changes.

The source is compiled once with ``cc`` into the cache of
:func:`feeder_opt.search.kernel.load_library` (the hash covers the source, the
``mujoco`` version and the library's path). Without a compiler, or with
``FEEDER_OPT_KERNEL=numpy``, the Python loop of :mod:`.floor` runs instead.
"""

from __future__ import annotations

import os

__all__ = ["compiled", "C_SOURCE", "MAX_FEET_C", "MAX_FENCES_C"]

C_SOURCE = r"""
/* feeder-opt floor friction: FloorFriction.force + mj_step, n times (see floorkernel.py). */
#include <math.h>
#include <mujoco/mujoco.h>

#define MAXF 64

static double pairwise(const double *a, int n)  /* numpy's pairwise_sum below its block size */
{
    double res = 0.0, r[8];
    int i, j;
    if (n < 8) {
        for (i = 0; i < n; i++) res += a[i];
        return res;
    }
    for (j = 0; j < 8; j++) r[j] = a[j];
    for (i = 8; i < n - (n % 8); i += 8)
        for (j = 0; j < 8; j++) r[j] += a[i + j];
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; i++) res += a[i];
    return res;
}

static int on_floor(const mjData *d, int floor)  /* floor < 0: the planar model, always on the belt */
{
    if (floor < 0) return 1;
    for (int i = 0; i < d->ncon; i++)
        if (d->contact[i].geom[0] == floor || d->contact[i].geom[1] == floor) return 1;
    return 0;
}

/* n steps; k = mu m g / nfeet; feet (nfeet, 2) body frame, metres. Returns the steps taken. */
static int steps(const mjModel *m, mjData *d, int n, int body, int floor, int q, int v,
                 int nfeet, const double *feet, double k, double eps)
{
    double rx[MAXF], ry[MAXF], fx[MAXF], fy[MAXF], tq[MAXF];
    double *xfrc = d->xfrc_applied + 6 * body;
    if (nfeet > MAXF) return 0;
    for (int step = 0; step < n; step++) {
        double Fx = 0.0, Fy = 0.0, T = 0.0;
        if (nfeet > 0 && on_floor(d, floor)) {
            double th = d->qpos[q + 3], c = cos(th), s = sin(th), w = d->qvel[v + 3];
            double vx0 = d->qvel[v], vy0 = d->qvel[v + 1];
            for (int i = 0; i < nfeet; i++) {
                double px = feet[2 * i], py = feet[2 * i + 1];
                rx[i] = fma(py, -s, px * c);
                ry[i] = fma(py, c, px * s);
                double vx = vx0 + w * (-ry[i]), vy = vy0 + w * rx[i];
                double sp = hypot(vx, vy);
                sp = sp < eps ? eps : sp;
                fx[i] = (-k * vx) / sp;
                fy[i] = (-k * vy) / sp;
            }
            Fx = fx[0]; Fy = fy[0];
            for (int i = 1; i < nfeet; i++) { Fx += fx[i]; Fy += fy[i]; }
            for (int i = 0; i < nfeet; i++) { double a = rx[i] * fy[i], b = ry[i] * fx[i]; tq[i] = a - b; }
            T = pairwise(tq, nfeet);
        }
        xfrc[0] = Fx; xfrc[1] = Fy; xfrc[5] = T;
        mj_step(m, d);
    }
    return n;
}

/* MuJoCo's profiling timers cost two clock reads per timer and a call into the Python bindings'
   clock (set at import): about a seventh of a step here. Off while these loops run, then back. */
int floor_steps(const mjModel *m, mjData *d, int n, int body, int floor, int q, int v,
                int nfeet, const double *feet, double k, double eps)
{
    mjfTime timer = mjcb_time;
    mjcb_time = 0;
    int done = steps(m, d, n, body, floor, q, v, nfeet, feet, k, eps);
    mjcb_time = timer;
    return done;
}

/* Simulator._touching: bit f of out[0] when fence f touches the prism, of out[1] when one of its
   straight pieces does; returns whether any frame geom (fence or wall, seg_of >= -1) touches it.
   straight[g]: 1 a straight piece, 0 a tail piece, 2 a fence with its tail, straight where the
   contact lies along line[5 g ..] = (x0, y0, tx, ty, length) within length (frame moved by shift). */
int touching(const mjData *d, int prism, const int *seg_of, const int *straight, const double *line,
             double shift, long long *out)
{
    int any = 0;
    out[0] = out[1] = 0;
    for (int i = 0; i < d->ncon; i++) {
        const int *g = d->contact[i].geom;
        int other = g[0] == prism ? g[1] : (g[1] == prism ? g[0] : -1);
        if (other < 0) continue;
        int f = seg_of[other];
        if (f >= -1) any = 1;
        if (f >= 0) {
            out[0] |= 1LL << f;
            int on = straight[other] == 1;
            if (straight[other] == 2) {
                const double *l = line + 5 * other, *p = d->contact[i].pos;
                on = (p[0] - l[0]) * l[2] + (p[1] - shift - l[1]) * l[3] <= l[4];
            }
            if (on) out[1] |= 1LL << f;
        }
    }
    return any;
}

/* ---- plain chunks: Simulator.run's per-chunk bookkeeping while nothing can end the trial ---- */

static double wrap360(double a) { double r = fmod(a, 360.0); if (r < 0) r += 360.0; return r >= 360.0 ? 0.0 : r; }
static int near(double a, double b) { return fabs(a - b) <= 1e-9 * fabs(b); }

/* The edge flush on fence angle gamma (Simulator._flush_edge): -1 none, -2 too close to call. */
static int flush_edge(double gamma, double theta, const double *eta, int neta, double flush)
{
    double base = 270.0 - gamma - theta, best = 0.0, second = 1e300;
    int j = -1;
    for (int e = 0; e < neta; e++) {
        double off = fabs(wrap360(base - eta[e] + 180.0) - 180.0);
        if (j < 0 || off < best) { second = j < 0 ? second : best; best = off; j = e; }
        else if (off < second) second = off;
    }
    if (j < 0) return -1;
    if (near(second, best) || near(best, flush)) return -2;
    return best < flush ? j : -1;
}

/* Far pairs: contact pair p is parked (its wall's geom replaced by parked, a geom MuJoCo's bounding spheres always
   reject) while the part, a disc of radius r about its centre, stands more than margin plus four
   chunks of its speed over the frame off the footprint of the pair's wall; otherwise it gets its wall
   back. The footprint is a convex polygon given as half-planes hp[3 k ..] = (nx, ny, c), n.x + c <= 0
   inside, in the frame at rest (shift 0); pk[4 p ..] = (wall geom, first half-plane, count, 1 when the
   wall is the pair's geom1, 2 when its geom2). A parked
   pair is one MuJoCo would have found apart, so the contacts, and the trial, are the same. */
void park_far_pairs(mjModel *m, const mjData *d, int q, int v, int belt_q, int belt_v, int steps, int npair,
                    int parked, const int *pk, const double *hp, double r, double margin)
{
    double x = d->qpos[q], y = d->qpos[q + 1] - d->qpos[belt_q];
    double speed = hypot(d->qvel[v], d->qvel[v + 1] - d->qvel[belt_v]) + fabs(d->qvel[v + 3]) * r;
    double reach = r + margin + 4.0 * steps * m->opt.timestep * speed;
    for (int p = 0; p < npair; p++) {
        const int *k4 = pk + 4 * p;
        const double *h = hp + 3 * k4[1];
        double out = -1e300;
        for (int k = 0; k < k4[2]; k++) {
            double e = h[3 * k] * x + h[3 * k + 1] * y + h[3 * k + 2];
            out = e > out ? e : out;
        }
        (k4[3] == 1 ? m->pair_geom1 : m->pair_geom2)[p] = out > reach ? parked : k4[0];
    }
}

/* ip: body floor q v nfeet prism nfence neta belt_v chunk belt_q npair parked; dp: k eps belt_speed time_limit
   xlo xhi zlo touch_s jam_speed rest_speed rest_spin flush_deg r margin (park_far_pairs; npair 0: none).
   st: last_touch, last_fence, plain chunks (out).
   Steps chunk after chunk; a chunk whose outcome Python's loop would take as "continue" is booked here
   (edges, last touch); any other chunk is left to Python (returns 1, the chunk stepped, nothing booked).
   Returns 0 at the time limit, 2 after max_chunks. */
static int plain_chunks(mjModel *m, mjData *d, const int *ip, const double *dp, const int *seg_of,
                        const int *straight, const double *line, const double *gamma, const double *eta,
                        const double *feet, long long *edges, double *st, const int *pk, const double *hp,
                        int max_chunks)
{
    int q = ip[2], v = ip[3], prism = ip[5], nfence = ip[6], neta = ip[7], belt_v = ip[8], chunk = ip[9];
    double vb = dp[2];
    long long masks[2], tmp[64];
    st[2] = 0;
    for (int c = 0; c < max_chunks; c++) {
        if (!(d->time < dp[3])) return 0;
        park_far_pairs(m, d, q, v, ip[10], belt_v, chunk, ip[11], ip[12], pk, hp, dp[12], dp[13]);
        steps(m, d, chunk, ip[0], ip[1], q, v, ip[4], feet, dp[0], dp[1]);
        d->qvel[belt_v] = vb;
        double x = d->qpos[q], z = d->qpos[q + 2];
        if (!(dp[4] < x && x < dp[5]) || z < dp[6]) return 1;
        int any = touching(d, prism, seg_of, straight, line, d->qpos[ip[10]], masks);
        double theta = wrap360(d->qpos[q + 3] * (180.0 / 3.14159265358979323846));
        for (int i = 0; i < nfence; i++) {
            tmp[i] = edges[i];
            if (masks[1] >> i & 1) {
                int j = flush_edge(gamma[i], theta, eta, neta, dp[11]);
                if (j == -2) return 1;
                if (j >= 0) tmp[i] = j;
            }
        }
        double vx = d->qvel[v], vy = d->qvel[v + 1], spin = d->qvel[v + 3], lt = st[0], lf = st[1];
        if (masks[0]) {
            lt = d->time;
            for (int i = nfence - 1; i >= 0; i--) if (masks[0] >> i & 1) { lf = i; break; }
        }
        if (d->time - lt < dp[7]) {
            double g = hypot(vx, vy - vb);
            if (near(g, dp[8]) || g < dp[8]) return 1;  /* maybe jammed */
        }
        if (!any) {
            double sp = hypot(vx, vy);
            if (near(sp, dp[9]) || !(sp > dp[9] || fabs(spin) > dp[10])) return 1;  /* maybe at rest */
        }
        for (int i = 0; i < nfence; i++) edges[i] = tmp[i];
        st[0] = lt; st[1] = lf; st[2] += 1;
    }
    return 2;
}

int chunks(mjModel *m, mjData *d, const int *ip, const double *dp, const int *seg_of,
           const int *straight, const double *line, const double *gamma, const double *eta,
           const double *feet, long long *edges, double *st, const int *pk, const double *hp, int max_chunks)
{
    mjfTime timer = mjcb_time;  /* as in floor_steps */
    mjcb_time = 0;
    int code = plain_chunks(m, d, ip, dp, seg_of, straight, line, gamma, eta, feet, edges, st, pk, hp, max_chunks);
    mjcb_time = timer;
    return code;
}
"""

_CFLAGS = ("-O2", "-shared", "-fPIC", "-ffp-contract=off", "-fexceptions")
MAX_FEET_C = 64  # MAXF in the source
MAX_FENCES_C = 63  # bits of the masks of ``touching``
_lib = None


def _mujoco_paths() -> tuple[str, str, str] | None:
    """``(include dir, libmujoco path, version)`` of the installed wheel, or None."""
    import mujoco

    root = os.path.dirname(mujoco.__file__)
    libs = sorted(f for f in os.listdir(root) if f.startswith("libmujoco.so"))
    inc = os.path.join(root, "include")
    if not libs or not os.path.isfile(os.path.join(inc, "mujoco", "mujoco.h")):
        return None
    return inc, os.path.join(root, libs[-1]), mujoco.__version__


def _library():
    """The compiled library with ``argtypes`` set, or None (cached; honours ``FEEDER_OPT_KERNEL``)."""
    global _lib
    if os.environ.get("FEEDER_OPT_KERNEL", "") == "numpy":  # read on every call: a benchmark can switch
        return None
    if _lib is None:
        _lib = False
        paths = _mujoco_paths()
        if paths is not None:
            import ctypes

            from ..search.kernel import load_library

            inc, lib_path, version = paths
            source = f"/* mujoco {version} */\n" + C_SOURCE
            lib = load_library("floor-kernel", source, _CFLAGS + (f"-I{inc}",),
                               (lib_path, f"-Wl,-rpath,{os.path.dirname(lib_path)}", "-lm"))
            if lib is not None:
                ptr, i32 = ctypes.c_void_p, ctypes.c_int
                lib.floor_steps.restype = lib.touching.restype = i32
                lib.floor_steps.argtypes = [ptr, ptr] + [i32] * 6 + [ptr, ctypes.c_double, ctypes.c_double]
                lib.touching.argtypes = [ptr, i32, ptr, ptr, ptr, ctypes.c_double, ptr]
                lib.chunks.restype = i32
                lib.chunks.argtypes = [ptr] * 14 + [i32]
                lib.park_far_pairs.restype = None
                lib.park_far_pairs.argtypes = [ptr, ptr] + [i32] * 7 + [ptr, ptr, ctypes.c_double, ctypes.c_double]
                _lib = lib
    return _lib or None


def compiled(name: str):
    """One compiled function of the C source, as a :mod:`ctypes` function, or None (Python's loop then).

    Parameters
    ----------
    name : {"floor_steps", "touching", "chunks", "park_far_pairs"}
        ``floor_steps(model_ptr, data_ptr, n, body, floor_geom, q, v, n_feet, feet_ptr, k, eps)``
        with ``k = mu m g / n_feet``; ``touching(data_ptr, prism_geom, seg_of_ptr, straight_ptr,
        line_ptr, shift, out_ptr)`` (``int32`` arrays and ``float64[5]`` rows per geom, the frame's
        shift, ``int64[2]`` out); ``chunks`` and ``park_far_pairs`` as their comments say.

    Returns
    -------
    ctypes function or None
        None without a C compiler, without the wheel's headers or with ``FEEDER_OPT_KERNEL=numpy``.
    """
    lib = _library()
    return None if lib is None else getattr(lib, name)
