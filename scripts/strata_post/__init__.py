"""Post-processing of strata output (ParaView `.pvd` series of `.vtu` files): readers, and PNG
figures drawn headless with matplotlib (`python -m strata_post render|traction|sections|study`,
see `strata_post.cli`)."""

from .series import read_pvd, read_step_meshio

__all__ = ["read_pvd", "read_step_meshio"]
