"""The worker-setup hook of the Dask LocalClusters diskxval starts (sweeps, validate's studies, fit).

Registered by :func:`diskxval.workflows.sweep.engine.dask_client` on a cluster it created: each worker
process -- diskxval's own, never the caller's -- gets :func:`diskxval.workflows.process_setup.configure_process`
before its first task, and again after a restart.  A cluster given by address (``--scheduler``) is the
user's: its workers are left as they are.
"""
from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin


class ProcessSetup(WorkerPlugin):
    """Run :func:`configure_process` in the worker process."""

    name = "diskxval-process-setup"

    def setup(self, worker):
        import signal
        import threading
        from diskxval.workflows.process_setup import configure_process
        configure_process()
        # a worker restarted after the cluster's start did not inherit an ignored SIGINT: a Ctrl-C at the terminal
        # is this diskxval process's to handle (it stops the workers), not a traceback per worker
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
