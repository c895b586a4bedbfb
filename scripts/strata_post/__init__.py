"""Post-processing helpers for strata output (ParaView `.pvd` series of `.vtu` files)."""

from .series import read_pvd, read_step_meshio

__all__ = ["read_pvd", "read_step_meshio"]
