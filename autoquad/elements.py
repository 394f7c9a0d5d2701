"""Node layouts and shape functions of every quadrilateral kind autoquad makes.

Reference square [-1, 1]^2, corners counter-clockwise 0 (-1,-1), 1 (1,-1), 2 (1,1), 3 (-1,1).
Node order is Gmsh's (see ``shared/reference/elements.md``); quad17 is Gmsh's 16I plus the centre.
Edge k runs from corner k to corner k+1 and lists its nodes in that direction; interior nodes come
last, numbered recursively as an inner quad of order p-2 by the same rule.

    quad4     quad8     quad9     quad12        quad16        quad17            quad25
    3---2     3 6 2     3 6 2     3  9  8 2     3  9  8 2     3 12 11 10 2      3 12 11 10 2
    |   |     7   5     7 8 5    10       7    10 15 14 7    13          9     13 19 22 18 9
    0---1     0 4 1     0 4 1    11       6    11 12 13 6    14    16    8     14 23 24 21 8
                                  0  4  5 1     0  4  5 1    15          7     15 16 20 17 7
                                                              0  4  5  6 1      0  4  5  6 1

Every node sits on the lattice of its order p: ``ElementKind.lattice`` holds integer positions
(i, j) in 0..p, with xi = -1 + 2 i / p and eta = -1 + 2 j / p.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import OptionError

__all__ = ["ElementKind", "KINDS", "element", "kind_of_width", "sampled_det_j"]


def _boundary_lattice(p: int) -> list[tuple[int, int]]:
    """Lattice positions of the corners then the edge nodes of an order-p quad, Gmsh order."""
    corners = [(0, 0), (p, 0), (p, p), (0, p)]
    nodes = list(corners)
    for k in range(4):
        (i0, j0), (i1, j1) = corners[k], corners[(k + 1) % 4]
        nodes += [(i0 + (i1 - i0) * s // p, j0 + (j1 - j0) * s // p) for s in range(1, p)]
    return nodes


def _lagrange_lattice(p: int) -> list[tuple[int, int]]:
    """All (p+1)^2 lattice positions in Gmsh's recursive order."""
    if p == 0:
        return [(0, 0)]
    outer = _boundary_lattice(p)
    if p == 1:
        return outer
    inner = _lagrange_lattice(p - 2)
    return outer + [(i + 1, j + 1) for i, j in inner]


def _monomials(exponents: list[tuple[int, int]]) -> tuple[tuple[int, int], ...]:
    return tuple(sorted(set(exponents), key=lambda e: (e[0] + e[1], e[1])))


def _tensor(p: int):
    return _monomials([(a, b) for a in range(p + 1) for b in range(p + 1)])


def _complete(p: int, extra=()):
    return _monomials([(a, b) for a in range(p + 1) for b in range(p + 1 - a)] + list(extra))


@dataclass(frozen=True)
class ElementKind:
    """One quadrilateral kind: its name, order, node lattice and polynomial space.

    ``lattice`` (k, 2) int: node positions (i, j) on the order-``order`` lattice, Gmsh order.
    ``monomials``: exponents (a, b) of xi^a eta^b spanning the kind's shape functions.
    """

    name: str
    order: int
    family: str
    lattice: tuple[tuple[int, int], ...]
    monomials: tuple[tuple[int, int], ...]

    @property
    def n_nodes(self) -> int:
        return len(self.lattice)

    @cached_property
    def nodes(self) -> np.ndarray:
        """(k, 2) reference coordinates of the nodes in [-1, 1]^2."""
        return -1.0 + 2.0 * np.asarray(self.lattice, dtype=float) / self.order

    @cached_property
    def _coefficients(self) -> np.ndarray:
        """(k, k) inverse Vandermonde matrix: shape function b = sum_a phi_a C[a, b]."""
        return np.linalg.inv(self._basis(self.nodes))

    def _basis(self, xi: np.ndarray, dx: int = 0, dy: int = 0) -> np.ndarray:
        """(S, k) monomials (or their derivatives) evaluated at points xi (S, 2)."""
        xi = np.asarray(xi, dtype=float).reshape(-1, 2)
        exps = np.asarray(self.monomials)
        a, b = exps[:, 0], exps[:, 1]
        ca = np.ones_like(a, dtype=float)
        cb = np.ones_like(b, dtype=float)
        for _ in range(dx):
            ca, a = ca * a, a - 1
        for _ in range(dy):
            cb, b = cb * b, b - 1
        x = xi[:, :1] ** np.maximum(a, 0)
        y = xi[:, 1:] ** np.maximum(b, 0)
        return np.where((a >= 0) & (b >= 0), ca * cb * x * y, 0.0)

    def shape(self, xi) -> np.ndarray:
        """(S, k) shape functions at reference points xi (S, 2)."""
        return self._basis(xi) @ self._coefficients

    def shape_grad(self, xi) -> np.ndarray:
        """(S, k, 2) derivatives d N_b / d(xi, eta) at reference points xi (S, 2)."""
        c = self._coefficients
        return np.stack([self._basis(xi, 1, 0) @ c, self._basis(xi, 0, 1) @ c], axis=-1)

    @cached_property
    def edge_nodes(self) -> np.ndarray:
        """(4, p+1) local node ids along each edge k, from corner k to corner k+1."""
        p = self.order
        rows = []
        for k in range(4):
            inner = list(range(4 + k * (p - 1), 4 + (k + 1) * (p - 1)))
            rows.append([k, *inner, (k + 1) % 4])
        return np.asarray(rows, dtype=np.int64)


