"""single_threaded_blas reaches scipy's own OpenBLAS even when first entered before scipy.linalg is imported.

The sweep worker enters it before any model module is imported; the list of libraries is found once, so
scipy's LAPACK (the reduced static-shape Cholesky) used to keep its default threads: on the loaded
2-core machine that one 625 x 625 factorisation took 0.47 s instead of 0.01 s.
"""
import os
import subprocess
import sys

import pytest

PROBE = r"""
import ctypes
from diskxval.threads import single_threaded_blas
with single_threaded_blas():      # first entry: only numpy may be loaded yet
    pass
import scipy.linalg  # noqa: F401
with open("/proc/self/maps") as fh:
    paths = sorted({l.split()[-1] for l in fh if "openblas" in l.lower() and "/" in l and ".so" in l})
getters = []
for path in paths:
    lib = ctypes.CDLL(path)
    for name in ("scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads",
                 "openblas_get_num_threads64_", "openblas_get_num_threads"):
        if hasattr(lib, name):
            getters.append(getattr(lib, name))
            break
with single_threaded_blas():
    print(len(getters), *[g() for g in getters])
"""


@pytest.mark.skipif((os.cpu_count() or 1) < 2 or not os.path.exists("/proc/self/maps"),
                    reason="one core (threads are 1 anyway) or no /proc: nothing to observe")
def test_every_loaded_openblas_is_single_threaded_inside_the_block():
    env = dict(os.environ)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):   # the default thread count, > 1 on >= 2 cores
        env.pop(var, None)
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, check=True)
    count, *threads = (int(v) for v in out.stdout.split())
    assert count >= 2                   # numpy's and scipy's copies (pip wheels each bundle one)
    assert threads == [1] * count       # every copy on one thread, exactly
