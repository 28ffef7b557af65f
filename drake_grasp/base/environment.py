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

__all__ = ["NUMERICAL_PACKAGES", "SIMD_FEATURES", "blas_kernel", "cpu_simd", "differences", "numerical_environment"]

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


#: The vector instruction sets (and numpy 2.4's groups of them) that numpy and Drake dispatch to
#: at run time where the CPU has them and ``NPY_DISABLE_CPU_FEATURES`` does not turn them off.
SIMD_FEATURES = ("AVX2", "FMA3", "AVX512F", "AVX512_SKX", "X86_V3", "X86_V4")


def cpu_simd() -> str:
    """The :data:`SIMD_FEATURES` this process's numpy may use (``"AVX2,FMA3,X86_V3"``, say):
    numpy's and Drake's run-time dispatch choose their code paths from them."""
    from numpy._core._multiarray_umath import __cpu_features__

    return ",".join(f for f in SIMD_FEATURES if __cpu_features__.get(f))


def numerical_environment() -> dict:
    """``{"drake": version, "numpy": …, "scipy": …, "trimesh": …, "blas_kernel": …, "cpu_simd": …,
    "machine": …, "python": …}`` of this process."""
    versions = {}
    for package in NUMERICAL_PACKAGES:
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = None
    return {**versions, "blas_kernel": blas_kernel(), "cpu_simd": cpu_simd(), "machine": platform.machine(),
            "python": platform.python_version()}


def differences(recorded: dict, current: dict) -> dict:
    """``{key: (recorded, current)}`` of the packages, the BLAS kernel and the vector instruction
    sets that differ between two
    environments (the Python patch version and the machine name are not compared: the numbers do
    not depend on them beyond what the kernel says)."""
    keys = NUMERICAL_PACKAGES + ("blas_kernel", "cpu_simd")
    return {key: (recorded.get(key), current.get(key)) for key in keys if recorded.get(key) != current.get(key)}
