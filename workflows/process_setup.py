"""Process-wide settings for the processes diskxval owns: the CLI and the sweep workers it starts.

Two settings cannot be scoped to a call and restored, so library functions never make them (a model
solve, a compare, a sweep point solved in the caller's process leave the caller's process as it was):

* glibc's allocator thresholds (:func:`diskxval.memory.keep_freed_memory`): freed arrays reused instead
  of fresh pages faulted in;
* MKL's SEQUENTIAL threading layer (:func:`diskxval.threads.prefer_sequential_mkl`), which MKL accepts
  only before its first call.

:func:`configure_process` makes both; it is called by the CLI's ``main`` and, through
:class:`diskxval.workflows.sweep.worker_setup.ProcessSetup`, by every worker process of a Dask
LocalCluster that diskxval starts.  Thread limits stay scoped everywhere
(:func:`diskxval.threads.single_threaded_blas`).

Example
-------
>>> configure_process()      # doctest: +SKIP  (changes the process: an entry point's call)
{'malloc': True, 'mkl_sequential': True}
"""
from __future__ import annotations


def configure_process() -> dict:
    """Make the process-wide settings of an application process; idempotent.

    Returns
    -------
    dict
        ``{"malloc": bool, "mkl_sequential": True}``: whether glibc's thresholds are set; MKL's layer is
        set when :mod:`diskxval.fem.pardiso` loads MKL (``pardiso.info()["threading"]`` tells it then).
    """
    from diskxval.memory import keep_freed_memory
    from diskxval.threads import prefer_sequential_mkl
    prefer_sequential_mkl()
    return {"malloc": keep_freed_memory(), "mkl_sequential": True}
