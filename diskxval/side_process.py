"""One function run in a second process beside this one, stopped when this one is interrupted.

``diskxval validate --jobs 2`` runs one group of steps in a child process while this process runs the other.
A ``concurrent.futures.ProcessPoolExecutor`` would do the work, but on leaving its block after an interrupt it
waits for the running task: a Ctrl-C (or a SIGTERM sent to this process alone) waited up to a whole group of
steps (measured: 22.8 s).  :func:`side_process` terminates the child instead, and so leaves at once.

Example
-------
>>> with side_process(pow, 2, 10) as result:
...     here = 3 * 3                 # this process's own work, meanwhile
...     there = result()             # the child's value, or its exception raised here
>>> here, there
(9, 1024)
"""
from __future__ import annotations

import multiprocessing
import pickle
from contextlib import contextmanager


def _child(conn, fn, args) -> None:
    try:
        out = ("ok", fn(*args))
    except BaseException as exc:   # an interrupt too: the parent raises it in its own turn
        out = ("error", exc)
    try:
        payload = pickle.dumps(out)
    except Exception as exc:   # an exception (or value) that cannot be pickled: its text instead
        payload = pickle.dumps(("error", RuntimeError(f"{type(out[1]).__name__}: {out[1]} (in the second process; "
                                                      f"{exc})")))
    try:
        conn.send_bytes(payload)
    except OSError:   # the parent has gone (it was interrupted and stopped this process): nobody to tell
        pass
    finally:
        conn.close()


@contextmanager
def side_process(fn, *args):
    """``fn(*args)`` in a child process; yields ``result()``, which waits for its value (or raises its exception).

    Parameters
    ----------
    fn : callable
        A module-level function (the child may be started by ``spawn`` or ``forkserver``, which import it).
    *args
        Its arguments (picklable).

    Yields
    ------
    callable
        ``result()``: the child's return value; its exception is raised here, a child that died without one
        raises ``RuntimeError`` naming its exit code.

    Notes
    -----
    Leaving the block by an exception or an interrupt terminates a child still running (SIGTERM), then waits
    for it: nothing is left running behind.
    """
    ctx = multiprocessing.get_context()
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, fn, args), daemon=True, name="diskxval-side")
    proc.start()
    send.close()   # this process only reads: a child that dies closes the last writer, and recv() ends

    def result():
        try:
            status, value = pickle.loads(recv.recv_bytes())
        except EOFError:
            proc.join()
            raise RuntimeError(f"the second process ended without a result (exit code {proc.exitcode})") from None
        proc.join()
        if status == "error":
            raise value
        return value

    try:
        yield result
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join()
        recv.close()
