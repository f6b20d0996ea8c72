"""Triangle meshes of the signer's body, generated in memory from its dimensions.

Three shapes cover what capsules and ellipsoids cannot:

- :func:`tapered_capsule`: the convex hull of two spheres of different radii, a limb
  segment that narrows from one joint to the next (thigh to knee, forearm to wrist);
- :func:`loft`: a closed surface through horizontal super-elliptic cross-sections, a
  trunk that is broad at the hips, narrow at the waist, deep at the chest and rounded
  over the shoulders; front and back have their own depths (a flat back, a chest in front);
- :func:`rounded_hull`: the convex hull of spheres, a palm with a flat face and
  rounded edges.

Meshes are built with numpy and :mod:`trimesh` (convex hulls, outward winding) and
added to a :class:`mujoco.MjSpec` by :func:`add_mesh_geom`; nothing is read from disk.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

__all__ = ["Section", "tapered_capsule", "loft", "rounded_hull", "add_mesh_geom"]


def _sphere_points(centre: ArrayLike, radius_m: float, n_around: int) -> NDArray[np.float64]:
    """Points on a sphere: ``n_around`` longitudes x ``n_around // 2`` latitudes and the poles."""
    lat = np.linspace(0, np.pi, n_around // 2 + 1)[1:-1]
    lon = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    pts = np.column_stack([np.sin(la).ravel() * np.cos(lo).ravel(),
                           np.sin(la).ravel() * np.sin(lo).ravel(), np.cos(la).ravel()])
    pts = np.vstack([pts, [[0, 0, 1], [0, 0, -1]]])
    return np.asarray(centre, np.float64) + radius_m * pts


def rounded_hull(centres: ArrayLike, radii_m: ArrayLike, *, n_around: int = 16) -> trimesh.Trimesh:
    """The convex hull of spheres (centres (N, 3), radii (N,) or one radius), in metres."""
    centres = np.atleast_2d(np.asarray(centres, np.float64))
    radii = np.broadcast_to(np.asarray(radii_m, np.float64), len(centres))
    pts = np.vstack([_sphere_points(c, r, n_around) for c, r in zip(centres, radii)])
    return trimesh.convex.convex_hull(pts)


def tapered_capsule(start: ArrayLike, end: ArrayLike, radius_start_m: float, radius_end_m: float,
                    *, n_around: int = 16) -> trimesh.Trimesh:
    """A capsule whose radius goes linearly from ``radius_start_m`` to ``radius_end_m``."""
    return rounded_hull([start, end], [radius_start_m, radius_end_m], n_around=n_around)


@dataclass(frozen=True, slots=True)
class Section:
    """A horizontal cross-section of a :func:`loft`, in the body frame (x forward, y left).

    At height ``z_m`` the outline is the super-ellipse ``|x/d|^p + |y/w|^p = 1`` around
    ``(x_m, 0)``, with ``w = half_width_m`` and ``d = front_m`` in front (x > x_m) or
    ``back_m`` behind; ``p = exponent`` (2: an ellipse, larger: squarer).
    """

    z_m: float
    half_width_m: float
    front_m: float
    back_m: float
    x_m: float = 0.0
    exponent: float = 2.5


def _outline(s: Section, n_around: int) -> NDArray[np.float64]:
    t = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    c, si = np.cos(t), np.sin(t)
    e = 2.0 / s.exponent
    x = np.sign(c) * np.abs(c) ** e * np.where(c >= 0, s.front_m, s.back_m)
    y = np.sign(si) * np.abs(si) ** e * s.half_width_m
    return np.column_stack([s.x_m + x, y, np.full(n_around, s.z_m)])


def loft(sections: Sequence[Section], *, n_around: int = 32) -> trimesh.Trimesh:
    """A closed surface through ``sections`` (bottom to top), capped flat at both ends."""
    if len(sections) < 2 or any(b.z_m <= a.z_m for a, b in zip(sections, sections[1:])):
        raise ValueError("a loft needs two or more sections with increasing z_m")
    rings = np.vstack([_outline(s, n_around) for s in sections])
    n_rings = len(sections)
    bottom = rings[:n_around].mean(axis=0)
    top = rings[-n_around:].mean(axis=0)
    verts = np.vstack([rings, bottom, top])
    k = np.arange(n_around)
    faces = []
    for r in range(n_rings - 1):            # quads between ring r and r + 1, as two triangles
        a, b = r * n_around + k, r * n_around + (k + 1) % n_around
        c, d = a + n_around, b + n_around
        faces += [np.column_stack([a, b, d]), np.column_stack([a, d, c])]
    i_bottom, i_top = len(verts) - 2, len(verts) - 1
    last = (n_rings - 1) * n_around
    faces += [np.column_stack([np.full(n_around, i_bottom), (k + 1) % n_around, k]),
              np.column_stack([np.full(n_around, i_top), last + k, last + (k + 1) % n_around])]
    mesh = trimesh.Trimesh(verts, np.vstack(faces), process=True)
    mesh.fix_normals()
    return mesh


def add_mesh_geom(spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, mesh: trimesh.Trimesh,
                  rgba: Sequence[float], group: int) -> None:
    """Add ``mesh`` (vertices in ``body``'s frame) as a visual-only geom named ``name``."""
    spec.add_mesh(name=name, uservert=np.asarray(mesh.vertices, np.float64).ravel().tolist(),
                  userface=np.asarray(mesh.faces, np.int32).ravel().tolist())
    body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, group=group,
                  contype=0, conaffinity=0, rgba=list(rgba))
