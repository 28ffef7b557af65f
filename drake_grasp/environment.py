"""The numerical environment a result was computed in: the versions of the packages its numbers
depend on and the BLAS kernel the CPU runs.

A simulated value is reproducible to the last digit only in the environment that made it: another
drake changes the physics, another numpy or scipy the solvers, and another CPU makes OpenBLAS pick
another kernel (with or without FMA), whose sums round differently. The committed result summaries
record :func:`numerical_environment` beside them (``docs/results/data/environment.json``) and
``analysis/docs_results.py --check`` compares it with the running one (:func:`differences`).
"""

from __future__ import annotations

import platform
from importlib import metadata

__all__ = ["NUMERICAL_PACKAGES", "blas_kernel", "differences", "numerical_environment"]

#: The packages whose versions move the committed numbers (the physics, the solvers, the meshes).
NUMERICAL_PACKAGES = ("drake", "numpy", "scipy", "trimesh")


def blas_kernel() -> str:
    """The kernel OpenBLAS runs in this process (``"Haswell"``, ``"SandyBridge"``, …): the one it
    chose for this CPU, or the one ``OPENBLAS_CORETYPE`` forced; ``"unknown"`` without OpenBLAS."""
    import numpy  # noqa: F401  (loads numpy's OpenBLAS, the one the results' linear algebra runs)
    from threadpoolctl import threadpool_info

    kernels = sorted({info.get("architecture") or "unknown" for info in threadpool_info()
                      if info.get("internal_api") == "openblas"})
    return ",".join(kernels) if kernels else "unknown"


def numerical_environment() -> dict:
    """``{"drake": version, "numpy": …, "scipy": …, "trimesh": …, "blas_kernel": …, "machine": …,
    "python": …}`` of this process."""
    versions = {}
    for package in NUMERICAL_PACKAGES:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = None
    return {**versions, "blas_kernel": blas_kernel(), "machine": platform.machine(),
            "python": platform.python_version()}


def differences(recorded: dict, current: dict) -> dict:
    """``{key: (recorded, current)}`` of the packages and the BLAS kernel that differ between two
    environments (the Python patch version and the machine name are not compared: the numbers do
    not depend on them beyond what the kernel says)."""
    keys = NUMERICAL_PACKAGES + ("blas_kernel",)
    return {key: (recorded.get(key), current.get(key)) for key in keys if recorded.get(key) != current.get(key)}
