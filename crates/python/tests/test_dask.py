"""wobble.calibrate dispatched by Dask, checked against the `wobble` CLI.

Simulates three lines (seeds 1, 2, 3; 200 pings each) with wobble.simulate,
calibrates them on a two-worker dask.distributed LocalCluster (client.map of
wobble.calibrate itself: a builtin of an installed module, so the workers
import it by name), then checks every result against `wobble calibrate LINE
--out X --quiet` (parameters to 1e-12 relative: same seed, same numbers) and
the injected latency (10 ms). Also runs the API checks of test_api.py, a
Survey object and an error sent through Dask, and times the Dask run
against sequential in-process calls. Ends with `N passed, M failed`.

Run by .ci/python-test.sh; needs the wheel, numpy and dask[distributed]
installed, and WOBBLE_BIN (default target/release/wobble).
"""

import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, str(Path(__file__).resolve().parent))

import test_api  # noqa: E402
import wobble  # noqa: E402

SEEDS = (1, 2, 3)
PINGS = 200


def main():
    from dask.distributed import Client, LocalCluster

    results = []  # (name, error or None)

    def check(name, fn):
        start = time.perf_counter()
        try:
            fn()
            results.append((name, None))
            print(f"PASS {name} ({time.perf_counter() - start:.1f} s)", flush=True)
        except Exception as e:  # noqa: BLE001 — report every failure, keep going
            import traceback

            results.append((name, e))
            print(f"FAIL {name}\n{traceback.format_exc()}", flush=True)

    with tempfile.TemporaryDirectory(prefix="wobble-dask-") as tmp:
        test_api.WORK = tmp
        for t in test_api.TESTS:
            check(t.__name__, t)

        lines = [wobble.simulate(Path(tmp) / f"line{s}", seed=s, pings=PINGS) for s in SEEDS]
        cli = {}
        for s, line in zip(SEEDS, lines):
            cli[line] = test_api.cli_calibration(line, Path(tmp) / f"cli{s}.json")

        start = time.perf_counter()
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
        started = time.perf_counter() - start
        try:
            start = time.perf_counter()
            futures = client.map(wobble.calibrate, lines, method="de", seed=1, pure=False)
            gathered = client.gather(futures)
            dask_s = time.perf_counter() - start

            for s, line, got in zip(SEEDS, lines, gathered):

                def line_check(line=line, got=got):
                    test_api.assert_same_calibration(got, cli[line], f"dask line {Path(line).name}")
                    latency_ms = got["parameters"]["latency_s"] * 1e3
                    truth = json.loads((Path(line) / "truth.json").read_text())["parameters"]["latency_s"] * 1e3
                    assert truth == 10.0 and abs(latency_ms - truth) < 0.5, f"latency {latency_ms:.3f} ms"

                check(f"dask_calibrate_line_seed{s}", line_check)

            def survey_through_dask():
                survey = wobble.read_survey(lines[0])
                got = client.submit(wobble.calibrate, survey, pure=False).result()
                test_api.assert_same_calibration(got, cli[lines[0]], "dask Survey object")

            check("dask_survey_object", survey_through_dask)

            def error_through_dask():
                missing = str(Path(tmp) / "missing-line")
                print("(an expected error: the worker logs `Compute Failed ... WobbleError` below)", flush=True)
                try:
                    client.submit(wobble.calibrate, missing, pure=False).result()
                    raise AssertionError("no error")
                except wobble.WobbleError as e:
                    assert str(e) == f"{missing}: no such file or directory", str(e)

            check("dask_error_is_a_wobble_error", error_through_dask)
        finally:
            client.close()
            cluster.close()

        start = time.perf_counter()
        for line in lines:
            wobble.calibrate(line, method="de", seed=1)
        sequential_s = time.perf_counter() - start

    print(
        f"timing: {len(lines)} lines of {PINGS} pings: dask (2 workers x 1 thread) {dask_s:.2f} s, "
        f"sequential in-process {sequential_s:.2f} s, cluster start {started:.2f} s",
        flush=True,
    )
    failed = sum(1 for _, e in results if e is not None)
    print(f"{len(results) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
