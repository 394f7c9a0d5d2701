"""autoquad: conforming all-quadrilateral meshes of polygons, quad4 to quad25.

    >>> import autoquad
    >>> m = autoquad.mesh("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", kind="quad9", divisions=2)
    >>> m.kind, m.cells.shape[1]
    ('quad9', 9)
"""

from . import errors
from .api import Plan, coarse_mesh, mesh, plan
from .check import check
from .elements import KINDS, element
from .errors import AutoquadError
from .frames import to_geodataframe
from .front import manual
from .geometry import Domain, as_domain
from .mesh import Mesh
from .plot import plot
from .quality import Quality, quality
from .refine import align, refine
from .upgrade import upgrade

# Loaded on first use, so that ``import autoquad`` costs little more than its core dependencies.
# (``plot`` and ``quality`` share their module's name, so they load above: matplotlib itself
# loads inside autoquad.plot's functions.)
_LAZY = {"io": ("io", None), "mesh_many": ("batch", "mesh_many"), "write_report": ("report", "write_report")}


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'autoquad' has no attribute {name!r}")
    import importlib

    module, attr = _LAZY[name]
    value = importlib.import_module(f".{module}", __name__)
    value = value if attr is None else getattr(value, attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"

__all__ = [
    "AutoquadError",
    "Domain",
    "KINDS",
    "Mesh",
    "Plan",
    "Quality",
    "align",
    "as_domain",
    "check",
    "coarse_mesh",
    "element",
    "errors",
    "io",
    "manual",
    "mesh",
    "mesh_many",
    "plot",
    "plan",
    "quality",
    "refine",
    "to_geodataframe",
    "upgrade",
    "write_report",
]
