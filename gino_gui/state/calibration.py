"""Calibration tab state: a calibration session (six-face or multi-position), its static
windows assigned to faces, the estimate, and "apply to this run" (``[imu.calibration]``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from .session import Session

FACES = ("x+", "x-", "y+", "y-", "z+", "z-")
METHODS = ("six-face", "multi-position")


@dataclass
class CalibrationSession:
    """The calibration record being worked on (``Session.calibration``)."""

    path: str = ""
    imu: object = None
    windows: list = field(default_factory=list)
    lat_deg: float = 45.0
    h_m: float = 0.0
    method: str = "six-face"
    result: object = None
    site_note: str = ""


def read_session(path):
    """The IMU record of a calibration session: a run file (its ``[imu]``; no ``[[gnss]]``
    needed) or a KF-GINS IMU file."""
    from gino import io as gio
    from gino.errors import GinoError, InputError
    from gino.io.detect import detect_format
    p = Path(path)
    if p.suffix.lower() == ".toml":
        from gino.runfile import load_run
        try:
            return gio.read_imu(load_run(p, need_gnss=False))
        except GinoError as exc:
            exc.as_written = True   # the session's file, not the run on the Data tab
            raise
    found = detect_format(p)
    if found != "kfgins-imu":
        raise InputError(f"{p.name} is not a KF-GINS IMU file (detected: {found}); open the "
                         f"session's run file instead, which says how to read it: a run file "
                         f"of only [imu] (columns, units, a second file for the gyros), as "
                         f"the user guide's examples/xsens_multipos.toml")
    from gino.io.kfgins import read_imu
    return read_imu(p)


def session_site(path, gnss) -> tuple[float, float, str] | None:
    """Latitude (deg), height (m) and where they come from for a calibration session:
    the GNSS of the session's run file, else the GNSS of the run loaded on the Data tab
    (gravity and the Earth rate depend on them; None: the user types them)."""
    import numpy as np
    p = Path(path)
    if p.suffix.lower() == ".toml":
        from gino import io as gio
        from gino.errors import GinoError
        from gino.runfile import load_run
        try:
            found = gio.read_gnss(load_run(p, need_gnss=False))
        except (GinoError, OSError):
            found = ()
        if found:
            lat, _, h = found[0].llh[0]
            return float(np.degrees(lat)), float(h), f"from the GNSS of {p.name}"
    if gnss:
        lat, _, h = gnss[0].llh[0]
        return float(np.degrees(lat)), float(h), "from the GNSS of the run on the Data tab"
    return None


class CalibrationState:
    def __init__(self, session: Session):
        self.session = session

    @property
    def cal(self) -> CalibrationSession:
        return self.session.calibration

    def load_job(self, path):
        gnss = list(self.session.gnss)

        def job(progress, should_stop):
            return str(Path(path).resolve()), read_session(path), session_site(path, gnss)
        return job

    def apply_loaded(self, value) -> None:
        path, imu, site = value
        old = self.cal
        lat, h, note = (old.lat_deg, old.h_m, "") if site is None else site
        self.session.calibration = CalibrationSession(path=path, imu=imu, lat_deg=lat, h_m=h,
                                                      method=old.method, site_note=note)
        self.session.calibration_applied = None
        self.session.events.calibration.emit()

    def set_site(self, lat_deg: float, h_m: float) -> None:
        self.cal.lat_deg, self.cal.h_m = float(lat_deg), float(h_m)
        self.cal.site_note = "typed in"
        self.session.events.calibration_site.emit()

    def set_method(self, method: str) -> None:
        self.cal.method = method
        self.session.events.calibration_site.emit()

    def detect_job(self, **options):
        imu = self.require_imu()

        def job(progress, should_stop):
            from gino.preprocess.calibration import assign_faces
            from gino.preprocess.static import detect_static_windows
            return assign_faces(imu, detect_static_windows(imu, **options))
        return job

    def apply_windows(self, windows) -> None:
        self.cal.windows = list(windows)
        self.cal.result = None
        self.session.events.calibration.emit()

    def set_face(self, index: int, face: str) -> None:
        w = self.cal.windows
        w[index] = replace(w[index], label=face)
        self.cal.result = None
        self.session.events.calibration.emit()

    def move_window(self, index: int, start_s: float, end_s: float) -> None:
        from gino.preprocess.static import edit_window
        self.cal.windows = edit_window(self.cal.windows, index, start_s, end_s)
        self.session.events.calibration.emit()

    def calibrate_job(self):
        cal = self.cal
        imu = self.require_imu()
        windows = list(cal.windows)
        lat, h, method = math.radians(cal.lat_deg), cal.h_m, cal.method
        grade = self.session.run.get("imu", {}).get("grade")

        def job(progress, should_stop):
            from gino.preprocess import calibration, multipos
            if method == "six-face":
                from gino.grades import load_grade
                model = load_grade(grade) if grade else None
                result = calibration.six_face(imu, windows, lat, h, error_model=model)
                notes = ()
            else:
                mp = multipos.multi_position(imu, windows,
                                             gravity_mps2=calibration.local_gravity(lat, h))
                result = mp.calibration
                notes = mp.describe()
            return replace(result, messages=tuple(result.messages) + notes), result.apply(imu)
        return job

    def apply_result(self, value) -> None:
        result, calibrated = value
        self.cal.result = result
        self.session.calibration_applied = calibrated
        self.session.events.calibration.emit()

    def apply_to_run(self) -> dict:
        """Store the estimate as the run's ``[imu.calibration]``."""
        from gino.errors import InputError
        if self.cal.result is None:
            raise InputError("no calibration yet: detect the windows and press Calibrate")
        table = self.cal.result.to_table()
        self.session.section("imu")["calibration"] = table
        self.session.events.settings.emit()
        return table

    def require_imu(self):
        from gino.errors import InputError
        if self.cal.imu is None:
            raise InputError("no calibration session loaded: open its run or IMU file first")
        return self.cal.imu


def result_rows(result) -> list[tuple[str, str, str, float, float | None]]:
    """(sensor, axis, quantity, value, σ) rows in display units (σ None: not estimated)."""
    import numpy as np
    from gino.units import DEG_H, MGAL, PPM
    rows = []
    for name, bias, bsd, mat, ssd, unit, bunit in (
            ("accel", result.accel_bias, result.accel_bias_sd, result.accel_matrix,
             result.accel_scale_sd, MGAL, "mGal"),
            ("gyro", result.gyro_bias, result.gyro_bias_sd, result.gyro_matrix,
             result.gyro_scale_sd, DEG_H, "deg/h")):
        scale = 1.0 / np.diag(mat) - 1.0
        for k, axis in enumerate("xyz"):
            sd = None if bsd is None else float(bsd[k]) / unit
            sc_sd = None if ssd is None or not np.isfinite(ssd[k]) else float(ssd[k]) / PPM
            rows.append((name, axis, f"bias ({bunit})", float(bias[k]) / unit, sd))
            rows.append((name, axis, "scale (ppm)", float(scale[k]) / PPM, sc_sd))
    return rows


def _register_project_types() -> None:
    """The project file stores a calibration session through this codec (the core does not
    know GUI types; see :mod:`gino.codecs`)."""
    from gino.codecs import register
    register(CalibrationSession)


_register_project_types()
