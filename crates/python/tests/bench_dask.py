"""Wall time of calibrating N simulated lines: sequential in-process calls vs
Dask (two worker processes of one thread, and one process of two threads).

    python crates/python/tests/bench_dask.py [--lines 3] [--pings 200] [--repeat 3]

Not a test (nothing is asserted but agreement); docs/python.md quotes it.
Each line's calibration already spreads over all cores with rayon, so on a
small machine Dask mostly overlaps the serial parts; on a cluster it spreads
lines over machines.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import wobble


def timed(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def main():
    from dask.distributed import Client, LocalCluster

    ap = argparse.ArgumentParser()
    ap.add_argument("--lines", type=int, default=3)
    ap.add_argument("--pings", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="wobble-bench-") as tmp:
        lines = [wobble.simulate(Path(tmp) / f"line{s}", seed=s, pings=args.pings) for s in range(1, args.lines + 1)]
        seq_s, want = timed(lambda: [wobble.calibrate(line) for line in lines], args.repeat)
        rows = [("sequential in-process", seq_s)]
        for label, kwargs in [
            ("dask, 2 processes x 1 thread", {"n_workers": 2, "threads_per_worker": 1, "host": "127.0.0.1"}),
            # In-process workers talk over Dask's `inproc` transport: no socket.
            ("dask, 1 process x 2 threads", {"n_workers": 1, "threads_per_worker": 2, "processes": False}),
        ]:
            with LocalCluster(dashboard_address=None, **kwargs) as cluster, Client(cluster) as client:
                client.gather(client.map(wobble.calibrate, lines[:1], pure=False))  # warm the workers up
                t, got = timed(lambda: client.gather(client.map(wobble.calibrate, lines, pure=False)), args.repeat)
                assert [g["parameters"] for g in got] == [w["parameters"] for w in want], label
                rows.append((label, t))
    print(f"{args.lines} lines of {args.pings} pings, median of {args.repeat}:")
    for label, t in rows:
        print(f"  {label:<32} {t:6.2f} s  ({seq_s / t:.2f}x)")


if __name__ == "__main__":
    main()
