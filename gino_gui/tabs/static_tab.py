"""Static windows & denoising tab: the record on top (gyros and accelerometers, the static
windows as green regions), and below it one page a task (:mod:`.static_pages`): the static
windows, denoising with spectra, bias polynomial with residuals, Allan deviation, static
drift."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QSplitter, QTabWidget, QVBoxLayout

from gino.units import DEG

from .. import plots
from ..state.static import StaticState
from . import Tab, scrolled
from .static_pages.allan import AllanPage
from .static_pages.bias import BiasPage
from .static_pages.denoise import DenoisePage
from .static_pages.drift import DriftPage
from .static_pages.windows import WindowsPage


class StaticTab(Tab):
    KEY = "static"
    TITLE = "Static && denoising"

    def __init__(self, window):
        super().__init__(window)
        self.state = StaticState(self.session)
        self.record = plots.plot_widget("Gyroscopes (drag the green static windows)", "deg/s")
        self.record_accel = plots.plot_widget("Accelerometers", "m/s²")
        plots.link_x([self.record, self.record_accel])
        self.listen(self._show_record, self.session.events.data)
        self.windows_page = WindowsPage(self)
        self.denoise_page = DenoisePage(self)
        self.bias_page = BiasPage(self)
        self.allan_page = AllanPage(self)
        self.drift_page = DriftPage(self)
        self.pages = QTabWidget()
        for page in (self.windows_page, self.denoise_page, self.bias_page, self.allan_page,
                     self.drift_page):
            self.pages.addTab(scrolled(page), page.TITLE)
        top = QSplitter(Qt.Orientation.Vertical)
        top.addWidget(self.record)
        top.addWidget(self.record_accel)
        top.addWidget(self.pages)
        top.setSizes([230, 190, 440])
        QVBoxLayout(self).addWidget(top)
        self.show_all()

    def view_range(self) -> tuple[float, float]:
        """The time span (s) visible on the record."""
        (x0, x1), _ = self.record.getPlotItem().getViewBox().viewRange()
        return x0, x1

    def _show_record(self) -> None:
        plots.clear(self.record)
        plots.clear(self.record_accel)
        origin = self.session.time_origin()
        for p in (self.record, self.record_accel):
            plots.set_time_origin(p, origin)
        imu = self.session.imu
        if imu is None:
            return
        gyro, accel = imu.rates()
        for k, axis in enumerate("xyz"):
            plots.fast_curve(self.record, imu.time_s, gyro[:, k] / DEG, plots.AXIS_COLOURS[k],
                             axis)
            plots.fast_curve(self.record_accel, imu.time_s, accel[:, k], plots.AXIS_COLOURS[k],
                             axis)
