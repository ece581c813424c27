"""Results tab: attitude, position, velocity with σ bands, differences from a reference,
drift in outages, the E/N track coloured by σ, innovations and outliers; PNG/SVG export."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtWidgets import (QComboBox, QHBoxLayout, QHeaderView, QLabel, QPushButton,
                               QTableWidget, QTableWidgetItem, QTabWidget, QVBoxLayout,
                               QWidget)

from .. import plots
from ..dialogs import files, message
from ..state import results as rs
from . import Tab

MAX_TRACK_POINTS = 20000


def _quality_row(layout: pg.GraphicsLayoutWidget, row: int, link) -> pg.PlotItem:
    """A thin plot under a time axis for the quality bar (classes 1-6, green to red)."""
    bar = layout.addPlot(row=row, col=0)
    bar.setMaximumHeight(34)
    bar.hideAxis("left")
    bar.hideAxis("bottom")
    bar.setMouseEnabled(x=True, y=False)
    bar.setYRange(0.0, 1.0, padding=0.0)
    bar.setXLink(link)
    bar.setToolTip("quality class per epoch: 1 (green, best) … 6 (red, unusable)")
    return bar


def _show_quality(bar: pg.PlotItem, result) -> None:
    bar.clear()
    found = None if result is None else rs.quality_bar(result)
    if found is not None:
        plots.quality_bar(bar, *found, rs.QUALITY_COLOURS)


class _Stack(pg.GraphicsLayoutWidget):
    """Three plots stacked on one time axis (seconds since the start) with a linked cursor
    that tells the GPS time of week, one curve a plot, named by its axis (no legend), and
    the quality bar under them."""

    def __init__(self, titles):
        super().__init__()
        self.plots = []
        for i, t in enumerate(titles):
            p = plots.time_plot(self, i, title=t)
            if self.plots:
                p.setXLink(self.plots[0])
            self.plots.append(p)
        self.plots[-1].setLabel("bottom", plots.TIME_LABEL)
        self.quality = _quality_row(self, len(titles), self.plots[0])
        self.cursor = None

    def clear_plots(self):
        for p in self.plots:
            p.clear()
        self.quality.clear()

    def show_quality(self, result) -> None:
        _show_quality(self.quality, result)

    def set_origin(self, origin):
        for p in self.plots:
            plots.set_time_origin(p, origin)

    def show_series(self, series: rs.Series, outages=(), colour_from: int = 0):
        """One plot per column of ``series``; the plots it has no column for are hidden."""
        self.clear_plots()
        m = len(series.labels)
        for k, p in enumerate(self.plots):
            p.setVisible(k < m)
            p.showLabel("bottom", k == m - 1)
        self.plots[m - 1].setLabel("bottom", plots.TIME_LABEL)
        for k, p in zip(range(m), self.plots):
            c = plots.AXIS_COLOURS[(k + colour_from) % 3]
            if series.sd is not None:
                plots.sigma_band(p, series.time_s, series.values[:, k], series.sd[:, k], c)
            x, y = series.time_s, series.values[:, k]
            connect = "all"
            if series.labels[k] == "heading" and series.unit == "deg":
                # no vertical line across the plot where the heading passes 0/360 deg
                x, y = plots.break_at_wraps(x, y)
                connect = "finite"
            plots.fast_curve(p, x, y, c, series.labels[k], connect=connect)
            p.setLabel("left", f"{series.labels[k]} ({series.unit})")
            plots.spans(p, outages)
        self._cursor()

    def _cursor(self):
        self.cursor = plots.LinkedCursor(self.scene(), self.plots)


class ResultsTab(Tab):
    KEY = "results"
    TITLE = "Results"

    def __init__(self, window):
        super().__init__(window)
        self.views = QTabWidget()
        self.att = _Stack(["roll", "pitch", "heading"])
        self.pos = _Stack(["north", "east", "down"])
        self.vel = _Stack(["velocity north", "velocity east", "velocity down"])
        self.err_pos = _Stack(["north error", "east error", "down error"])
        self.err_att = _Stack(["roll error", "pitch error", "heading error"])
        self.track = pg.GraphicsLayoutWidget()
        self.track_plot = self.track.addPlot(title="Track (E/N) coloured by horizontal σ")
        self.track_plot.setAspectLocked(True)
        plots.plain_axes(self.track_plot)
        self.track_plot.showGrid(x=True, y=True, alpha=0.25)
        self.track_plot.setLabel("bottom", "east (m)")
        self.track_plot.setLabel("left", "north (m)")
        self.innov = pg.GraphicsLayoutWidget()
        self.innov_plots: list = []
        self.drift = QTableWidget(0, 7)
        self.drift.setHorizontalHeaderLabels(["outage start (s)", "end (s)", "max horiz (m)",
                                              "max vert (m)", "max roll (°)", "max pitch (°)",
                                              "max heading (°)"])
        self.drift.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        self.drift.verticalHeader().setVisible(False)
        ref = QWidget()
        rv = QVBoxLayout(ref)
        rv.setContentsMargins(0, 0, 0, 0)
        self.ref_note = QLabel("Load a reference trajectory (truth, another run) on the Data "
                               "tab to see the differences.")
        self.ref_note.setWordWrap(True)
        rv.addWidget(self.ref_note)
        rv.addWidget(self.err_pos, 3)
        self.drift_label = QLabel("Drift during GNSS outages")
        rv.addWidget(self.drift_label)
        drift_row = QHBoxLayout()
        drift_row.addWidget(self.drift, 3)
        self.drift_plot = plots.plot_widget("Horizontal error since the outage began",
                                            "horizontal error (m)", "time in the outage (s)")
        drift_row.addWidget(self.drift_plot, 2)
        rv.addLayout(drift_row, 1)
        self._show_comparison(False)
        eng = QWidget()
        ev = QVBoxLayout(eng)
        ev.setContentsMargins(0, 0, 0, 0)
        self.series_choice = QComboBox()
        self.series_choice.currentIndexChanged.connect(lambda *_: self._show_engine_series())
        row = QHBoxLayout()
        row.addWidget(QLabel("Engine series (e.g. forward − smoothed separation, sensor biases)"))
        row.addWidget(self.series_choice, 1)
        ev.addLayout(row)
        self.eng = _Stack(["x", "y", "z"])
        ev.addWidget(self.eng)
        for w, t in ((self.att, "Attitude"), (self.pos, "Position"), (self.vel, "Velocity"),
                     (ref, "Position error"), (self.err_att, "Attitude error"),
                     (self.track, "Track"), (self.innov, "Innovations"), (eng, "Engine series")):
            self.views.addTab(w, t)
        self.png = QPushButton("Save plot as PNG…")
        self.png.clicked.connect(lambda *_: self.export_plot("png"))
        self.svg = QPushButton("Save plot as SVG…")
        self.svg.clicked.connect(lambda *_: self.export_plot("svg"))
        self.info = QLabel("Run the integration to see results.")
        self.banner = QLabel()
        self.banner.setWordWrap(True)
        self.banner.setVisible(False)
        bar = QHBoxLayout()
        bar.addWidget(self.info, 1)
        bar.addWidget(self.png)
        bar.addWidget(self.svg)
        lay = QVBoxLayout(self)
        lay.addWidget(self.banner)
        lay.addLayout(bar)
        lay.addWidget(self.views)
        ev = self.session.events
        self.listen(self._show_result, ev.result, ev.data)
        self.show_all()

    def current_view(self) -> pg.GraphicsView:
        w = self.views.currentWidget()
        if isinstance(w, pg.GraphicsView):
            return w
        return self.eng if self.views.currentIndex() == self.views.count() - 1 else self.err_pos

    @message.guarded("Could not save the plot.")
    def export_plot(self, kind: str, path: str | None = None) -> Path | None:
        if path is None:
            name = self.views.tabText(self.views.currentIndex()).lower().replace(" ", "_")
            path = files.save_file(self, "Save plot", f"{name}.{kind}",
                                   "PNG images (*.png)" if kind == "png" else "SVG (*.svg)")
        if not path:
            return None
        return plots.save_image(self.current_view(), path, kind)

    def _show_result(self) -> None:
        result = self.session.result
        for s in (self.att, self.pos, self.vel, self.err_pos, self.err_att, self.eng):
            s.clear_plots()
        self.track_plot.clear()
        self.innov.clear()
        self.innov_plots = []
        self.drift.setRowCount(0)
        plots.clear(self.drift_plot)
        self._banner(result)
        if result is None:
            self.info.setText("Run the integration to see results.")
            return
        traj = result.trajectory
        outages = [tuple(w) for w in self.session.gnss_outages]
        self.info.setText(f"{result.engine}: {len(traj)} epochs, {len(result.outliers)} "
                          f"outliers; {len(outages)} simulated outages")
        origin = self.session.time_origin()
        for stack in (self.att, self.pos, self.vel, self.err_pos, self.err_att, self.eng):
            stack.set_origin(origin)
        self.att.show_series(rs.attitude(traj), outages)
        self.pos.show_series(rs.position(traj), outages)
        self.vel.show_series(rs.velocity(traj), outages)
        self._track(traj)
        self._innovations(result)
        self._reference(traj, outages)
        self._outages = outages
        current = self.series_choice.currentData()
        self.series_choice.blockSignals(True)
        self.series_choice.clear()
        for name in rs.plottable_series(result):
            self.series_choice.addItem(rs.series_label(name), name)
        if current and self.series_choice.findData(current) >= 0:
            self.series_choice.setCurrentIndex(self.series_choice.findData(current))
        self.series_choice.blockSignals(False)
        self._show_engine_series()
        for s in (self.att, self.pos, self.vel, self.err_pos, self.err_att):
            s.show_quality(result)
        if self.innov_plots:
            _show_quality(_quality_row(self.innov, len(self.innov_plots),
                                       self.innov_plots[0]), result)

    def _banner(self, result) -> None:
        found = None if result is None else rs.qc_banner(result)
        self.banner.setVisible(found is not None)
        if found is not None:
            verdict, text = found
            self.banner.setText(text)
            self.banner.setStyleSheet(f"QLabel {{ background: {rs.VERDICT_COLOURS[verdict]}; "
                                      f"padding: 6px; border-radius: 3px; }}")

    def choose_series(self, name: str) -> None:
        """Show engine series ``name`` (e.g. "separation_ned_m")."""
        self.series_choice.setCurrentIndex(self.series_choice.findData(name))

    def _show_engine_series(self) -> None:
        result = self.session.result
        name = self.series_choice.currentData()
        self.eng.clear_plots()
        if result is None or not name:
            return
        self.eng.show_series(rs.engine_series(result, name), getattr(self, "_outages", ()))
        self.eng.show_quality(result)
        for k, p in enumerate(self.eng.plots):
            p.setTitle(rs.series_label(name) if k == 0 else None)

    def _track(self, traj) -> None:
        p = rs.position(traj)
        sd = rs.horizontal_sd(traj)
        sl = rs.thin(len(traj), MAX_TRACK_POINTS)
        e, n = p.values[sl, 1], p.values[sl, 0]
        self.track_plot.plot(e, n, pen=pg.mkPen((150, 150, 150), width=1))
        if sd is not None:
            s = sd[sl]
            lo, hi = float(s.min()), float(s.max())
            cmap = pg.colormap.get("viridis")
            frac = (s - lo) / (hi - lo) if hi > lo else np.zeros_like(s)
            brushes = [pg.mkBrush(c) for c in cmap.map(frac, mode="qcolor")]
            self.track_plot.addItem(pg.ScatterPlotItem(e, n, size=4, pen=None, brush=brushes))
            self.track_plot.setTitle(f"Track (E/N): horizontal σ from {lo:.3f} m (dark) to "
                                     f"{hi:.3f} m (yellow)")

    def _innovations(self, result) -> None:
        """One plot per measurement type: normalised innovations per component, rejected
        observations as red crosses."""
        series = sorted(result.innovations.items())
        origin = self.session.time_origin()
        for row, (name, inn) in enumerate(series):
            labels = rs.component_labels(name, inn.components)
            bad = ~np.asarray(inn.accepted, bool)
            key = [(plots.AXIS_COLOURS[j % 3], "&#9679;", comp) for j, comp in enumerate(labels)]
            if bad.any():
                key.append(("red", "&#10005;", "rejected"))
            p = plots.time_plot(self.innov, row, title=plots.keyed_title(
                f"{rs.innovation_title(name)}: innovation / predicted σ", key))
            plots.set_time_origin(p, origin)
            if self.innov_plots:
                p.setXLink(self.innov_plots[0])
            self.innov_plots.append(p)
            z = inn.normalised
            for j, comp in enumerate(labels):
                plots.scatter(p, inn.time_s, z[:, j], plots.AXIS_COLOURS[j % 3], comp)
            if bad.any():
                p.plot(np.repeat(inn.time_s[bad], z.shape[1]), z[bad].ravel(), pen=None,
                       symbol="x", symbolSize=10, symbolPen="r", symbolBrush="r",
                       name="rejected")
        others = [o for o in result.outliers if o.source not in result.innovations]
        if others:
            p = plots.time_plot(self.innov, len(series), title="Other outliers (test value)")
            plots.set_time_origin(p, origin)
            p.plot([o.time_s for o in others], [o.statistic for o in others], pen=None,
                   symbol="x", symbolPen="r", symbolSize=10)
            self.innov_plots.append(p)
        if self.innov_plots:
            self.innov_plots[-1].setLabel("bottom", plots.TIME_LABEL)
            self.innov_cursor = plots.LinkedCursor(self.innov.scene(), self.innov_plots)

    def _show_comparison(self, shown: bool) -> None:
        """The error plots and the outage table only with a reference (empty axes of no
        data would show a meaningless time range)."""
        for w in (self.err_pos, self.drift_label, self.drift, self.drift_plot):
            w.setVisible(shown)

    def _reference(self, traj, outages) -> None:
        self.err_att.plots[0].setTitle("roll error")
        ref = self.session.reference
        if ref is None and self.session.inputs is not None:
            ref = self.session.inputs.reference
        found = None if ref is None else rs.comparison(traj, ref)
        if found is None:
            self.ref_note.setText("Load a reference trajectory (truth, another run) on the "
                                  "Data tab to see the differences." if ref is None else
                                  "The reference has no epoch in common with the solution.")
            self._show_comparison(False)
            self.err_att.plots[0].setTitle("roll error: load a reference on the Data tab")
            return
        self._show_comparison(True)
        # an empty table and empty axes would look like a failure: say how to get the drift
        self.drift.setVisible(bool(outages))
        self.drift_plot.setVisible(bool(outages))
        self.drift_label.setText(
            "Drift during GNSS outages" if outages else
            "Drift during GNSS outages: none simulated (Integration tab › GNSS outage "
            "simulation removes the GNSS in chosen windows; run again to see the drift)")
        pos_err, att_err = rs.errors(found)
        stats = found.summary()
        ratio = ("" if "rms_error_over_sd_ned" not in stats else
                 "; RMS error/σ N E D " + " ".join(f"{v:.2g}"
                                                   for v in stats["rms_error_over_sd_ned"]))
        what = rs.reference_words(ref, self.session.run.get("reference", {}))
        self.ref_note.setText(f"Solution minus {what}, σ bands from the solution. "
                              f"Horizontal RMS {stats['rms_horizontal_m']:.3g} m, max "
                              f"{stats['max_horizontal_m']:.3g} m, vertical RMS "
                              f"{stats['rms_vertical_m']:.3g} m over {stats['n']} epochs"
                              f"{ratio}.")
        self.err_pos.show_series(pos_err, outages)
        if found.has_attitude:
            self.err_att.show_series(att_err, outages)
        else:
            self.err_att.plots[0].setTitle("roll error: the reference has no attitude")
        for k, c in enumerate(rs.outage_curves(found, outages)):
            plots.fast_curve(self.drift_plot, c["dt_s"], c["horizontal_m"],
                             plots.ANTENNA_COLOURS[k % 3], f"outage at {c['start_s']:.0f} s")
        rows = found.outage_drift(outages)
        self.drift.setRowCount(len(rows))
        keys = ("start_s", "end_s", "max_horizontal_m", "max_vertical_m", "max_roll_deg",
                "max_pitch_deg", "max_heading_deg")
        for i, row in enumerate(rows):
            for j, k in enumerate(keys):
                text = (f"{row[k]:.1f}" if j < 2 else f"{row[k]:.4g}" if np.isfinite(row[k])
                        else "—")
                self.drift.setItem(i, j, QTableWidgetItem(text))
