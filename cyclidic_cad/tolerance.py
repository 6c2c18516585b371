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

import math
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
    umbilic:
        Mesh diagnostics (:mod:`cyclidic_cad.analysis`): a vertex is umbilic (its principal
        directions are unreliable) where ``|k1 - k2| <= umbilic * max(|k1|, |k2|, 1 / size)``,
        ``size`` the mesh's bounding-box diagonal (so flat regions count as umbilic too).
    fold:
        A quad is folded (a bow-tie, or a non-convex dart) when, projected on its best-fit plane,
        its corners turn both ways: some corner's signed turning sine above ``fold`` and another's
        below ``-fold`` (the sine of the angle between consecutive sides, relative to the plane).
    principal_angle:
        Radians.  Mesh diagnostics: median angle between the mesh polylines and the principal
        curvature directions above which a mesh is reported as not following curvature lines.
    twist:
        Radians.  Mesh diagnostics: median normal twist per edge (geodesic torsion times edge
        length, ``(k1 - k2) / 2 * |sin 2 theta| * length`` for an edge ``theta`` off the principal
        directions) above which polylines off the principal directions are a problem (below it
        the surface is too close to umbilic for the misalignment to matter much).
    corner_angle:
        Radians.  Mesh diagnostics: a face whose corner angles differ from 90 degrees by more than
        this is reported (circular faces far from rectangles bend the net's arcs strongly).
    fair_converged:
        Radians.  :func:`~cyclidic_cad.fairness.fair` stops polishing a minimum when Newton's
        step turns the seed frame by less than this.
    fit_gap:
        Fabrication fit (:mod:`cyclidic_cad.fabrication`), relative to the net's size: a
        penetration of a member into a panel up to this counts as touching (the member drops
        stop there), and a face plane with another part within this on its far side still
        separates them.
    fit_iterations:
        How many Newton rounds the member drops may take to settle (each round lowers a member
        by its deepest penetration over the rate at which lowering reduces it there; the drops
        rise to what they need without overshooting, usually in two to five rounds); a model
        that does not settle is refused.
    fit_in_line:
        Fabrication joints: two members ending at a net vertex run through it (in line,
        tangent-continuous) when ``1 + cos`` of the angle between their directions away from
        the vertex is below this (``1e-6``: within about 0.08 degrees of straight).
    clash_separation:
        Clash check (:func:`cyclidic_cad.occ.clashes.check_clashes`), relative to the model's
        size: a face plane with the other solid within this on its far side separates the two
        (no Boolean is run); :func:`~cyclidic_cad.occ.clashes.contact_area` takes two faces as
        lying in one plane when their planes are within this of each other (relative to the two
        solids' size).
    clash_coplanar:
        Clash check: two faces touch when ``1 + n_a . n_b`` of their outward normals is below
        this (opposite normals).
    fair_distinct:
        Radians.  Two minima found by :func:`~cyclidic_cad.fairness.fair` whose seed frames
        differ by less than this rotation angle are the same minimum.
    """

    circularity: float = 1e-9
    degenerate: float = 1e-12
    frame: float = 1e-9
    angle: float = 1e-9
    weight: float = 1e-9
    max_split_depth: int = 3
    fair_converged: float = 1e-12
    fair_distinct: float = 1e-3
    umbilic: float = 0.05
    fold: float = 1e-6
    principal_angle: float = math.radians(10.0)
    twist: float = math.radians(2.0)
    corner_angle: float = math.radians(30.0)
    fit_gap: float = 1e-12
    fit_iterations: int = 30
    fit_in_line: float = 1e-6
    clash_separation: float = 1e-9
    clash_coplanar: float = 1e-9

    def with_(self, **changes) -> "Tolerance":
        """A copy with some fields changed: ``tol.with_(circularity=1e-6)``."""
        return replace(self, **changes)


DEFAULT_TOLERANCE = Tolerance()
