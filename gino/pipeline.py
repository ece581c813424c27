"""One run, end to end: load, preprocess, align, integrate, write.

The CLI (``gino process``) and the GUI both go through these functions, so a run saved
from the GUI is reproduced exactly by ``gino process RUN.toml``.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .engines import get_engine
from .errors import InputError
from .preprocess.spikes import Spikes
from .progress import ProgressFn, StopFn, check_stop, report, sub_progress
from .result import Result
from .types import GnssData, ImuData, ImuErrorModel, StaticWindow, Trajectory


@dataclass(frozen=True, eq=False)
class RunInputs:
    """Everything an engine needs, loaded and preprocessed.

    Attributes
    ----------
    imu : ImuData
        Calibrated, denoised IMU samples inside the processing window.
    gnss : tuple of GnssData
        One per antenna (lever arm set), inside the window, simulated outages removed.
    error_model : ImuErrorModel
        The IMU's 1-sigma error model (grade profile with ``[imu.errors]`` overrides).
    static_windows : tuple of StaticWindow
        Stationary windows given in the run file (engines may detect more).
    imu_raw : ImuData
        The IMU samples as read, before preprocessing and windowing.
    gnss_all : tuple of GnssData
        The antennas as read, outages included (for plots and evaluation).
    reference : Trajectory or None
        A reference trajectory to compare with (``[reference]`` of the run file).
    gnss_outages : tuple of (float, float)
        The simulated outage windows that were removed from ``gnss``.
    warnings : tuple of str
        What the readers found suspicious but could work around (duplicated epochs dropped,
        gaps, partial IMU/GNSS overlap), each naming its file.
    imu_spikes : gino.preprocess.spikes.Spikes or None
        The IMU samples beyond the sensor range that were removed and bridged.
    """

    imu: ImuData
    gnss: tuple[GnssData, ...]
    error_model: ImuErrorModel
    static_windows: tuple[StaticWindow, ...] = ()
    imu_raw: ImuData | None = None
    gnss_all: tuple[GnssData, ...] = ()
    reference: Trajectory | None = None
    gnss_outages: tuple[tuple[float, float], ...] = ()
    warnings: tuple[str, ...] = ()
    imu_spikes: Spikes | None = None


def remove_outages(gnss: GnssData, outages) -> GnssData | None:
    """``gnss`` without the epochs inside any ``[start, end]`` window; None if none left."""
    keep = np.ones(len(gnss), bool)
    for t0, t1 in outages:
        keep &= ~((gnss.time_s >= t0) & (gnss.time_s <= t1))
    return gnss.select(keep) if keep.any() else None


def select_window(inputs: RunInputs, start_s: float | None, end_s: float | None) -> RunInputs:
    """Restrict IMU and GNSS to ``[start_s, end_s]`` (None = open)."""
    t0 = -np.inf if start_s is None else float(start_s)
    t1 = np.inf if end_s is None else float(end_s)
    t = inputs.imu.time_s
    n = int(np.searchsorted(t, t1, side="right") - np.searchsorted(t, t0, side="left"))
    if n < 2:         # checked first: an ImuData of fewer samples would refuse in its words
        raise InputError(
            f"processing window [{start_s}, {end_s}] holds {max(n, 0)} IMU samples; the "
            f"IMU record spans {t[0]:.3f} to {t[-1]:.3f} s")
    # a slice of the increasing epochs: views, so a long run's windows copy no IMU data
    imu = inputs.imu.between(t0, t1)
    gnss = []
    for g in inputs.gnss:
        k = (g.time_s >= t0) & (g.time_s <= t1)
        if k.all():
            gnss.append(g)
        elif k.any():
            gnss.append(g.select(k))
    return replace(inputs, imu=imu, gnss=tuple(gnss))


def load_inputs(run, progress: ProgressFn = None) -> RunInputs:
    """Read and preprocess everything a run file names.

    Parameters
    ----------
    run : gino.runfile.RunConfig
        A validated run.
    progress : callable, optional
    """
    from . import io as gio
    from .grades import error_model
    from .preprocess import prepare_imu
    from .preprocess.spikes import remove_spikes

    report(progress, 0.0, "reading IMU")
    imu_report = gio.LoadReport()
    imu_raw = gio.read_imu(run, imu_report)
    report(progress, 0.4, "reading GNSS")
    gnss_reports: list = []
    gnss_all = tuple(gio.read_gnss(run, gnss_reports))
    warnings = [f"{Path(r.path).name}: {w}" if r.path else w
                for r in (imu_report, *gnss_reports) for w in r.warnings]
    warnings += gio.check_spans(imu_raw, gnss_all)
    warnings = list(run.warnings) + warnings
    reference = gio.read_reference(run)
    report(progress, 0.6, "preprocessing IMU")
    model = error_model(run.imu.grade, run.imu.errors)
    imu, spikes = remove_spikes(imu_raw, model)
    imu = prepare_imu(imu, run)
    proc = run.processing
    outages = proc.gnss_outages
    gnss = tuple(g for g in (remove_outages(g, outages) for g in gnss_all) if g is not None)
    inputs = RunInputs(imu=imu, gnss=gnss, error_model=model,
                       static_windows=tuple(run.static.static_windows()), imu_raw=imu_raw,
                       gnss_all=gnss_all, reference=reference, gnss_outages=outages,
                       warnings=tuple(warnings), imu_spikes=spikes)
    inputs = select_window(inputs, proc.start_s, proc.end_s)
    check_output_rate(run.output.rate_hz, inputs.imu)
    check_deliverables(run, inputs)
    report(progress, 1.0, "inputs ready")
    return inputs


def check_output_rate(rate_hz: float, imu: ImuData) -> None:
    """Raise :class:`InputError` naming ``output.rate_hz`` when it is above the IMU rate
    (checked before processing, so that a long run does not fail when writing)."""
    from .io.resample import RATE_TOLERANCE
    if rate_hz and not rate_hz <= RATE_TOLERANCE * imu.rate_hz:
        raise InputError(f"output.rate_hz: {rate_hz:.6g} Hz is above the IMU rate "
                         f"({imu.rate_hz:.6g} Hz), the trajectory's own rate; give at most "
                         f"that, or 0 for every epoch")


def output_options(run):
    """``[output]`` of ``run`` with its file names (event file, geoid grid, layout folder)
    resolved against the run file's folder."""
    out = run.output
    paths = {k: str(run.resolve(getattr(out, k)))
             for k in ("events_file", "geoid_grid", "layout_dir") if getattr(out, k)}
    return out.replace(**paths) if paths else out


