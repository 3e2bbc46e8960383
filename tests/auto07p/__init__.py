"""AUTO-07p oracle tier (a package so that its conftest does not shadow tests/conftest.py)."""
