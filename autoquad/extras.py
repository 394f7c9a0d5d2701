"""Optional dependencies, imported on first use; a missing one is a DependencyError naming its extra.

    module     pip package    extra     used by
    meshio     meshio         meshio    Mesh.to_meshio, reading .vtu / .xdmf
    skfem      scikit-fem     fem       Mesh.to_skfem
    pyvista    pyvista        viz       Mesh.to_pyvista
    pyproj     pyproj         geo       coordinate reference systems
    geopandas  geopandas      geo       GeoDataFrames in and out
    networkx   networkx       drawings  .dxf / .svg outlines (trimesh's loop finding)
    svg.path   svg.path       drawings  .svg paths (trimesh's SVG loader)
    lxml       lxml           drawings  .svg parsing (trimesh's SVG loader)
"""

from __future__ import annotations

import importlib

from .errors import DependencyError

__all__ = ["EXTRAS", "require"]

#: module -> (pip package, autoquad extra that installs it)
EXTRAS = {
    "meshio": ("meshio", "meshio"),
    "skfem": ("scikit-fem", "fem"),
    "pyvista": ("pyvista", "viz"),
    "pyproj": ("pyproj", "geo"),
    "geopandas": ("geopandas", "geo"),
    "networkx": ("networkx", "drawings"),
    "svg.path": ("svg.path", "drawings"),
    "lxml": ("lxml", "drawings"),
}


def require(module: str, purpose: str):
    """The imported optional ``module``; DependencyError naming the ``pip install`` if it is missing.

    purpose  what needs it, for the message (e.g. "Mesh.to_skfem()")
    """
    package, extra = EXTRAS[module]
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise DependencyError(
            f"{purpose} needs the optional package {package}, which cannot be imported ({exc}); "
            f"install it with: pip install 'autoquad[{extra}]'"
        ) from exc