def check_deliverables(run, inputs: RunInputs) -> None:
    """Raise before processing when the deliverables cannot be written: a CRS or geoid
    grid PROJ cannot use, an epoch missing, an event file or a layout that cannot be
    read (so that a long run does not fail when writing)."""
    from .io.export import deliverable_settings
    llh = next((g.llh[0] for g in inputs.gnss if len(g)), None)
    if llh is None:
        return
    deliverable_settings(output_options(run), run.output.formats, llh)


def process(run, progress: ProgressFn = None, should_stop: StopFn = None,
            inputs: RunInputs | None = None) -> tuple[Result, RunInputs]:
    """Process a run: align, integrate with the engine the run file names (restarting from
    GNSS after long IMU gaps, :mod:`gino.segments`), then check the solution (:mod:`gino.qc`).

    Returns the result (its ``summary["qc"]`` holds the verdict, ``quality`` the class of
    every epoch) and the inputs it was computed from.  A failed verdict is not an exception:
    the result is complete, for inspection.
    """
    from .alignment import align
    from .qc import run_qc
    from .report import compare_with_reference
    from .segments import run_in_segments

    t_start = time.perf_counter()
    if inputs is None:
        inputs = load_inputs(run, sub_progress(progress, 0.0, 0.1))
    fit = check_engine_fit(run, inputs)
    check_stop(should_stop)
    report(progress, 0.1, "aligning")
    alignment = align(inputs, run)
    check_stop(should_stop)
    engine = get_engine(run.engine)
    result, restarts = run_in_segments(engine, inputs, alignment.initial, run.engine_options,
                                       run.qc.imu_gap_bridge_s,
                                       sub_progress(progress, 0.15, 0.93), should_stop)
    check_stop(should_stop)
    report(progress, 0.94, "quality control")
    t_qc = time.perf_counter()
    qc = run_qc(result, inputs, run.qc, restarts)
    summary = dict(result.summary)
    summary.update(engine=result.engine, alignment=alignment.to_dict(),
                   n_imu=len(inputs.imu), n_gnss=[len(g) for g in inputs.gnss],
                   n_outliers=len(result.outliers),
                   warnings=list(inputs.warnings) + ([fit.reason] if fit.reason else [])
                   + list(result.summary.get("warnings", ())))
    if restarts:
        summary["restarts"] = [r.to_dict() for r in restarts]
    summary["qc"] = qc.to_dict()
    summary["qc_time_s"] = round(time.perf_counter() - t_qc, 3)
    if inputs.reference is not None:
        report(progress, 0.96, "comparing with the reference")
        summary["reference"] = compare_with_reference(result.trajectory, inputs.reference)
    summary["process_time_s"] = round(time.perf_counter() - t_start, 3)
    report(progress, 1.0, "done")
    return replace(result, summary=summary, quality=qc.quality), inputs


