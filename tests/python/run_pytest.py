"""Runs one test file under pytest; without pytest (or numpy) prints SKIP and exits 77 (ctest: skipped)."""
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as e:
    print(f"SKIP: {e.name} is not installed (scripts/setup installs python3-pytest and python3-numpy)")
    sys.exit(77)

rc = pytest.main(["-q", "-p", "no:cacheprovider", *sys.argv[1:]])
sys.exit(int(rc))
