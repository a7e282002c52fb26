"""Many threads of one process share a store; a second process is told the store is in use."""

from __future__ import annotations

import subprocess
import sys
import threading

import pytest

from core.errors import StoreInUseError
from core.store import Store

HOLDER = r"""
import sys, time
from core.store import Store
store = Store(sys.argv[1], preload_sample=False)
print("open", flush=True)
sys.stdin.readline()
store.close()
"""


def test_eight_threads_write_and_read_at_once(tmp_path, record_factory, same_record):
    n_threads, runs_each = 8, 3
    barrier = threading.Barrier(n_threads)
    written: dict[int, int] = {}
    errors: list[BaseException] = []
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:

        def work(k: int) -> None:
            try:
                barrier.wait()
                for j in range(runs_each):
                    seed = 100 * k + j
                    run_id = store.save_run(record_factory(seed, n=500))
                    written[seed] = run_id
                    store.runs()  # reads interleave with the other threads' writes
                    store.put_file(f"file {seed}".encode(), f"{seed}.txt", project=f"p{k}")
            except BaseException as err:
                errors.append(err)

        threads = [threading.Thread(target=work, args=(k,)) for k in range(n_threads)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        assert not errors, errors
        assert len(set(written.values())) == n_threads * runs_each
        for seed, run_id in written.items():
            same_record(record_factory(seed, n=500), store.load_run(run_id))
        assert len(store.files()) == n_threads * runs_each


def test_second_process_gets_store_in_use(tmp_path):
    path = tmp_path / "s.duckdb"
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(path)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "open"
        with pytest.raises(
            StoreInUseError, match=r"store is in use by another process \(PID \d+\)"
        ):
            Store(path)
        with pytest.raises(StoreInUseError, match="store is in use"):
            Store(path, read_only=True)
    finally:
        holder.communicate("\n", timeout=30)
    # once the other process has closed it, the store opens
    with Store(path) as store:
        assert store.runs().empty


def test_cursors_of_finished_threads_are_closed(tmp_path, record_factory):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        for k in range(20):  # like Streamlit: a new short-lived thread for every rerun
            t = threading.Thread(target=lambda k=k: store.save_run(record_factory(k, n=10)))
            t.start()
            t.join()
        assert len(store.runs()) == 20
        # only this thread's cursor and the last worker thread's (not yet pruned) remain
        assert len(store._cursors) <= 2