def _kind(name, order, family, lattice, monomials) -> ElementKind:
    return ElementKind(name, order, family, tuple(lattice), monomials)


KINDS: dict[str, ElementKind] = {
    k.name: k
    for k in [
        _kind("quad4", 1, "bilinear", _lagrange_lattice(1), _tensor(1)),
        _kind("quad8", 2, "serendipity", _boundary_lattice(2), _complete(2, [(2, 1), (1, 2)])),
        _kind("quad9", 2, "lagrange", _lagrange_lattice(2), _tensor(2)),
        _kind("quad12", 3, "serendipity", _boundary_lattice(3), _complete(3, [(3, 1), (1, 3)])),
        _kind("quad16", 3, "lagrange", _lagrange_lattice(3), _tensor(3)),
        _kind(
            "quad17",
            4,
            "complete lagrange",
            _boundary_lattice(4) + [(2, 2)],
            _complete(4, [(4, 1), (1, 4)]),
        ),
        _kind("quad25", 4, "lagrange", _lagrange_lattice(4), _tensor(4)),
    ]
}


def element(kind: str | ElementKind) -> ElementKind:
    """The ElementKind named ``kind`` (e.g. ``"quad9"``); raises OptionError for unknown names."""
    if isinstance(kind, ElementKind):
        return kind
    try:
        return KINDS[kind]
    except (KeyError, TypeError):
        raise OptionError(
            f"unknown element kind: expected one of {', '.join(KINDS)}, got {kind!r}"
        ) from None


def kind_of_width(width: int) -> str:
    """The kind whose cells have ``width`` nodes (4 -> quad4, ..., 25 -> quad25)."""
    for k in KINDS.values():
        if k.n_nodes == width:
            return k.name
    raise OptionError(
        "cannot infer the element kind: expected cells with one of "
        f"{sorted(k.n_nodes for k in KINDS.values())} nodes per row, got {width}"
    )


def _gauss_points(order: int) -> np.ndarray:
    """(S, 2) tensor Gauss-Legendre points with ``order + 1`` points per direction."""
    g, _ = np.polynomial.legendre.leggauss(order + 1)
    gx, gy = np.meshgrid(g, g, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


def sampled_det_j(points: np.ndarray, cells: np.ndarray, kind: str, chunk: int = 1 << 16):
    """det J of each element's own shape functions at its nodes and Gauss points.

    points (N, 2), cells (M, k) in Gmsh order of ``kind``. Returns (min (M,), max (M,)) of the
    signed det J (d(x, y) / d(xi, eta) on the reference square [-1, 1]^2) over the samples: the
    kind's nodes plus the (p+1) x (p+1) Gauss-Legendre points. Work is chunked over elements to
    bound memory.
    """
    kind_ = element(kind)
    xi = np.concatenate([kind_.nodes, _gauss_points(kind_.order)])
    grad = kind_.shape_grad(xi)  # (S, k, 2)
    g_xi, g_eta = grad[..., 0].T, grad[..., 1].T  # (k, S)
    m = len(cells)
    low, high = np.empty(m), np.empty(m)
    for start in range(0, m, chunk):  # a bounded number of blocks, each vectorised
        nodes = points[cells[start : start + chunk]]  # (C, k, 2)
        x, y = nodes[..., 0], nodes[..., 1]
        det = (x @ g_xi) * (y @ g_eta) - (x @ g_eta) * (y @ g_xi)  # (C, S)
        low[start : start + chunk] = det.min(axis=1)
        high[start : start + chunk] = det.max(axis=1)
    return low, high
