"""Panel meshes of the hulls, and the symmetric meshes that halve or quarter the BEM work.

Boxes and vertical cylinders are panelled here so that their panel edges fall on the hull's
own planes of symmetry (even counts across them): the wetted mesh of a symmetric arrangement of
hulls is then exactly symmetric, and its half (or quarter) can be handed to Capytaine as a
:class:`capytaine.ReflectionSymmetricMesh`. Normals point out of the hull, into the fluid.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..case import BodySpec
from ..errors import CaseError, KeyedError

log = logging.getLogger(__name__)

BOX_FACES = ("bottom", "fore", "aft", "port", "starboard")


@dataclass(frozen=True)
class PanelMesh:
    """A plain panel mesh: vertices (nv, 3) [m] and quadrilateral faces (nf, 4) (a triangle
    repeats its last vertex). Normals follow the right-hand rule on the vertex order."""

    vertices: np.ndarray
    faces: np.ndarray

    @property
    def corners(self) -> np.ndarray:
        """Face corners (nf, 4, 3) [m]."""
        return self.vertices[self.faces]

    @property
    def centers(self) -> np.ndarray:
        """Face centroids (nf, 3) [m] (area-weighted over the two triangles)."""
        tri_a, tri_b = _triangles(self.corners)
        area_a, area_b = _tri_area(tri_a), _tri_area(tri_b)
        ca, cb = tri_a.mean(axis=1), tri_b.mean(axis=1)
        total = area_a + area_b
        return (ca * area_a[:, None] + cb * area_b[:, None]) / total[:, None]

    def translated(self, shift: ArrayLike) -> PanelMesh:
        """The mesh moved by ``shift`` [m]."""
        return PanelMesh(self.vertices + np.asarray(shift, dtype=float), self.faces)

    def join(self, other: PanelMesh) -> PanelMesh:
        """The two meshes as one (faces of ``self`` first)."""
        return PanelMesh(np.vstack([self.vertices, other.vertices]),
                         np.vstack([self.faces, other.faces + len(self.vertices)]))

    def subset(self, mask: np.ndarray) -> PanelMesh:
        """The faces where ``mask`` is true."""
        return PanelMesh(self.vertices, self.faces[mask])

    def to_capytaine(self, name: str | None = None):
        """A :class:`capytaine.Mesh` of the same faces, in the same order."""
        import capytaine as cpt

        return cpt.Mesh(self.vertices, self.faces, name=name)


def _triangles(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return corners[:, [0, 1, 2]], corners[:, [0, 2, 3]]


def _tri_area(tri: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def _divisions(length: float, panel_size: float, even: bool) -> int:
    n = max(1, int(np.ceil(length / panel_size - 1e-9)))
    if even and n % 2:
        n += 1
    return n


def spacing(n: int, grading: str = "uniform") -> np.ndarray:
    """n + 1 nodes on [0, 1]: ``"uniform"``, or ``"cosine"`` (both ends fine,
    (1 - cos(pi k / n)) / 2: the end panels pi^2 / (4 n^2) of the side against 1 / n)."""
    if grading == "uniform":
        return np.linspace(0.0, 1.0, n + 1)
    if grading == "cosine":
        return 0.5 * (1.0 - np.cos(np.pi * np.arange(n + 1) / n))
    raise ValueError(f"grading must be 'uniform' or 'cosine' (got {grading!r})")


def _grid(origin: np.ndarray, u: np.ndarray, v: np.ndarray, nu: int, nv: int, grading: str = "uniform") -> PanelMesh:
    """Quads over the parallelogram origin + s u + t v, s, t in [0, 1] (nodes by
    :func:`spacing`); normal along u x v."""
    s = spacing(nu, grading)
    t = spacing(nv, grading)
    S, T = np.meshgrid(s, t, indexing="ij")
    verts = origin + S[..., None] * u + T[..., None] * v
    verts = verts.reshape(-1, 3)
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    faces = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], axis=-1).reshape(-1, 4)
    return PanelMesh(verts, faces)


def box_mesh(*, length: float, beam: float, draft: float, panel_size: float,
             omit: tuple[str, ...] = (), grading: str = "uniform") -> PanelMesh:
    """Wetted surface of a box, hull frame (origin at the waterline centre), normals outward.

    Parameters
    ----------
    length, beam, draft : float
        [m].
    panel_size : float
        Largest panel side [m]; counts across the mid planes are made even.
    omit : tuple of str
        Faces left out (``"fore"`` is x = +L/2, ``"aft"`` x = -L/2, ``"port"`` y = +B/2,
        ``"starboard"`` y = -B/2), e.g. the cut face of a barge half.
    grading : str
        ``"uniform"`` panels, or ``"cosine"``: the same counts with the nodes of every side by
        :func:`spacing` (fine at the bilges, the corners and the waterline, which the pressure
        integration's drift needs; ``panel_size`` is then the mean side, the largest about
        pi / 2 times it). The faces stay symmetric about the mid planes.
    """
    nx = _divisions(length, panel_size, even=True)
    ny = _divisions(beam, panel_size, even=True)
    nz = _divisions(draft, panel_size, even=False)
    a, b, t = length / 2, beam / 2, draft
    ex, ey, ez = np.eye(3)
    parts = {
        # each grid's u x v points out of the box
        "bottom": _grid(np.array([-a, -b, -t]), ey * beam, ex * length, ny, nx, grading),
        "fore": _grid(np.array([a, -b, -t]), ey * beam, ez * t, ny, nz, grading),
        "aft": _grid(np.array([-a, -b, -t]), ez * t, ey * beam, nz, ny, grading),
        "port": _grid(np.array([-a, b, -t]), ez * t, ex * length, nz, nx, grading),
        "starboard": _grid(np.array([-a, -b, -t]), ex * length, ez * t, nx, nz, grading),
    }
    mesh: PanelMesh | None = None
    for name in BOX_FACES:
        if name in omit:
            continue
        mesh = parts[name] if mesh is None else mesh.join(parts[name])
    if mesh is None:
        raise ValueError("a box hull needs at least one face")
    return mesh


def cylinder_mesh(*, radius: float, draft: float, panel_size: float, grading: str = "uniform") -> PanelMesh:
    """Wetted surface of a vertical circular cylinder, axis along z through the origin.

    The number of sectors is a multiple of 4 with vertices at 0, 90, 180 and 270 deg, so the
    mesh is symmetric about both vertical planes of the hull frame. ``grading = "cosine"``
    keeps the counts and spaces the side's rows by :func:`spacing` (fine at the bilge and the
    waterline) and the bottom's rings as radius sin(pi k / (2 nr)) (fine at the bilge).
    """
    n_theta = max(8, 4 * int(np.ceil(2 * np.pi * radius / panel_size / 4 - 1e-9)))
    nz = _divisions(draft, panel_size, even=False)
    nr = max(1, int(np.ceil(radius / panel_size - 1e-9)))
    theta = np.linspace(0.0, 2 * np.pi, n_theta + 1)[:-1]
    z = np.linspace(-draft, 0.0, nz + 1) if grading == "uniform" else -draft + draft * spacing(nz, grading)
    ring = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=-1) * radius
    verts = [ring + np.array([0.0, 0.0, zz]) for zz in z]
    side_v = np.concatenate(verts)
    faces = []
    for k in range(nz):
        for j in range(n_theta):
            j2 = (j + 1) % n_theta
            # counter-clockwise seen from outside: (j, k) -> (j2, k) -> (j2, k+1) -> (j, k+1)
            faces.append([k * n_theta + j, k * n_theta + j2, (k + 1) * n_theta + j2, (k + 1) * n_theta + j])
    side = PanelMesh(side_v, np.array(faces))
    # bottom: rings of quads, triangles at the centre, normal -z
    radii = (radius * np.sin(0.5 * np.pi * np.arange(nr + 1) / nr) if grading == "cosine"
             else np.linspace(0.0, radius, nr + 1))
    bverts = [np.array([[0.0, 0.0, -draft]])]
    for r in radii[1:]:
        bverts.append(np.stack([np.cos(theta) * r, np.sin(theta) * r, np.full_like(theta, -draft)], axis=-1))
    bv = np.concatenate(bverts)
    bfaces = []
    for j in range(n_theta):
        j2 = (j + 1) % n_theta
        bfaces.append([0, 1 + j2, 1 + j, 1 + j])  # seen from below: clockwise in x-y -> normal -z
    for i in range(1, nr):
        o_in, o_out = 1 + (i - 1) * n_theta, 1 + i * n_theta
        for j in range(n_theta):
            j2 = (j + 1) % n_theta
            bfaces.append([o_in + j, o_in + j2, o_out + j2, o_out + j])  # normal -z
    bottom = PanelMesh(bv, np.array(bfaces))
    return side.join(bottom)


def lid_mesh_for(body: BodySpec, *, panel_size: float, z: float) -> PanelMesh | None:
    """An interior free-surface lid at elevation ``z`` [m] (<= 0) in the hull frame, normals down.

    Box and cylinder hulls only; a mesh hull gets no lid (logged).
    """
    hull = body.hull
    if hull.kind == "box":
        if -z >= hull.draft:
            raise CaseError("", "mesh.lid_z", f"must lie above the keel of {body.name!r}", z)
        nx = _divisions(hull.length, panel_size, even=True)
        ny = _divisions(hull.beam, panel_size, even=True)
        a, b = hull.length / 2, hull.beam / 2
        # u x v = ex x ey... choose u = ex L, v = ey B gives +z; swap for -z (normal pointing down)
        return _grid(np.array([-a, -b, z]), np.eye(3)[1] * hull.beam, np.eye(3)[0] * hull.length, ny, nx)
    if hull.kind == "cylinder":
        disk = cylinder_mesh(radius=hull.radius, draft=1.0, panel_size=panel_size)
        # the bottom disk of a unit-draft cylinder, lifted to z
        centers = disk.centers
        bottom = disk.subset(np.isclose(centers[:, 2], -1.0))
        return bottom.translated([0.0, 0.0, z + 1.0])
    log.info("no irregular-frequency lid for mesh hull %r", body.name)
    return None


def hull_mesh(body: BodySpec, *, panel_size: float, grading: str = "uniform") -> PanelMesh:
    """The wetted mesh of a body's hull in the global frame.

    Parameters
    ----------
    body : BodySpec
    panel_size : float
        Largest panel side [m].
    grading : str
        ``"uniform"`` or ``"cosine"`` (:func:`spacing`), for box and cylinder hulls; a mesh
        file's panels are its own (the case reader refuses ``[mesh] grading`` with one).
    """
    hull = body.hull
    if hull.kind == "box":
        mesh = box_mesh(length=hull.length, beam=hull.beam, draft=hull.draft,
                        panel_size=panel_size, omit=hull.omit_faces, grading=grading)
    elif hull.kind == "cylinder":
        mesh = cylinder_mesh(radius=hull.radius, draft=hull.draft, panel_size=panel_size, grading=grading)
    else:
        mesh = _load_mesh_file(body)
    return mesh.translated(body.position)


def load_mesh_file(file: str | Path, file_format: str | None = None) -> PanelMesh:
    """A mesh file as Capytaine loads it (STL, OBJ, ... through meshio), clipped to its
    immersed part z <= 0 of the file's own frame, as one plain mesh.

    A file with symmetry information (a GDF with ISX/ISY, a Nemoh mesh) loads as Capytaine's
    ``ReflectionSymmetricMesh``; it is merged into the whole mesh first (the symmetric mesh's
    ``faces`` number each half's vertices from 0).

    Raises
    ------
    Exception
        Whatever Capytaine (or meshio) raises on a file it cannot read.
    """
    import warnings

    import capytaine as cpt

    with warnings.catch_warnings():
        # meshio's binary/ASCII test of an STL file overflows a 32-bit integer on ASCII files
        warnings.filterwarnings("ignore", message="overflow encountered", category=RuntimeWarning)
        mesh = cpt.load_mesh(str(file), file_format=file_format)
    mesh = mesh.merged().immersed_part()
    faces = np.array([f if len(f) == 4 else [*f, f[-1]] for f in mesh.faces], dtype=int).reshape(-1, 4)
    return PanelMesh(np.asarray(mesh.vertices, dtype=float), faces)


def _load_mesh_file(body: BodySpec) -> PanelMesh:
    hull = body.hull
    if hull.file is None:
        raise KeyedError("hull.file", f"body {body.name!r}: a mesh hull needs its mesh file")
    try:
        return load_mesh_file(hull.file, hull.file_format)
    except Exception as exc:  # capytaine raises many kinds; the user needs the file name
        raise CaseError(str(hull.file), "hull.file", f"Capytaine cannot load this mesh: {exc}") from None


def mirror(points: np.ndarray, plane: str) -> np.ndarray:
    """Points reflected through the global plane ``"xOz"`` (y -> -y) or ``"yOz"`` (x -> -x)."""
    out = np.array(points, dtype=float, copy=True)
    out[..., 1 if plane == "xOz" else 0] *= -1
    return out


def symmetric_half(mesh: PanelMesh, plane: str, *, tol: float = 1e-6) -> PanelMesh | None:
    """The faces on the positive side of ``plane`` if they mirror onto the others exactly.

    Returns ``None`` when the mesh is not symmetric about the plane (or a face straddles it).
    """
    axis = 1 if plane == "xOz" else 0
    centers = mesh.centers
    pos = centers[:, axis] > tol
    neg = centers[:, axis] < -tol
    if not np.all(pos | neg) or pos.sum() != neg.sum():
        return None
    from scipy.spatial import cKDTree

    tree = cKDTree(centers[neg])
    dist, _ = tree.query(mirror(centers[pos], plane))
    scale = max(1.0, float(np.abs(mesh.vertices).max()))
    if np.max(dist, initial=0.0) > tol * scale:
        return None
    return mesh.subset(pos)


def owner_of_faces(face_centers: np.ndarray, labelled: list[tuple[int, PanelMesh]]) -> np.ndarray:
    """Index of the body each face belongs to, matched by face centre to labelled meshes."""
    centers = np.concatenate([m.centers for _, m in labelled])
    labels = np.concatenate([np.full(len(m.faces), i) for i, m in labelled])
    from scipy.spatial import cKDTree

    dist, idx = cKDTree(centers).query(face_centers)
    scale = max(1.0, float(np.abs(centers).max()))
    if np.max(dist, initial=0.0) > 1e-6 * scale:
        raise RuntimeError("symmetric mesh faces do not match the hull meshes")
    return labels[idx]
