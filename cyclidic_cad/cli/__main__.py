"""``python -m cyclidic_cad.cli``: the ``cyclidic-cad`` command."""
from . import run

run()
