"""single_threaded_blas: every loaded BLAS on one thread inside the block, exactly as before after it.

Checked with threadpoolctl's own ``threadpool_info()`` in a fresh subprocess (the thread counts are
process state; pytest's process may have changed them).  The sweep worker enters the block before any
model module is imported, so scipy's own OpenBLAS must be reached even then (it used to keep its default
threads: a 625 x 625 Cholesky 0.47 s instead of 0.01 s on the loaded 2-core machine).  Exact counts
everywhere: a thread count is an integer, no tolerance.
"""
import json
import os
import subprocess
import sys

import pytest

PROBE = r"""
import json, threading
from threadpoolctl import threadpool_info
from diskxval.threads import single_threaded_blas

def blas():
    return sorted((i["filepath"], i["num_threads"]) for i in threadpool_info() if i["user_api"] == "blas")

out = {}
with single_threaded_blas():      # first entry: only numpy may be loaded yet
    pass
import scipy.linalg  # noqa: F401
out["before"] = blas()
with single_threaded_blas():
    out["inside"] = blas()
out["after"] = blas()

# two threads whose blocks overlap: A enters, B enters, A leaves while B is still inside
a_in, a_out, b_in, b_done = (threading.Event() for _ in range(4))
seen = {}
def thread_a():
    with single_threaded_blas():
        a_in.set(); b_in.wait()
    a_out.set()
def thread_b():
    a_in.wait()
    with single_threaded_blas():
        b_in.set(); a_out.wait()
        seen["b_after_a_left"] = blas()
ta, tb = threading.Thread(target=thread_a), threading.Thread(target=thread_b)
ta.start(); tb.start(); ta.join(); tb.join()
out.update(seen, after_threads=blas())

# MKL, loaded with ctypes by fem.pardiso inside a block: limited from then on, restored after
from diskxval.fem import pardiso
with single_threaded_blas():
    ok = pardiso.available()
    out["mkl_inside"] = [n for p, n in blas() if "mkl" in p]
out["mkl_after"] = [n for p, n in blas() if "mkl" in p]
out["mkl_loaded"] = ok
print(json.dumps(out))
"""


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: every count is 1 anyway, nothing to observe")
def test_every_loaded_blas_is_single_threaded_inside_and_restored_after():
    env = dict(os.environ)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # defaults: > 1 on >= 2 cores
        env.pop(var, None)
    res = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, check=True)
    out = json.loads(res.stdout)
    before = out["before"]
    assert len(before) >= 2                                   # numpy's and scipy's OpenBLAS (each wheel bundles one)
    assert all(n > 1 for _, n in before)                      # so that "1 inside" is observable
    assert [n for _, n in out["inside"]] == [1] * len(before)  # every copy on one thread, exactly
    assert out["after"] == before                             # and back as they were
    # overlapping blocks of two threads: the pool stays at 1 while any block is open, then restored
    assert [n for _, n in out["b_after_a_left"]] == [1] * len(before)
    assert out["after_threads"] == before
    if out["mkl_loaded"]:
        assert out["mkl_inside"] == [1]                       # limited as soon as it is loaded
        assert out["mkl_after"] != [1] and len(out["mkl_after"]) == 1  # MKL's own default again
