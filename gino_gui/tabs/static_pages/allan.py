"""Static & denoising › Allan deviation: the Allan deviation of the record or of one static
window with the fitted noise terms, usable as the run's IMU error model (``[imu.errors]``)."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox, QFormLayout, QPushButton, QWidget

from gino.units import DEG

from ... import plots
from ...dialogs import message
from ...state.integration import ERROR_KEYS
from ...state.static import allan_curves
from . import report_panel, side_by_side, window_items


class AllanPage(QWidget):
    TITLE = "Allan deviation"

    def __init__(self, tab):
        super().__init__()
        self.tab = tab
        self.state = tab.state
        self.window = QComboBox()
        # the longest static window until the user chooses: the whole record of a run mixes
        # the motion into the noise (a bias instability of thousands of deg/h)
        self.chosen = False
        self.window.activated.connect(lambda *_: setattr(self, "chosen", True))
        compute = QPushButton("Compute Allan deviation")
        compute.clicked.connect(lambda *_: self.compute())
        use = QPushButton("Use the fitted terms as the IMU error model")
        use.clicked.connect(lambda *_: self.use())
        self.info = report_panel()
        f = QFormLayout()
        f.addRow("Data", self.window)
        f.addRow(compute)
        f.addRow(use)
        f.addRow(self.info)
        self.gyro_plot = plots.plot_widget("Gyro Allan deviation", "σ(τ) (deg/h)", "τ (s)")
        self.accel_plot = plots.plot_widget("Accel Allan deviation", "σ(τ) (m/s²)", "τ (s)")
        for p in (self.gyro_plot, self.accel_plot):
            plots.log_axes(p)
        side_by_side(self, f, self.gyro_plot, self.accel_plot)
        ev = tab.session.events
        tab.listen(self.show_windows, ev.data, ev.static)
        tab.listen(self.show_allan, ev.allan, ev.data)

    @message.guarded("Could not compute the Allan deviation.")
    def compute(self) -> None:
        self.tab.run_job("Allan deviation", self.state.allan_job(self.window.currentData()),
                         self.state.apply_allan, "Could not compute the Allan deviation.")

    @message.guarded("Could not use the Allan fit.")
    def use(self) -> None:
        terms, notes = self.state.allan_to_error_model()
        if not terms:
            message.show_info(self, "Compute the Allan deviation first.")
            return
        self.info.appendPlainText(
            "Used as the IMU error model of the run (Integration tab): "
            + ", ".join(_label(k) for k in terms) + "." + "".join(f"\n{n}." for n in notes))

    def show_windows(self) -> None:
        """The data to analyse: the whole record or one window (the user's choice kept, else
        the longest window)."""
        current = self.window.currentData()
        windows = self.state.windows
        self.window.clear()
        self.window.addItem("whole record", None)
        for text, i in window_items(windows):
            self.window.addItem(text, i)
        if windows and not self.chosen:
            current = max(range(len(windows)), key=lambda i: windows[i].end_s - windows[i].start_s)
        if current is not None and current < len(windows):
            self.window.setCurrentIndex(current + 1)

    def show_allan(self) -> None:
        plots.clear(self.gyro_plot)
        plots.clear(self.accel_plot)
        a = self.tab.session.allan
        if a is None:
            self.info.setPlainText("")
            return
        for plot, ad, fits, scale in ((self.gyro_plot, a.gyro, a.gyro_fit, 3600 / DEG),
                                      (self.accel_plot, a.accel, a.accel_fit, 1.0)):
            for k, (tau, adev, fit) in enumerate(allan_curves(ad, fits)):
                c = plots.AXIS_COLOURS[k]
                plots.fast_curve(plot, tau, adev * scale, c, "xyz"[k], symbol="o",
                                 symbolSize=4, symbolBrush=c, symbolPen=None)
                plots.fast_curve(plot, tau, fit * scale, c, width=1,
                                 style=Qt.PenStyle.DashLine)
        self.info.setPlainText("Fitted (worst axis):\n" + "\n".join(
            f"{_label(k)}: {v:.4g}" for k, v in a.errors_table().items()))


def _label(key: str) -> str:
    """An error-model term as the Integration tab's table names it, with its unit."""
    return dict(ERROR_KEYS).get(key, key)
