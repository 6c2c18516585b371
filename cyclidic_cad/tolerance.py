"""The one tolerance object of the library.

Every geometric test takes a :class:`Tolerance` explicitly; nothing in the library compares
against a literal epsilon of its own.  Lengths are *relative*: a residual is divided by the size
of the thing it belongs to (a face's circle radius, a quad's diameter) before it is compared.

>>> from cyclidic_cad import Tolerance
>>> tol = Tolerance()
>>> tol.circularity
1e-09
>>> Tolerance(circularity=1e-6).circularity
1e-06
"""
from __future__ import annotations

from dataclasses import dataclass, replace

__all__ = ["Tolerance", "DEFAULT_TOLERANCE"]


@dataclass(frozen=True)
class Tolerance:
    """Tolerances used when validating input and building geometry.

    Attributes
    ----------
    circularity:
        Largest accepted distance of a quad's fourth vertex from the circle through the other
        three, relative to that circle's radius.
    degenerate:
        Smallest accepted edge length, relative to the mesh's bounding-box diagonal.
    frame:
        Largest accepted deviation of a frame from orthonormality, and of a transported frame
        from the frame it must close up with (holonomy), as a matrix infinity norm.
    angle:
        Angular tolerance in radians (crease angles equal along a polyline, G1 checks).
    weight:
        Smallest accepted positive weight (relative to the largest weight of the patch);
        anything below is treated as non-positive and split or refused.
    max_split_depth:
        How many times a patch may be halved (per direction) to make its weights positive.
    """

    circularity: float = 1e-9
    degenerate: float = 1e-12
    frame: float = 1e-9
    angle: float = 1e-9
    weight: float = 1e-9
    max_split_depth: int = 3

    def with_(self, **changes) -> "Tolerance":
        """A copy with some fields changed: ``tol.with_(circularity=1e-6)``."""
        return replace(self, **changes)


DEFAULT_TOLERANCE = Tolerance()
