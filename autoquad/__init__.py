"""autoquad: conforming all-quadrilateral meshes of polygons, quad4 to quad25.

    >>> import autoquad
    >>> m = autoquad.mesh("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", kind="quad9", divisions=2)
    >>> m.kind, m.cells.shape[1]
    ('quad9', 9)
"""

from . import errors, io
from .api import Plan, coarse_mesh, mesh, plan
from .batch import mesh_many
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
from .report import write_report
from .upgrade import upgrade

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
