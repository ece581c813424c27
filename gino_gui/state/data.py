"""Data tab state: the IMU, GNSS and reference files of the run, read through :mod:`gino.io`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from gino.io.formats import FORMATS, format_of_detected
from gino.io.options import QUALITY_NAMES
from gino.runfile import MAX_ANTENNAS

from .session import Session

#: The ``format`` values of each kind of file, ``auto`` first (from :mod:`gino.io.formats`).
IMU_FORMATS, GNSS_FORMATS, REFERENCE_FORMATS = (FORMATS[k].names()
                                                for k in ("imu", "gnss", "reference"))


#: What a detected file is, in words, for a file chosen in the wrong place.
WHAT = {"rtklib-pos": "an RTKLIB GNSS solution (.pos)", "kfgins-gnss": "a KF-GINS GNSS file",
        "kfgins-nav": "a KF-GINS navigation result (.nav)", "sbet": "an Applanix SBET",
        "smrmsg": "an Applanix smrmsg (SBET sigmas)", "trajectory-csv": "a GINO trajectory.csv",
        "rtklib-tag": "an RTKLIB time-tag file (.tag)", "imr": "a NovAtel IMR IMU file",
        "kfgins-imu": "a KF-GINS IMU file"}
#: Where a file of a detected format belongs, for that message.
BELONGS = {"rtklib-pos": "add it with “Add antenna file…” (or as the reference)",
           "kfgins-gnss": "add it with “Add antenna file…”",
           "kfgins-nav": "use it as the reference", "sbet": "use it as the reference",
           "trajectory-csv": "use it as the reference",
           "smrmsg": "choose the SBET as the reference; its smrmsg is found beside it",
           "rtklib-tag": "choose its data file, then name the .tag file in “Columns and "
                         "units…” (time tags: millisecond ticks)",
           "imr": "choose it as the IMU file", "kfgins-imu": "choose it as the IMU file"}
KIND_WORDS = {"imu": "an IMU file", "gnss": "a GNSS antenna file",
              "reference": "a reference trajectory"}


def detect(path, kind: str) -> str:
    """The run-file format of ``path`` for a file of ``kind`` (imu, gnss, reference);
    ``auto`` when the content says nothing the reader could not find out itself.

    Raises
    ------
    InputError
        When the content says the file is of another kind (a GNSS .pos chosen as the IMU
        file), naming what it is and where it belongs.
    """
    from gino.errors import InputError
    from gino.io.detect import detect_format
    found = detect_format(path)
    fmt = format_of_detected(kind, found)
    if fmt is None and found in WHAT:
        raise InputError(f"{Path(path).name} is {WHAT[found]}, not {KIND_WORDS[kind]}: "
                         f"{BELONGS[found]}")
    return fmt or "auto"


#: Choices of GNSS qualities offered (run-file lists); a run's own list is kept as it is.
QUALITY_PRESETS = {"all": QUALITY_NAMES, "fix": ("fix",), "fix-float": ("fix", "float"),
                   "rtk-dgps": ("fix", "float", "dgps", "sbas")}


def quality_label(qualities) -> str:
    q = list(qualities)
    if sorted(q) == sorted(QUALITY_NAMES):
        return "all"
    if q == ["fix"]:
        return "fix only"
    return " + ".join(q)


def sd_text(sd_m) -> str:
    """``[[gnss]] sd_m`` as shown in its cell (empty: the file's σ)."""
    return "" if sd_m is None else ", ".join(f"{float(v):.4g}" for v in sd_m)


#: ``[[gnss]]`` keys of one number per solution quality, each a column of the antenna table.
BY_QUALITY_KEYS = ("sd_scale", "sd_floor_m", "sd_vel_floor_mps")


def by_quality_text(table) -> str:
    """A per-quality ``[[gnss]]`` table (``{fix = 0.02, float = 0.2}``) as its cell shows
    it: ``fix 0.02, float 0.2`` (empty: none)."""
    return ", ".join(f"{q} {float(v):.4g}" for q, v in (table or {}).items())


def parse_by_quality(text: str, what: str) -> dict | None:
    """A per-quality cell as typed (``float 0.15``, ``fix = 0.02, float: 0.2``) as its
    run-file table; empty text: None (the key removed)."""
    from gino.errors import InputError
    parts = text.replace("=", " ").replace(":", " ").replace(",", " ").replace(";", " ").split()
    if not parts:
        return None
    out = {}
    for q, v in zip(parts[0::2], parts[1::2]):
        try:
            value = float(v)
        except ValueError:
            value = math.nan
        if q not in QUALITY_NAMES or not value > 0:
            break
        out[q] = value
    else:
        if len(parts) % 2 == 0:
            return out
    raise InputError(f"{what}: expected pairs of a solution quality ({', '.join(QUALITY_NAMES)})"
                     f" and a number > 0, e.g. 'float 0.15' or 'fix 0.02, float 0.2'; got "
                     f"{text!r}")


def mounting_for_display(rpy_deg) -> list[float]:
    """The mounting angles as the ±360° fields show them: as written when inside, else
    turned by whole turns into (-180°, 180°] (the same rotation, never a clamp)."""
    out = []
    for v in rpy_deg:
        v = float(v)
        if abs(v) > 360.0:
            v = v - 360.0 * math.ceil((v - 180.0) / 360.0)
        out.append(v)
    return out


def inspection_text(session) -> str:
    """The inspection panel: what GINO understood of each file, in plain lines."""
    import numpy as np

    from .wording import gui_terms
    lines = []
    for path, rep in session.inspect.items():
        lines.append(path)
        for key, label in (("format", "format"), ("columns", "columns"), ("units", "units"),
                           ("n", "epochs"), ("t0_s", "first"), ("t1_s", "last"),
                           ("rate_hz", "rate"), ("dropped", "dropped"),
                           ("gps_week", "GPS week")):
            value = rep.get(key)
            if value in (None, [], {}, ""):
                continue
            if isinstance(value, dict):
                value = ", ".join(f"{k} {v}" for k, v in value.items())
            elif isinstance(value, (list, tuple)):
                value = ", ".join(str(v) for v in value)
            elif key == "rate_hz":
                value = f"{value:.6g} Hz"
            elif isinstance(value, float):
                value = f"{value:.3f} s of the GPS week"
            lines.append(f"  {label:9s} {value}")
        gaps = rep.get("gaps", [])
        if "n" in rep:
            lines.append(f"  gaps      {len(gaps) or 'none'}")
        for t0, length in gaps[:10]:
            lines.append(f"    at {t0:.3f} s, {length:.3f} s long")
        if len(gaps) > 10:
            lines.append(f"    ... and {len(gaps) - 10} more")
        for p in rep.get("problems", []):
            lines.append(f"  problem: {gui_terms(p)}")
        lines.append("")
    imu = session.imu
    if imu is not None and not lines:
        lines.append(f"IMU: {len(imu)} samples at {imu.rate_hz:.1f} Hz, "
                     f"{imu.time_s[0]:.3f} to {imu.time_s[-1]:.3f} s")
    for g in session.gnss:
        if not session.inspect:
            lines.append(f"{g.name}: {len(g)} epochs, {g.time_s[0]:.3f} to "
                         f"{g.time_s[-1]:.3f} s, fix {np.mean(g.quality == 1):.0%}")
    return "\n".join(lines)


@dataclass
class Loaded:
    """What a load job read (applied to the session on the GUI thread)."""

    imu: object
    gnss: list
    reference: object
    inspect: dict = field(default_factory=dict)


class DataState:
    """Edits the ``[imu]``, ``[[gnss]]`` and ``[reference]`` tables and reads the files."""

    def __init__(self, session: Session):
        self.session = session
        #: the file tables as they were when the files were last read successfully
        self.last_read: dict = {}

    # -- run-file edits --------------------------------------------------------------------
    @property
    def imu(self) -> dict:
        return self.session.section("imu")

    @property
    def antennas(self) -> list[dict]:
        return self.session.run.setdefault("gnss", [])

    def set_imu_file(self, path, fmt: str = "auto", csv: dict | None = None) -> None:
        """Use ``path`` as the IMU file; what described the previous file (its kind and
        expected rate) is reset, the reader finds them from the new one."""
        imu = self.imu
        if imu.get("file") != str(Path(path).resolve()):
            imu["kind"] = "auto"
            imu["rate_hz"] = 0.0
        imu["file"] = str(Path(path).resolve())
        imu["format"] = fmt
        if csv is not None:
            imu["csv"] = csv
        elif fmt != "csv":
            imu.pop("csv", None)
        self.session.events.data_settings.emit()

    def set_imu_option(self, key: str, value) -> None:
        self.imu[key] = value
        self.session.events.data_settings.emit()

    def set_mounting(self, index: int, value_deg: float) -> None:
        """One angle of ``[imu] sensor_to_body_rpy_deg`` (the others stay as written)."""
        rpy = [float(v) for v in self.imu.get("sensor_to_body_rpy_deg", [0.0, 0.0, 0.0])]
        rpy[index] = float(value_deg)
        self.set_imu_option("sensor_to_body_rpy_deg", rpy)

    def add_antenna(self, path, fmt: str = "auto", lever_arm_m=(0.0, 0.0, 0.0),
                    csv: dict | None = None) -> int:
        """Add an antenna file; returns its index.  At most three."""
        from gino.errors import InputError
        ants = self.antennas
        if len(ants) >= MAX_ANTENNAS:
            raise InputError(f"a run has one to three GNSS antennas; {len(ants)} are loaded "
                             f"already (remove one first)")
        used = {a.get("name") for a in ants}
        name = next(f"ant{i}" for i in range(1, 5) if f"ant{i}" not in used)
        entry = {"file": str(Path(path).resolve()), "format": fmt, "name": name,
                 "lever_arm_m": [float(v) for v in lever_arm_m]}
        if csv is not None:
            entry["csv"] = csv
        ants.append(entry)
        self.session.events.data_settings.emit()
        return len(ants) - 1

    def remove_antenna(self, index: int) -> None:
        del self.antennas[index]
        if index < len(self.session.gnss):
            del self.session.gnss[index]
        self.session.events.data.emit()

    def set_antenna(self, index: int, key: str, value) -> None:
        """Set ``[[gnss]] key`` of antenna ``index``; None removes it (its default applies)."""
        if value is None:
            self.antennas[index].pop(key, None)
        else:
            self.antennas[index][key] = value
        self.session.events.data_settings.emit()

    def set_antenna_sd(self, index: int, text: str) -> None:
        """``[[gnss]] sd_m`` from its cell: three numbers (m), or empty for the file's σ."""
        from gino.errors import InputError
        parts = text.replace(",", " ").split()
        if not parts:
            self.antennas[index].pop("sd_m", None)
            self.session.events.data_settings.emit()
            return
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) != 3 or min(values) <= 0:
            raise InputError(f"σ N, E, D: expected three numbers > 0 in metres, got {text!r}")
        self.set_antenna(index, "sd_m", values)

    def set_antenna_by_quality(self, index: int, key: str, text: str, what: str) -> None:
        """A per-quality ``[[gnss]]`` key (:data:`BY_QUALITY_KEYS`) from its cell; empty
        text removes it."""
        table = parse_by_quality(text, what)
        if table is None:
            self.antennas[index].pop(key, None)
            self.session.changed("data-settings")
        else:
            self.set_antenna(index, key, table)

    def set_reference(self, path, fmt: str = "auto") -> None:
        """Use ``path`` as the reference (None: no reference).  A GNSS solution is compared
        at its antenna: the lever arm of the run's antenna with the same file, and only
        its RTK fixes."""
        if not path:
            self.session.run.pop("reference", None)
        else:
            path = str(Path(path).resolve())
            ref = {"file": path, "format": fmt}
            if self._is_gnss(path, fmt):
                same = [a for a in self.antennas if a.get("file") == path]
                ref["lever_arm_m"] = list(same[0].get("lever_arm_m", [0.0, 0.0, 0.0])
                                          if same else [0.0, 0.0, 0.0])
                ref["qualities"] = ["fix"]
            self.session.run["reference"] = ref
        self.session.events.data_settings.emit()

    def set_reference_option(self, key: str, value) -> None:
        ref = self.session.run.get("reference")
        if ref is not None and ref.get(key) != value:
            ref[key] = value
            self.session.events.data_settings.emit()

    @staticmethod
    def _is_gnss(path, fmt: str) -> bool:
        if fmt == "auto":
            fmt = detect(path, "reference")
        return fmt in ("rtklib-pos", "kfgins")

    def reference_is_gnss(self) -> bool:
        """True when the reference is a GNSS solution (compared at its antenna)."""
        ref = self.session.run.get("reference")
        if not ref or not Path(ref.get("file", "")).is_file():
            return False
        return self._is_gnss(ref["file"], ref.get("format", "auto"))

    def set_reference_format(self, fmt: str) -> None:
        """``[reference] format`` of the reference already chosen."""
        ref = self.session.run.get("reference")
        if ref is not None and ref.get("format") != fmt:
            ref["format"] = fmt
            self.session.events.data_settings.emit()

    def snapshot(self) -> dict:
        """The file tables of the run, to :meth:`restore` when reading the new files fails."""
        import copy
        return {k: copy.deepcopy(self.session.run[k]) for k in ("imu", "gnss", "reference")
                if k in self.session.run}

    def restore(self, snap: dict) -> None:
        """Put the file tables back as they were when the files were last read."""
        import copy
        for k in ("imu", "gnss", "reference"):
            if k in snap:
                self.session.run[k] = copy.deepcopy(snap[k])
            else:
                self.session.run.pop(k, None)
        self.session.events.data_settings.emit()

    @property
    def complete(self) -> bool:
        """True when the run names an IMU file and at least one antenna."""
        return bool(self.imu.get("file")) and bool(self.antennas)

    # -- reading ---------------------------------------------------------------------------
    def load_all_job(self):
        """A job reading every file of the run (validated now, read on the worker)."""
        cfg = self.session.config()

        def job(progress, should_stop):
            from gino import io as gio
            from gino.io.checks import LoadReport
            from gino.progress import check_stop, report
            report(progress, 0.0, "reading the IMU file")
            imu_report = LoadReport()
            imu = gio.read_imu(cfg, imu_report)
            check_stop(should_stop)
            report(progress, 0.6, "reading the GNSS files")
            gnss_reports: list = []
            gnss = list(gio.read_gnss(cfg, gnss_reports))
            check_stop(should_stop)
            report(progress, 0.85, "reading the reference")
            reference = gio.read_reference(cfg)
            reports = {r.path or f"file {i}": r.to_dict()
                       for i, r in enumerate([imu_report, *gnss_reports])}
            span_warnings = gio.check_spans(imu, gnss)
            if span_warnings:
                reports["IMU and GNSS time spans"] = {"problems": span_warnings}
            report(progress, 1.0, "data loaded")
            return Loaded(imu, gnss, reference, reports)
        return job

    def apply_loaded(self, loaded: Loaded) -> None:
        self.last_read = self.snapshot()
        s = self.session
        s.imu, s.gnss, s.reference = loaded.imu, loaded.gnss, loaded.reference
        s.inspect = loaded.inspect
        s.result = None
        s.inputs = None
        s.gnss_outages = []
        s.events.data.emit()
