"""wobble: calibrate multibeam sonar wobble errors from the flatness of the seabed.

Roll scale, latency, yaw misalignment of the motion sensor and X/Y lever-arm
errors, estimated as the ``wobble`` command line does (same inputs and seed,
same numbers). The work is done in Rust with the GIL released, and every
function takes plain paths or picklable ``Survey`` objects, so Dask (or
``concurrent.futures`` / ``multiprocessing``) can dispatch it::

    import wobble
    line = wobble.simulate("line1", seed=1, pings=400)
    cal = wobble.calibrate(line)              # the calibration.json document
    xyz = wobble.apply(line, cal)             # NumPy arrays of corrected soundings

See docs/python.md in the wobble repository.
"""

from ._wobble import (
    Survey,
    WobbleError,
    __version__,
    apply,
    calibrate,
    calibrate_site,
    installation_values,
    read_survey,
    read_surveys,
    simulate,
    simulate_site,
)

__all__ = [
    "Survey",
    "WobbleError",
    "__version__",
    "apply",
    "calibrate",
    "calibrate_site",
    "installation_values",
    "read_survey",
    "read_surveys",
    "simulate",
    "simulate_site",
]
