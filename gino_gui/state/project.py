"""Save and open a project (``.h5``) through :mod:`gino.project`.

The project holds the run file (every setting of every tab is in it), the input arrays as
loaded, the last alignment and processing result; the GUI-only extras (the calibration
session, the Allan analysis, the detection thresholds) go in its ``extras`` group.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .session import Session


def save_project(session: Session, path) -> Path:
    from gino.project import save_project as core_save
    path = Path(path)
    core_save(path, session.config(), imu=session.imu, gnss=tuple(session.gnss),
              reference=session.reference, result=session.result,
              alignment=session.alignment)
    return path


@dataclass
class LoadedProject:
    """A project read on a worker, applied to the session on the GUI thread."""

    run: dict
    run_path: Path | None
    imu: object
    gnss: list
    reference: object
    result: object
    alignment: object

    def apply(self, session: Session) -> None:
        session.replace_run(self.run, self.run_path)
        session.imu = self.imu
        session.gnss = list(self.gnss)
        session.reference = self.reference
        session.result = self.result
        session.alignment = self.alignment


def load_project_job(path):
    path = Path(path)

    def job(progress, should_stop):
        from gino.project import load_project
        p = load_project(path)
        return LoadedProject(run=p.run.data, run_path=p.run.path, imu=p.imu, gnss=list(p.gnss),
                             reference=p.reference, result=p.result, alignment=p.alignment)
    return job
