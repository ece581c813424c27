"""Save and open a project (``.h5``) through :mod:`gino.project`.

The project holds the run file (every setting of every tab is in it), the input arrays as
loaded, the last alignment and processing result, and the GUI's extras: the static windows
with their labels, the calibration session, the bias and Allan fits, the current tab.
Reopening restores every tab as it was.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .session import Session


def save_project(session: Session, path, current_tab: int = 0) -> Path:
    """Write the session as a project, atomically (an existing file stays intact on error)."""
    from gino.project import save_project as core_save
    path = Path(path)
    extras = dict(session.extras)
    extras["static_windows"] = list(session.static_windows)
    extras["inspect"] = dict(session.inspect)
    extras["current_tab"] = int(current_tab)
    if session.inputs is not None:
        extras["gnss_outages"] = [list(w) for w in session.inputs.gnss_outages]
    core_save(path, session.config(), imu=session.imu, gnss=tuple(session.gnss),
              reference=session.reference, result=session.result,
              alignment=session.alignment, extras=extras)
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
    extras: dict = field(default_factory=dict)

    @property
    def current_tab(self) -> int:
        return int(self.extras.get("current_tab", 0))

    def apply(self, session: Session) -> None:
        extras = dict(self.extras)
        session.replace_run(self.run, self.run_path)
        session.imu = self.imu
        session.gnss = list(self.gnss)
        session.reference = self.reference
        session.result = self.result
        session.alignment = self.alignment
        session.static_windows = list(extras.pop("static_windows", session.static_windows))
        session.inspect = dict(extras.pop("inspect", {}))
        session.extras = extras
        session.extras.pop("current_tab", None)


def load_project_job(path):
    path = Path(path)

    def job(progress, should_stop):
        from gino.project import load_project
        p = load_project(path)
        return LoadedProject(run=p.run.data, run_path=p.run.path, imu=p.imu, gnss=list(p.gnss),
                             reference=p.reference, result=p.result, alignment=p.alignment,
                             extras=dict(p.extras))
    return job
