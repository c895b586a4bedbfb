"""Reading a strata result series: `result.pvd` listing `steps/*.vtu`."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path


def read_pvd(path) -> list[tuple[float, Path]]:
    """Returns the `(time, vtu_path)` entries of a `.pvd` collection, in file order.

    meshio cannot read `.pvd` files, so the XML is parsed here; file names are resolved
    relative to the directory of the `.pvd`.
    """
    path = Path(path)
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise ValueError(f"{path}: not a VTK Collection (.pvd) file")
    collection = root.find("Collection")
    if collection is None:
        raise ValueError(f"{path}: no <Collection> element")
    entries = []
    for ds in collection.iter("DataSet"):
        file = ds.get("file")
        if file is None:
            raise ValueError(f"{path}: <DataSet> without a file attribute")
        entries.append((float(ds.get("timestep", "0")), path.parent / file))
    return entries


def read_step_meshio(vtu_path):
    """Reads one `.vtu` step with meshio.

    Uses `meshio.vtu.read` rather than `meshio.read`, which calls `sys.exit` on files it
    cannot read instead of raising.
    """
    import meshio

    return meshio.vtu.read(str(vtu_path))
