"""Integrations with CAD scripting libraries built on OCCT: :mod:`.cadquery` (``cq.Shell``,
``cq.Solid``, ``cq.Assembly``, the ``cq.Workplane.cyclidicNet`` plugin, a crease selector) and
:mod:`.build123d` (``Shell``, ``Solid``, labelled ``Compound``).  Import the submodule you need;
each imports its library."""
