"""A study's cases on this machine's cores: one process per case (spawned, so that a case that
crashes or is killed takes nothing else with it), `jobs` at a time. A process that dies before
it returns its row is started again until the study's attempts are spent; Ctrl-C stops the
running cases and keeps everything finished."""

from __future__ import annotations

import collections
import multiprocessing
import multiprocessing.connection
import os
import shutil
import signal
import socket
import time

from .case import execute


def _child(conn, payload, case, params, out):
    # The driver handles Ctrl-C for the whole study and stops its children itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ["RAYON_NUM_THREADS"] = str(payload["threads"])
    conn.send(execute(payload, case, params, out))
    conn.close()


def _died(case, code, attempts, elapsed):
    how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit status {code}"
    return {
        "case": case,
        "status": "failed",
        "error": f"the worker process died ({how}) in each of {attempts} attempts",
        "wall_seconds": elapsed,
        "worker": f"{socket.gethostname()}:-",
    }


def run_local(store, payload, pending, jobs, attempts, progress):
    """Runs the cases `pending` of `store`'s study, `jobs` at a time, recording each as it ends."""
    ctx = multiprocessing.get_context("spawn")
    queue = collections.deque(pending)
    tries = collections.Counter()
    running = {}
    try:
        while queue or running:
            while queue and len(running) < jobs:
                case = queue.popleft()
                tries[case] += 1
                scratch = store.scratch_dir(case)
                shutil.rmtree(scratch, ignore_errors=True)
                receive, send = ctx.Pipe(duplex=False)
                process = ctx.Process(
                    target=_child, args=(send, payload, case, store.params[case], str(scratch)), daemon=True
                )
                process.start()
                send.close()
                running[case] = (process, receive, time.time())
            progress.set_running(len(running))
            store.write_progress({
                c: {"where": f"{socket.gethostname()}:{p.pid}", "since": t, "attempt": tries[c]}
                for c, (p, _, t) in running.items()
            })
            multiprocessing.connection.wait(
                [r for _, r, _ in running.values()] + [p.sentinel for p, _, _ in running.values()], timeout=1.0
            )
            for case, (process, receive, started) in list(running.items()):
                row = None
                if receive.poll():
                    try:
                        row = receive.recv()
                    except EOFError:
                        row = None
                    process.join()
                elif process.is_alive():
                    continue
                del running[case]
                receive.close()
                if row is None:
                    process.join()
                    if tries[case] < attempts:
                        progress.note(f"{case}: the worker died (exit {process.exitcode}); running it again")
                        queue.appendleft(case)
                        continue
                    row = _died(case, process.exitcode, tries[case], time.time() - started)
                row["attempts"] = tries[case]
                store.finish(row, store.scratch_dir(case))
                progress.finished(row)
    except BaseException:
        for case, (process, _, _) in running.items():
            process.kill()
            process.join()
            shutil.rmtree(store.scratch_dir(case), ignore_errors=True)
        raise
    finally:
        store.write_progress({})


def run_inline(store, payload, pending, progress):
    """Runs the cases `pending` one after another in this process (no process per case)."""
    for case in pending:
        scratch = store.scratch_dir(case)
        shutil.rmtree(scratch, ignore_errors=True)
        progress.set_running(1)
        try:
            row = execute(payload, case, store.params[case], str(scratch))
        except BaseException:
            shutil.rmtree(scratch, ignore_errors=True)
            raise
        row["attempts"] = 1
        store.finish(row, scratch)
        progress.finished(row)
