"""The GIL is released while the library learns: another Python thread keeps running."""
import threading
import time

import lyapcert
from conftest import read_csv, suite_path


def test_thread_runs_during_certify():
    c = read_csv(suite_path("stable_1axis.csv"))
    ticks = [0]
    running = [True]

    def counter():
        while running[0]:
            ticks[0] += 1
            time.sleep(0.001)

    thread = threading.Thread(target=counter)
    start = time.perf_counter()
    done = [None]

    def work():
        done[0] = lyapcert.certify(c["time"], reference=c["x_ref"], state=c["x"], threads=1)

    worker = threading.Thread(target=work)
    thread.start()
    worker.start()
    worker.join()
    elapsed = time.perf_counter() - start
    running[0] = False
    thread.join()
    assert done[0].verdict == "certified"
    # Held GIL: the counter would stall for the whole call (a handful of ticks
    # around it). Released: it ticks about once a millisecond; a loaded machine
    # is allowed 20x fewer.
    assert ticks[0] > 0.05 * elapsed / 0.001, (ticks[0], elapsed)
