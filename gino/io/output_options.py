"""The output formats and the ``[output]`` table, declared once.

:data:`OUTPUT_FORMATS` lists what ``[output] formats`` (and ``gino export --formats``)
accepts, with the files each writes (``facts["files"]``); :class:`OutputOptions` the keys
of ``[output]``.  The writers are :mod:`gino.io.export` and :func:`gino.pipeline.write_outputs`.
"""

from __future__ import annotations

from ..settings import Choice, Options, Registry, Strs, declare, setting
from ..settings.check import fail
from ..settings.ranges import RATE_HZ, TIME_S

OUTPUT_FORMATS = Registry("output.formats", [
    Choice("csv", "trajectory.csv", "position, velocity, attitude and their sigmas at every "
           "output epoch (always written)", facts={"files": ("trajectory.csv",)}),
    Choice("pos-att", "Position and attitude ASCII files",
           "the thesis' two text files: position (geographic, ECEF, velocity) and attitude, "
           "each with sigmas and a header naming every column and unit",
           facts={"files": ("trajectory_pos.txt", "trajectory_att.txt")}),
    Choice("sbet", "Applanix SBET + smrmsg",
           "binary trajectory and sigmas read by POSPac-based and LiDAR software",
           facts={"files": ("sbet.out", "smrmsg.out")}),
    Choice("kml", "KML track", "the track for Google Earth", facts={"files": ("trajectory.kml",)}),
    Choice("utm", "Projected coordinates",
           "easting, northing in a projected CRS (crs or epsg; default the UTM zone of the "
           "start), ellipsoidal height", facts={"files": ("trajectory_utm.csv",)}),
    Choice("project", "GINO project (HDF5)",
           "the run, its data, the results and their covariances, reopened exactly by the GUI",
           facts={"files": ("project.h5",)}),
])


@declare("output")
class OutputOptions(Options):
    """``[output]``: where the results go, in which formats, at which epochs."""

    dir: str = setting("out", kind="path", label="Output folder",
                       help="relative to the run file")
    formats: Strs = setting(("csv",), choices=OUTPUT_FORMATS.names, label="Formats",
                            help="trajectory.csv is always written")
    rate_hz: float = setting(0.0, unit="Hz", **RATE_HZ, label="Output rate",
                             help="0: every epoch of the solution")
    epsg: int = setting(0, lo=0, hi=999_999, needs={"formats": ("utm",)}, label="EPSG code",
                        help="projected CRS of the 'utm' format; 0: the UTM zone of the "
                             "start")
    crs: str | None = setting(None, needs={"formats": ("utm",)}, label="CRS",
                              help="projected CRS of the 'utm' format as text (EPSG:xxxx, "
                                   "WKT or PROJ); overrides epsg")
    decimate_m: float = setting(0.0, unit="m", lo=0.0, hi=1.0e5, label="Decimation distance",
                                help="keep an epoch every this many metres travelled; 0: off")
    start_s: float | None = setting(None, unit="s", **TIME_S, label="First output epoch")
    end_s: float | None = setting(None, unit="s", **TIME_S, label="Last output epoch")

    def __post_init__(self):
        if "csv" not in self.formats:
            object.__setattr__(self, "formats", ("csv", *self.formats))

    def check(self, where: str) -> None:
        if self.start_s is not None and self.end_s is not None and not self.start_s < self.end_s:
            fail(f"{where}.end_s", "must be after start_s")
