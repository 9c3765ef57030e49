"""The package surface: lazy public names, no heavy imports."""

from __future__ import annotations


def test_public_api_is_lazy_and_complete() -> None:
    import subprocess
    import sys

    code = ("import sys, rrs; assert 'rrs.core.junction' not in sys.modules; "
            "[getattr(rrs, n) for n in rrs.__all__]; "
            "assert 'toppra' not in sys.modules and 'pinocchio' not in sys.modules")  # fmt: skip
    subprocess.run([sys.executable, "-c", code], check=True)
