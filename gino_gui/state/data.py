"""Data tab state: the IMU, GNSS and reference files of the run, read through :mod:`gino.io`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .session import Session

from gino.io.formats import FORMATS, format_of_detected
from gino.runfile import MAX_ANTENNAS

#: The ``format`` values of each kind of file, ``auto`` first (from :mod:`gino.io.formats`).
IMU_FORMATS, GNSS_FORMATS, REFERENCE_FORMATS = (FORMATS[k].names()
                                                for k in ("imu", "gnss", "reference"))


def detect(path, kind: str) -> str:
    """The run-file format of ``path`` for a file of ``kind`` (imu, gnss, reference);
    ``auto`` when the content names no format of that kind."""
    from gino.io.detect import detect_format
    return format_of_detected(kind, detect_format(path)) or "auto"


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
        self.session.changed("data-settings")

    def set_imu_option(self, key: str, value) -> None:
        self.imu[key] = value
        self.session.changed("data-settings")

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
        self.session.changed("data-settings")
        return len(ants) - 1

    def remove_antenna(self, index: int) -> None:
        del self.antennas[index]
        if index < len(self.session.gnss):
            del self.session.gnss[index]
        self.session.changed("data")

    def set_antenna(self, index: int, key: str, value) -> None:
        self.antennas[index][key] = value
        self.session.changed("data-settings")

    def set_reference(self, path, fmt: str = "auto") -> None:
        if not path:
            self.session.run.pop("reference", None)
        else:
            self.session.run["reference"] = {"file": str(Path(path).resolve()), "format": fmt}
        self.session.changed("data-settings")

    def set_reference_format(self, fmt: str) -> None:
        """``[reference] format`` of the reference already chosen."""
        ref = self.session.run.get("reference")
        if ref is not None and ref.get("format") != fmt:
            ref["format"] = fmt
            self.session.changed("data-settings")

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
        self.session.changed("data-settings")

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
        s.changed("data")
