"""Checks of the `wobble` Python module against the `wobble` CLI.

Run by test_dask.py (which .ci/python-test.sh runs); also runnable alone
(`python crates/python/tests/test_api.py`) or under pytest. Needs the wheel
installed and the CLI binary (WOBBLE_BIN, default target/release/wobble).
"""

import json
import os
import pickle
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import warnings
from pathlib import Path

import numpy as np

import wobble

REPO = Path(__file__).resolve().parents[3]
PINGS = 200


def wobble_bin():
    """The CLI binary the bindings are checked against."""
    return os.environ.get("WOBBLE_BIN") or str(REPO / "target" / "release" / "wobble")


def cli(*args, check=True):
    """Runs the CLI; returns the completed process."""
    p = subprocess.run([wobble_bin(), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"wobble {' '.join(map(str, args))} failed: {p.stderr}")
    return p


def cli_calibration(line, out):
    """calibration.json written by `wobble calibrate LINE --out OUT --quiet`."""
    cli("calibrate", line, "--out", out, "--quiet")
    return json.loads(Path(out).read_text())


def rel_close(a, b, rel=1e-12):
    return a == b or abs(a - b) <= rel * max(abs(a), abs(b))


def assert_same_calibration(got, want, what):
    """The bindings' dict against the CLI's calibration.json."""
    for key, w in want["parameters"].items():
        g = got["parameters"][key]
        assert rel_close(g, w), f"{what}: {key} = {g!r}, the CLI says {w!r}"
    for key in ("rms_before_m", "rms_after_m"):
        assert rel_close(got[key], want[key]), f"{what}: {key} = {got[key]!r}, the CLI says {want[key]!r}"
    for key in ("format", "soundings_used", "evaluations", "solved", "method", "warnings"):
        assert got[key] == want[key], f"{what}: {key} = {got[key]!r}, the CLI says {want[key]!r}"


# Where the tests write; the runner points it at a temporary directory.
WORK = None
_LINE = {}


def workdir(name):
    """A fresh directory for one test under WORK (or a new temporary one)."""
    base = Path(WORK) if WORK else Path(tempfile.mkdtemp(prefix="wobble-api-"))
    d = base / name
    d.mkdir(parents=True, exist_ok=True)
    return d


def line():
    """One simulated line (seed 7), made once per process."""
    if "path" not in _LINE:
        tmp = workdir("line7")
        _LINE["tmp"] = str(tmp)
        _LINE["path"] = wobble.simulate(tmp / "line", seed=7, pings=PINGS)
    return _LINE["path"]


def test_simulate_writes_what_the_cli_writes():
    tmp = workdir("simulate")
    ours = wobble.simulate(Path(tmp) / "py", seed=3, pings=60, beams=48, latency_ms=15.0, yaw_deg=-1.0)
    assert ours == str(Path(tmp) / "py")
    cli("simulate", Path(tmp) / "cli", "--seed", 3, "--pings", 60, "--beams", 48, "--latency-ms", 15, "--yaw-deg=-1")
    for name in sorted(os.listdir(ours)):
        a = (Path(ours) / name).read_bytes()
        b = (Path(tmp) / "cli" / name).read_bytes()
        assert a == b, f"{name} differs from the CLI's"
    truth = json.loads((Path(ours) / "truth.json").read_text())
    assert truth["parameters"]["latency_s"] == 0.015


def test_survey_properties():
    s = wobble.read_survey(line())
    assert isinstance(s, wobble.Survey)
    assert s.pings == PINGS
    out = cli("simulate", Path(_LINE["tmp"]) / "again", "--seed", 7, "--pings", PINGS).stdout
    assert f"{s.soundings} soundings" in out, out
    t0, t1 = s.time_span
    assert 1.6e9 < t0 < t1 and abs(s.duration_s - (t1 - t0)) < 1e-9
    assert 15.0 < s.duration_s < 60.0, s.duration_s
    first, last = s.ping_numbers
    assert last > first
    assert s.source == line() and s.warnings == [] and s.has_svp is False
    assert repr(s).startswith("<wobble.Survey from ") and f"{PINGS} pings" in repr(s)
    same = wobble.Survey(Path(line()))
    assert same.soundings == s.soundings
    wbs = wobble.read_survey(REPO / "fixtures" / "combined.wbs")
    assert wbs.pings > 0 and wbs.soundings > 0 and wbs.source.endswith("combined.wbs")


def test_survey_and_functions_pickle():
    s = wobble.read_survey(line())
    back = pickle.loads(pickle.dumps(s))
    assert (back.pings, back.soundings, back.time_span, back.source) == (s.pings, s.soundings, s.time_span, s.source)
    assert pickle.loads(pickle.dumps(wobble.calibrate)) is wobble.calibrate
    err = pickle.loads(pickle.dumps(wobble.WobbleError("x")))
    assert isinstance(err, wobble.WobbleError) and str(err) == "x"


def test_calibrate_matches_the_cli_from_path_and_survey():
    want = cli_calibration(line(), Path(_LINE["tmp"]) / "cli.json")
    from_path = wobble.calibrate(line())
    assert_same_calibration(from_path, want, "calibrate(path)")
    assert from_path == want, "the dict is not calibration.json"
    s = pickle.loads(pickle.dumps(wobble.read_survey(line())))
    assert_same_calibration(wobble.calibrate(s), want, "calibrate(unpickled Survey)")
    two = wobble.calibrate(line(), solve="latency,roll_scale", method="none", seed=2)
    assert two["solved"] == ["latency_s", "roll_scale"], two["solved"]
    assert two["parameters"]["lever_arm_error_x_m"] == 0.0


def test_errors_carry_the_cli_messages():
    tmp = Path(line()).parent
    missing = str(tmp / "no-such-line")
    p = cli("calibrate", missing, "--out", os.devnull, "--quiet", check=False)
    assert p.returncode == 1
    try:
        wobble.calibrate(missing)
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert isinstance(e, ValueError)
        assert p.stderr.strip() == f"error: {e}", (p.stderr, str(e))
    short = wobble.simulate(tmp / "short", pings=30, beams=32)
    junk = tmp / "junk.all"
    junk.write_bytes(b"not a Kongsberg file" * 8)
    for bad, start in [(short, f"calibrating {short}: cannot calibrate: "), (junk, f"reading Kongsberg .all file {junk}")]:
        p = cli("calibrate", bad, "--out", os.devnull, "--quiet", check=False)
        try:
            wobble.calibrate(bad)
            raise AssertionError("no error")
        except wobble.WobbleError as e:
            assert str(e).startswith(start), str(e)
            assert p.stderr.strip() == f"error: {e}", (p.stderr, str(e))
    for kwargs, words in [
        ({"method": "sa"}, "unknown method `sa` (expected de, ga or none)"),
        ({"solve": "latency,pitch"}, "unknown parameter `pitch`"),
        ({"surface": "cubic"}, "expected plane or quadric"),
    ]:
        try:
            wobble.calibrate(missing, **kwargs)
            raise AssertionError("no error")
        except wobble.WobbleError as e:
            assert words in str(e), str(e)
    try:
        wobble.calibrate(42)
        raise AssertionError("no error")
    except TypeError as e:
        assert "expected a wobble.Survey or a path" in str(e)


def test_apply_matches_the_cli():
    tmp = Path(_LINE["tmp"])
    cal_path = tmp / "apply-cal.json"
    cal = cli_calibration(line(), cal_path)
    cli("apply", line(), "--calibration", cal_path, "--out", tmp / "s.csv", "--crs", "local")
    # The `# CRS:` comment, then the header.
    want = np.loadtxt(tmp / "s.csv", delimiter=",", skiprows=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = wobble.apply(line(), cal)
        from_file = wobble.apply(wobble.read_survey(line()), str(cal_path))
    assert sorted(got) == ["beam", "depth_m", "east_m", "north_m", "ping"]
    assert got["ping"].dtype == np.uint64 and got["beam"].dtype == np.uint32 and got["depth_m"].dtype == np.float64
    assert len(got["ping"]) == len(want), (len(got["ping"]), len(want))
    assert np.array_equal(got["ping"], want[:, 0]) and np.array_equal(got["beam"], want[:, 1])
    for i, key in enumerate(["north_m", "east_m", "depth_m"], start=2):
        assert np.max(np.abs(got[key] - want[:, i])) <= 0.5e-4 + 1e-9, key  # the CSV has 4 decimals
        assert np.array_equal(got[key], from_file[key])
    try:
        wobble.apply(line(), {"format": "wobble-truth/1", "parameters": {}})
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "unknown format `wobble-truth/1`" in str(e)


def test_calibrate_releases_the_gil():
    done = threading.Event()
    result = {}

    def work():
        try:
            result["cal"] = wobble.calibrate(line())
        finally:
            done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    ticks = 0
    while not done.is_set():
        # Pure Python: runs only while the calibration has the GIL released.
        sum(range(2000))
        ticks += 1
    t.join()
    seconds = time.perf_counter() - start
    assert "cal" in result
    # Held GIL: a handful of ticks (switch interval 5 ms); released: thousands.
    assert ticks > 200 * seconds, f"{ticks} ticks in {seconds:.2f} s"


def test_read_survey_chooses_the_receive_head():
    try:
        wobble.read_survey(line(), head=2)
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "no RX head 2" in str(e), str(e)
    dual = REPO.parent / "shared" / "data" / "all" / "em2040_0077_20221109_123655_Belgica.all"
    if not dual.exists():
        assert os.environ.get("CI") != "true", f"{dual} not found: CI needs the shared sample files"
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        heads = [wobble.read_survey(dual, head=h) for h in (1, 2)]
        assert wobble.Survey(dual, head=2).soundings == heads[1].soundings
        try:
            wobble.read_survey(dual, head=3)
            raise AssertionError("no error")
        except wobble.WobbleError as e:
            assert "RX head 3 requested, the file has 2" in str(e), str(e)
    assert all(h.soundings > 0 for h in heads)
    assert heads[0].soundings != heads[1].soundings or heads[0].warnings != heads[1].warnings


def test_read_survey_takes_an_installation():
    xtf = REPO.parent / "shared" / "data" / "xtf" / "r2sonic2026_0009_150708_R2Testing.xtf"
    if not xtf.exists():
        assert os.environ.get("CI") != "true", f"{xtf} not found: CI needs the shared sample files"
        return
    try:
        wobble.read_survey(xtf)
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "ref_below_waterline_m" in str(e), str(e)
    with tempfile.TemporaryDirectory() as tmp:
        inst = Path(tmp) / "installation.json"
        inst.write_text('{"format": "wobble-interchange/1", "ref_below_waterline_m": 0.3}')
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = wobble.read_survey(xtf, installation=inst)
            assert wobble.Survey(xtf, installation=str(inst)).soundings == s.soundings
    assert s.pings == 921
    assert any("ref_below_waterline_m" in w for w in s.warnings), s.warnings


def test_calibrate_split_half_matches_the_cli():
    out = workdir("split") / "cli.json"
    cli("calibrate", line(), "--split-half", "--out", out, "--quiet")
    want = json.loads(Path(out).read_text())
    got = wobble.calibrate(line(), split_half=True)
    assert_same_calibration(got, want, "split_half=True")
    assert got["split_half"] == want["split_half"], (got["split_half"], want["split_half"])
    assert len(got["split_half"]["checks"]) >= 1


def test_calibrate_site_matches_the_cli():
    site = workdir("site")
    cli("simulate-site", site, "--lines", "2", "--pings", "200", "--sand-waves", "0.3,25,100", "--roughness-m", "0.05")
    lines = [site / "line1", site / "line2"]
    out = site / "cli.json"
    cli("calibrate", *lines, "--joint", "--out", out, "--quiet")
    want = json.loads(Path(out).read_text())
    got = wobble.calibrate_site([str(lines[0]), wobble.read_survey(lines[1])])
    for key, w in want["parameters"].items():
        assert rel_close(got["parameters"][key], w), f"site: {key} = {got['parameters'][key]!r}, the CLI says {w!r}"
    for key in ("kind", "cell_m", "smoothing_m", "nodes"):
        assert got["seabed_surface"][key] == want["seabed_surface"][key], key
    # One flow for both: the whole document, each line's own calibration too.
    assert got == want, "calibrate_site's dict is not the CLI's calibration.json"
    assert [p["line"] for p in got["per_line"]] == [str(x) for x in lines], got["per_line"]
    assert abs(got["parameters"]["latency_s"] - 0.010) < 3e-4, got["parameters"]["latency_s"]
    # The same site simulated from Python: the same files as the CLI's.
    from_python = workdir("site_py")
    dirs = wobble.simulate_site(from_python, pings=200, roughness_m=0.05, sand_waves=(0.3, 25.0, 100.0))
    assert [Path(d).name for d in dirs] == ["line1", "line2"], dirs
    for name in ("line1/beams.csv", "line2/attitude.csv", "truth.json"):
        assert (from_python / name).read_bytes() == (site / name).read_bytes(), name
    # One line cannot determine the site errors, on the CLI or here.
    p = cli("calibrate", lines[0], "--joint", "--solve", "site", "--out", os.devnull, "--quiet", check=False)
    try:
        wobble.calibrate_site([str(lines[0])], solve="site")
        raise AssertionError("site errors of one line accepted")
    except wobble.WobbleError as e:
        assert "need a calibration site" in str(e), str(e)
        assert p.stderr.strip() == f"error: {e}", (p.stderr, str(e))


def small_site(name):
    """A reciprocal pair of 120 pings over sand waves: the line directories."""
    return wobble.simulate_site(workdir(name), pings=120, beams=64, sand_waves=(0.2, 25.0, 100.0))


def test_calibrate_site_with_planes_is_the_cli_joint_planes_mode():
    lines = small_site("site_planes")
    out = Path(lines[0]).parent / "cli.json"
    cli("calibrate", *lines, "--joint", "--surface", "plane", "--method", "none", "--out", out, "--quiet")
    want = json.loads(out.read_text())
    got = wobble.calibrate_site(lines, surface="plane", method="none")
    assert got == want, "surface='plane' is not `--joint --surface plane`"
    assert "seabed_surface" not in got and len(got["per_line"]) == 2, sorted(got)
    assert got["solved"] == ["latency_s", "roll_scale", "yaw_misalignment_deg", "lever_arm_error_x_m",
                             "lever_arm_error_y_m"], got["solved"]
    # The shared surface's document differs: the modes are not the same run.
    site = wobble.calibrate_site(lines, method="none", solve="latency,roll_scale")
    assert "seabed_surface" in site and site["parameters"] != got["parameters"]
    try:
        wobble.calibrate_site(lines, surface="cubic")
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "expected plane, quadric or seabed" in str(e), str(e)


def test_calibrate_site_reads_every_receive_head():
    lines = small_site("site_heads")
    out = Path(lines[0]).parent / "cli.json"
    cli("calibrate", *lines, "--joint", "--head", "all", "--surface", "plane", "--method", "none", "--out", out,
        "--quiet")
    want = json.loads(out.read_text())
    got = wobble.calibrate_site(lines, head="all", surface="plane", method="none")
    assert got == want, "head='all' is not `--head all`"
    assert got["lines"] == [f"{line} (head 1)" for line in lines], got["lines"]
    surveys = [s for line in lines for s in wobble.read_surveys(line)]
    assert [s.source for s in surveys] == got["lines"], [s.source for s in surveys]
    assert wobble.calibrate_site(surveys, surface="plane", method="none") == want
    assert [s.source for s in wobble.read_surveys(lines[0], head=1)] == [lines[0]]
    try:
        wobble.calibrate_site(lines, head="both")
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "`both` is not a receive head" in str(e), str(e)
    dual = REPO.parent / "shared" / "data" / "all" / "em2040_0077_20221109_123655_Belgica.all"
    if not dual.exists():
        assert os.environ.get("CI") != "true", f"{dual} not found: CI needs the shared sample files"
        return
    # Both heads of a dual-head file read and calibrated together: the same
    # refusal, in the same words, as the CLI's (these 4 s are too short).
    p = cli("calibrate", dual, "--head", "all", "--joint", "--out", os.devnull, "--quiet", check=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert len(wobble.read_surveys(dual)) == 2
        try:
            wobble.calibrate_site([dual], head="all")
            raise AssertionError("no error")
        except wobble.WobbleError as e:
            assert "too few pings" in str(e), str(e)
            assert p.stderr.strip().endswith(f"error: {e}"), (p.stderr, str(e))


def test_calibrate_site_of_lines_apart_is_planes_with_the_cli_note():
    tmp = workdir("site_apart")
    lines = [
        wobble.simulate(tmp / "a", seed=2, pings=200, beams=64, line_centre=(0.0, 0.0)),
        wobble.simulate(tmp / "b", seed=4, pings=200, beams=64, line_centre=(3000.0, 3000.0)),
    ]
    p = cli("calibrate", *lines, "--joint", "--method", "none", "--out", tmp / "cli.json", "--quiet")
    note = next(line for line in p.stdout.splitlines() if line.startswith("note: "))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = wobble.calibrate_site(lines, method="none")
    assert [str(w.message) for w in caught] == [note[len("note: "):]], [str(w.message) for w in caught]
    assert got == json.loads((tmp / "cli.json").read_text())
    assert "seabed_surface" not in got
    try:
        wobble.calibrate_site(lines, method="none", surface="seabed")
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert str(e).startswith("site calibration: line 1 shares only"), str(e)


def test_calibrate_writes_the_corrected_installation_as_the_cli():
    tmp = workdir("out_installation")
    cli("calibrate", line(), "--method", "none", "--out", tmp / "cal.json", "--out-installation",
        tmp / "cli.json", "--quiet")
    got = wobble.calibrate(line(), method="none", out_installation=tmp / "py.json")
    assert got == json.loads((tmp / "cal.json").read_text())
    for name in ("{}.json", "{}.remaining.json"):
        a, b = tmp / name.format("py"), tmp / name.format("cli")
        assert a.read_bytes() == b.read_bytes(), f"{a.name} differs from the CLI's {b.name}"
    remaining = json.loads((tmp / "py.remaining.json").read_text())
    assert remaining["parameters"]["lever_arm_error_x_m"] == 0.0
    assert remaining["parameters"]["latency_s"] == got["parameters"]["latency_s"]
    # The values the CLI prints, as a dict.
    values = wobble.installation_values(line(), got)
    assert values == wobble.installation_values(wobble.read_survey(line()), tmp / "cal.json")
    assert values["remaining"] == remaining, (values["remaining"], remaining)
    corrected = json.loads((tmp / "py.json").read_text())
    assert values["lever_arm_tx_m"]["corrected"] == corrected["lever_arm_tx_m"], values["lever_arm_tx_m"]
    assert values["mount_tx_deg"] is None and values["surface_sound_speed_error_m_per_s"] is None
    printed = cli("calibrate", line(), "--method", "none", "--out", os.devnull, "--quiet").stdout
    ms = values["latency_s"] * 1e3
    assert f"motion-sensor time delay: {ms:+.2f} ms" in printed, (ms, printed)
    assert f"scale the sensor's roll by {1.0 / values['roll_scale']:.5f}" in printed, printed
    try:
        wobble.installation_values(line(), {"format": "wobble-calibration/1", "parameters": got["parameters"]})
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "no `solved` parameters" in str(e), str(e)
    lines = small_site("site_installation")
    cli("calibrate", *lines, "--joint", "--surface", "plane", "--method", "none", "--out", tmp / "site.json",
        "--out-installation", tmp / "site-cli.json", "--quiet")
    wobble.calibrate_site(lines, surface="plane", method="none", out_installation=tmp / "site-py.json")
    for name in ("site-{}.json", "site-{}.remaining.json"):
        a, b = tmp / name.format("py"), tmp / name.format("cli")
        assert a.read_bytes() == b.read_bytes(), f"{a.name} differs from the CLI's {b.name}"


def test_calibrate_writes_the_selection_report_as_the_cli():
    tmp = workdir("selection_report")
    cli("calibrate", line(), "--flat-area", "--method", "none", "--selection-report", tmp / "cli.json",
        "--out", tmp / "cal.json", "--quiet")
    got = wobble.calibrate(line(), flat_area=True, method="none", selection_report=tmp / "py.json")
    assert got == json.loads((tmp / "cal.json").read_text())
    assert (tmp / "py.json").read_bytes() == (tmp / "cli.json").read_bytes()
    report = json.loads((tmp / "py.json").read_text())
    assert 0 < report["soundings_kept"] <= report["soundings_before"] and report["cells"], sorted(report)
    lines = small_site("site_selection_report")
    wobble.calibrate_site(lines, surface="plane", flat_area=True, method="none", selection_report=tmp / "site.json")
    cli("calibrate", *lines, "--joint", "--surface", "plane", "--flat-area", "--method", "none",
        "--selection-report", tmp / "site-cli.json", "--out", os.devnull, "--quiet")
    assert (tmp / "site.json").read_bytes() == (tmp / "site-cli.json").read_bytes()
    try:
        wobble.calibrate(line(), selection_report=tmp / "none.json")
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "selection_report needs flat_area=True" in str(e), str(e)
    assert not (tmp / "none.json").exists()


def same_files(ours, theirs, what):
    """Every file under `ours` has the bytes of the one under `theirs`."""
    names = sorted(p.relative_to(ours) for p in Path(ours).rglob("*") if p.is_file())
    assert names == sorted(p.relative_to(theirs) for p in Path(theirs).rglob("*") if p.is_file()), what
    for name in names:
        assert (Path(ours) / name).read_bytes() == (Path(theirs) / name).read_bytes(), f"{what}: {name} differs"


def test_simulate_takes_every_line_option_of_the_cli():
    tmp = workdir("simulate_options")
    wobble.simulate(
        tmp / "py", seed=4, pings=40, beams=32, sand_waves=(0.2, 20.0), bank=(0.5, 30.0, 10.0), seabed_seed=5,
        line_centre=(10.0, -5.0), origin=(50.5, 3.2), heading_deg=45.0, speed_ms=3.0, motion_scale=1.2,
        max_steer_deg=70.0, boresight_roll_deg=0.3, boresight_heading_deg=-0.4, sss_error_m_per_s=2.0,
    )
    cli(
        "simulate", tmp / "cli", "--seed", 4, "--pings", 40, "--beams", 32, "--sand-waves", "0.2,20",
        "--bank", "0.5,30,10", "--seabed-seed", 5, "--line-centre=10,-5", "--origin", "50.5,3.2",
        "--heading-deg", 45, "--speed-ms", 3, "--motion-scale", 1.2, "--max-steer-deg", 70,
        "--boresight-roll-deg", 0.3, "--boresight-heading-deg=-0.4", "--sss-error-m-per-s", 2,
    )
    same_files(tmp / "py", tmp / "cli", "simulate with the new options")
    assert (tmp / "py" / "origin.json").exists()
    truth = json.loads((tmp / "py" / "truth.json").read_text())
    assert truth["parameters"]["surface_sound_speed_error_m_per_s"] == 2.0, truth["parameters"]


def test_simulate_takes_an_installation_from_an_input():
    tmp = workdir("simulate_installation")
    fixture = REPO / "fixtures" / "combined.wbs"
    inst = tmp / "installation.json"
    inst.write_text('{"format": "wobble-interchange/1", "ref_below_waterline_m": 0.3}')
    wobble.simulate(tmp / "py", pings=30, installation_from=fixture, installation=inst)
    cli("simulate", tmp / "cli", "--pings", 30, "--installation-from", fixture, "--installation", inst)
    same_files(tmp / "py", tmp / "cli", "simulate with installation_from")
    try:
        wobble.simulate(tmp / "none", installation_from=tmp / "no-such-input")
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        p = cli("simulate", tmp / "none", "--installation-from", tmp / "no-such-input", check=False)
        assert p.stderr.strip() == f"error: {e}", (p.stderr, str(e))


def test_simulate_site_takes_every_option_of_the_cli():
    tmp = workdir("simulate_site_options")
    dirs = wobble.simulate_site(
        tmp / "py", pattern="star", lines=3, pings=30, beams=24, sonar="em1002", turn_s=30.0, svp=True,
        noise_fraction=0.0005, depth_m=60.0, heading_deg=10.0,
    )
    assert [Path(d).name for d in dirs] == ["line1", "line2", "line3"], dirs
    cli(
        "simulate-site", tmp / "cli", "--pattern", "star", "--lines", 3, "--pings", 30, "--beams", 24,
        "--sonar", "em1002", "--turn-s", 30, "--svp", "--noise-fraction", 0.0005, "--depth-m", 60,
        "--heading-deg", 10,
    )
    same_files(tmp / "py", tmp / "cli", "simulate_site with the new options")


def test_calibrate_takes_the_selection_options_of_the_cli():
    out = workdir("selection") / "cli.json"
    cli(
        "calibrate", line(), "--beam-angles", "10:60", "--max-across-m", 40, "--pings", "20:180",
        "--method", "none", "--out", out, "--quiet",
    )
    want = json.loads(Path(out).read_text())
    got = wobble.calibrate(line(), beam_angles=(10.0, 60.0), max_across_m=40.0, pings=(20, 180), method="none")
    assert_same_calibration(got, want, "beam_angles, max_across_m")
    assert got["soundings_used"] < wobble.calibrate(line(), method="none")["soundings_used"]
    try:
        wobble.calibrate(line(), beam_angles=(60.0, 10.0))
        raise AssertionError("no error")
    except wobble.WobbleError as e:
        assert "need 0 ≤ MIN < MAX ≤ 90" in str(e), str(e)


def test_calibrate_site_takes_the_selection_options_of_the_cli():
    site = workdir("site_selection")
    lines = wobble.simulate_site(site, pings=120, beams=64, sand_waves=(0.2, 25.0, 100.0))
    out = site / "cli.json"
    solve = "latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y"
    cli("calibrate", *lines, "--joint", "--symmetric", "--beam-angles", "5:65", "--method", "none",
        "--solve", solve, "--out", out, "--quiet")
    want = json.loads(Path(out).read_text())
    got = wobble.calibrate_site(lines, symmetric=True, beam_angles=(5.0, 65.0), method="none", solve=solve)
    for key, w in want["parameters"].items():
        assert rel_close(got["parameters"][key], w), f"site: {key} = {got['parameters'][key]!r}, the CLI says {w!r}"
    assert got["soundings_used"] == want["soundings_used"]


def test_unknown_or_mistyped_options_are_type_errors():
    tmp = workdir("bad_options")
    for call, words in [
        (lambda: wobble.simulate(tmp / "x", pingz=3), "simulate() got an unexpected keyword argument 'pingz'"),
        (lambda: wobble.simulate(tmp / "x", pings="many"), "argument 'pings'"),
        (lambda: wobble.simulate_site(tmp / "x", split_half=True), "unexpected keyword argument 'split_half'"),
        (lambda: wobble.calibrate(line(), cell_m=2.0), "calibrate() got an unexpected keyword argument 'cell_m'"),
        (lambda: wobble.calibrate_site([line(), line()], split_half=True), "unexpected keyword argument 'split_half'"),
    ]:
        try:
            call()
            raise AssertionError(f"no error, expected {words}")
        except TypeError as e:
            assert words in str(e), str(e)
    for call, words in [
        (lambda: wobble.simulate(tmp / "x", sonar="em712"), "unknown sonar `em712`"),
        (lambda: wobble.simulate(tmp / "x", sand_waves=(0.2,)), "invalid sand_waves"),
        (lambda: wobble.simulate_site(tmp / "x", pattern="ring"), "unknown pattern `ring`"),
        (lambda: wobble.calibrate_site([line(), line()], cell_m=-1.0), "invalid cell_m `-1`"),
    ]:
        try:
            call()
            raise AssertionError(f"no error, expected {words}")
        except wobble.WobbleError as e:
            assert words in str(e), str(e)


TESTS = [v for k, v in list(globals().items()) if k.startswith("test_") and callable(v)]


def run(tests):
    """Runs the tests; returns (passed, failed)."""
    passed = failed = 0
    for t in tests:
        start = time.perf_counter()
        try:
            t()
            passed += 1
            print(f"PASS {t.__name__} ({time.perf_counter() - start:.1f} s)", flush=True)
        except Exception:  # noqa: BLE001 — report every failure, keep going
            failed += 1
            print(f"FAIL {t.__name__}\n{traceback.format_exc()}", flush=True)
    return passed, failed


if __name__ == "__main__":
    with tempfile.TemporaryDirectory(prefix="wobble-api-") as WORK:
        p, f = run(TESTS)
    print(f"{p} passed, {f} failed")
    sys.exit(1 if f else 0)