def check_engine_fit(run, inputs: RunInputs):
    """The :class:`gino.engines.fit.EngineFit` of the run's engine; raises
    :class:`InputError` with its reason when the engine does not fit the data."""
    from .engines.fit import UNFIT, engine_fit
    fit = engine_fit(run.engine, len(inputs.gnss_all or inputs.gnss), run.engine_options)
    if fit.level == UNFIT:
        raise InputError(fit.reason)
    return fit


def output_dir(run, out_dir=None) -> Path:
    """The output folder: ``out_dir`` when given, else ``[output] dir`` of the run file."""
    return Path(out_dir) if out_dir is not None else run.resolve(run.output.dir)


def check_output_dir(out: Path) -> None:
    """Raise :class:`InputError` unless ``out`` is, or can be created as, a writable folder.

    Called before processing so that a long run does not fail at the very end.
    """
    out = Path(out)
    probe = out
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise InputError(f"output folder {out}: {probe} exists and is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(f"output folder {out}: {probe} is not writable")


def write_outputs(result: Result, run, out_dir=None, inputs: RunInputs | None = None,
                  writer: str = "gino process", layout_dir=None) -> list[Path]:
    """Write the formats of ``[output] formats`` (``trajectory.csv`` always) and
    ``summary.json`` as one output set (:mod:`gino.io.outputset`).

    Every file is written into a staging folder and the set replaces the folder's
    previous one only when it is complete, so a failure, a kill or a full disk leaves
    either the previous outputs or the new ones, never a partial file nor a mix.
    ``inputs`` (optional) goes into the ``project`` format; ``layout_dir`` is the folder
    of the saved layouts (the GUI's; default ``[output] layout_dir`` or the user's
    configuration folder).  Returns the paths written.
    """
    from .io.atomic import atomic_write
    from .io.export import write_formats
    from .io.outputset import output_set

    out = output_dir(run, out_dir)
    check_output_dir(out)
    formats = run.output.formats
    with output_set(out, writer) as stage:
        staged = write_formats(result.trajectory, stage, formats,
                               rate_hz=run.output.rate_hz, options=output_options(run),
                               quality=result.quality, layout_dir=layout_dir)
        if "project" in formats:
            from .project import save_project
            staged.append(save_project(stage / "project.h5", run, inputs=inputs,
                                       result=result))
        with atomic_write(stage / "summary.json") as f:
            json.dump(result.summary, f, indent=2, default=_json_default)
        staged.append(stage / "summary.json")
    return [out / p.name for p in staged]


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
