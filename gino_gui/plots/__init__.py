"""pyqtgraph helpers: fast curves (downsampling + clip-to-view), σ bands, linked cursors.

A 1-hour 200 Hz record is 720,000 samples per axis; curves use peak downsampling and
clip-to-view so a redraw draws a few thousand points whatever the record length.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt

pg.setConfigOptions(antialias=False, background="w", foreground="k")

#: Colours of the x/y/z (or N/E/D, roll/pitch/heading) components.
AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
ANTENNA_COLOURS = ("#1f77b4", "#ff7f0e", "#9467bd")


class FastCurve(pg.PlotDataItem):
    """A PlotDataItem with peak downsampling and clip-to-view.

    pyqtgraph 0.14 looks up the view of a clip-to-view curve while the curve is being
    removed from its plot and then finds the GraphicsView instead of a ViewBox; answering
    None there ("no ViewBox to clip to") keeps ``clear()`` working.
    """

    def fast(self) -> None:
        """Switch on downsampling and clip-to-view (after ``PlotItem.addItem``, which
        applies the plot's own, default-off, settings to every item it receives)."""
        self.setDownsampling(auto=True, method="peak")
        self.setClipToView(True)
        self.setSkipFiniteCheck(True)

    def getViewBox(self):
        vb = super().getViewBox()
        return vb if isinstance(vb, pg.ViewBox) else None


def plot_widget(title: str = "", left: str = "", bottom: str = "time (s)",
                legend: bool = True) -> pg.PlotWidget:
    """A white plot with grid, axis labels and an optional legend."""
    w = pg.PlotWidget(title=title)
    w.setMinimumHeight(120)
    item = w.getPlotItem()
    item.showGrid(x=True, y=True, alpha=0.25)
    if left:
        item.setLabel("left", left)
    if bottom:
        item.setLabel("bottom", bottom)
    if legend:
        item.addLegend(offset=(5, 5))
    return w


def fast_curve(plot, x, y, colour, name: str | None = None, width: float = 1.0,
               style=None, **kwargs) -> pg.PlotDataItem:
    """A curve that stays fast on long records (peak downsampling, clip-to-view).

    ``kwargs`` go to :class:`pyqtgraph.PlotDataItem` (``pen=None`` for markers only).
    """
    pen = pg.mkPen(colour, width=width) if style is None else pg.mkPen(colour, width=width,
                                                                        style=style)
    kwargs.setdefault("pen", pen)
    item = FastCurve(np.asarray(x), np.asarray(y), name=name, **kwargs)
    _plot_item(plot).addItem(item)
    item.fast()
    return item


def sigma_band(plot, x, centre, sd, colour, k: float = 1.0) -> pg.FillBetweenItem:
    """A translucent band centre ± k·sd behind the curve."""
    lo = fast_curve(plot, x, centre - k * sd, colour, width=0)
    hi = fast_curve(plot, x, centre + k * sd, colour, width=0)
    lo.setPen(None)
    hi.setPen(None)
    brush = pg.mkColor(colour)
    brush.setAlpha(50)
    band = pg.FillBetweenItem(lo, hi, brush=brush)
    _plot_item(plot).addItem(band)
    return band


def spans(plot, windows, colour=(255, 140, 0, 50), movable: bool = False):
    """Shaded time spans (e.g. GNSS outages) as LinearRegionItems."""
    items = []
    for t0, t1 in windows:
        r = pg.LinearRegionItem(values=(t0, t1), movable=movable,
                                brush=pg.mkBrush(colour))
        r.setZValue(-10)
        _plot_item(plot).addItem(r, ignoreBounds=True)
        items.append(r)
    return items


def clear(plot) -> None:
    _plot_item(plot).clear()


def _plot_item(plot):
    return plot.getPlotItem() if isinstance(plot, pg.PlotWidget) else plot


class LinkedCursor:
    """A vertical line on several plots that follows the mouse on any of them."""

    def __init__(self, plots):
        self.lines = []
        self.plots = list(plots)
        for p in self.plots:
            line = pg.InfiniteLine(angle=90, movable=False,
                                   pen=pg.mkPen((80, 80, 80), style=Qt.PenStyle.DashLine))
            line.setVisible(False)
            _plot_item(p).addItem(line, ignoreBounds=True)
            self.lines.append(line)
            p.scene().sigMouseMoved.connect(lambda pos, p=p: self._moved(p, pos))

    def _moved(self, plot, pos) -> None:
        vb = _plot_item(plot).getViewBox()
        if plot.sceneBoundingRect().contains(pos):
            self.set_x(vb.mapSceneToView(pos).x())

    def set_x(self, x: float) -> None:
        for line in self.lines:
            line.setVisible(True)
            line.setPos(x)

    def readd(self) -> None:
        """Put the lines back after the plots were cleared."""
        for p, line in zip(self.plots, self.lines):
            _plot_item(p).addItem(line, ignoreBounds=True)


def link_x(plots) -> None:
    """Pan and zoom the plots' time axes together."""
    first = _plot_item(plots[0])
    for p in plots[1:]:
        _plot_item(p).setXLink(first)
