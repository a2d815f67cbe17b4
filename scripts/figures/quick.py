"""Figures of the quick workflow: see flow_figures.py (families named quick_*)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flow_figures  # noqa: E402

if __name__ == "__main__":
    if "--prefix" not in sys.argv:
        sys.argv += ["--prefix", "quick_"]
    flow_figures.main()
