"""``python -m cyclidic_cad.cli``: the ``cyclidic-cad`` command."""
import sys

from . import main

sys.exit(main())
