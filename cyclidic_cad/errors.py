"""Exceptions that say what is wrong and where.

Every error raised for bad input is a :class:`CyclidicInputError` (a ``ValueError``) that carries
the location it is about: ``face``, ``edge`` (a pair of vertex indices), ``vertex`` or
``parameter``.  The command line turns these into exit status 2.

>>> from cyclidic_cad.errors import CreaseError, CyclidicInputError
>>> err = CreaseError("crease 0: edge 3-4 is on the boundary", edge=(3, 4))
>>> isinstance(err, CyclidicInputError) and isinstance(err, ValueError), err.where, err.edge
(True, 'edge 3-4', (3, 4))
"""
from __future__ import annotations

__all__ = [
    "CyclidicInputError",
    "MeshError",
    "DegenerateEdgeError",
    "NonCircularFaceError",
    "FrameError",
    "FrameClosureError",
    "CreaseError",
    "PatchError",
    "SingularPatchError",
]


class CyclidicInputError(ValueError):
    """Bad input; ``where`` names the face, edge, vertex or parameter concerned."""

    def __init__(self, message: str, *, face: int | None = None, edge: tuple[int, int] | None = None,
                 vertex: int | None = None, parameter: str | None = None):
        self.face = None if face is None else int(face)
        self.edge = None if edge is None else (int(edge[0]), int(edge[1]))
        self.vertex = None if vertex is None else int(vertex)
        self.parameter = parameter
        super().__init__(message)

    @property
    def where(self) -> str:
        """A short human description of the location, e.g. ``'face 12'``."""
        parts = []
        if self.face is not None:
            parts.append(f"face {self.face}")
        if self.edge is not None:
            parts.append(f"edge {self.edge[0]}-{self.edge[1]}")
        if self.vertex is not None:
            parts.append(f"vertex {self.vertex}")
        if self.parameter is not None:
            parts.append(f"parameter {self.parameter!r}")
        return ", ".join(parts)


class MeshError(CyclidicInputError):
    """Malformed mesh: NaN coordinates, bad indices, non-manifold or non-orientable topology."""


class DegenerateEdgeError(MeshError):
    """An edge (or a face) whose vertices coincide."""


class NonCircularFaceError(CyclidicInputError):
    """A quad whose four vertices are not on one circle."""


class FrameError(CyclidicInputError):
    """A seed frame that is not orthonormal, or does not fit the face it is attached to."""


class FrameClosureError(FrameError):
    """A frame transported around a closed loop of faces does not come back to itself."""


class CreaseError(CyclidicInputError):
    """An inconsistent crease assignment."""


class PatchError(CyclidicInputError):
    """A face that gives no valid cyclide patch (arc through infinity, zero weight ...)."""


class SingularPatchError(PatchError):
    """A patch in which a whole curvature circle collapses to a point."""
