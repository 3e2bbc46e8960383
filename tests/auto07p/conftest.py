"""The AUTO-07p oracle tier (issue #3 item 7): run with `python -m pytest -m auto07p`.

Needs bifpy (AUTO-07p compiled at install; `.ci/install-auto07p` installs it). Without it every
test here is skipped with the reason, and nothing here imports bifpy at collection time.
"""

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # the helper modules of this folder (auto_oracle, problems, ...)
    sys.path.insert(0, str(HERE))

from auto_oracle import bifpy_available  # noqa: E402

HAVE_BIFPY = bifpy_available()
SKIP_REASON = ("bifpy (AUTO-07p) is not installed: run .ci/install-auto07p "
               "(apt-get install gfortran; pip install bifpy)")


def pytest_collection_modifyitems(config, items):
    if HAVE_BIFPY:
        return
    skip = pytest.mark.skip(reason=SKIP_REASON)
    for item in items:
        if HERE in Path(str(item.fspath)).resolve().parents:
            item.add_marker(skip)


def pytest_report_header(config):
    if not HAVE_BIFPY:
        return f"auto07p tier: {SKIP_REASON}"
    import importlib.metadata as md
    return f"auto07p tier: bifpy {md.version('bifpy')} (AUTO-07p)"
