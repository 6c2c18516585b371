# The OCCT layer's tests need OCP (the only reason they may be left out).
import importlib.util

if importlib.util.find_spec("OCP") is None:
    collect_ignore_glob = ["test_*.py"]
