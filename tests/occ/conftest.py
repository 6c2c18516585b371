import pytest

pytest.importorskip("OCP")
