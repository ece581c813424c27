"""pyqtgraph helpers: fast curves (downsampling + clip-to-view), σ bands, linked cursors,
time axes in seconds since the start of the run, log axes labelled by decade.

A 1-hour 200 Hz record is 720,000 samples per axis; time curves use peak downsampling and
clip-to-view so a redraw draws a few thousand points whatever the record length.  x–y plots
(tracks) must not: both thin by x order, which on a track that loops cuts it to zig-zags;
:func:`xy_curve` draws them thinned by stride instead.

Data stay on the run's clock (GPS seconds of week) so that windows, regions and ranges keep
their run-file values; only the time axis *labels* count from the start of the run
(:class:`TimeAxis`), and the cursor shows both.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtGui import QImage, QPainter
from PySide6.QtSvg import QSvgGenerator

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
        # a curve broken by NaN (connect="finite") needs the check
        self.setSkipFiniteCheck(self.opts.get("connect") != "finite")

    def getViewBox(self):
        vb = super().getViewBox()
        return vb if isinstance(vb, pg.ViewBox) else None


TIME_LABEL = "time since the start (s)"


class TimeAxis(pg.AxisItem):
    """A time axis that labels seconds since ``origin`` (the start of the run) while the
    data stay in GPS seconds of week; ticks fall on round values of the elapsed time.
    ``origin`` None: a plain axis (e.g. a bias plotted against temperature)."""

    def __init__(self, orientation: str = "bottom", **kwargs):
        super().__init__(orientation, **kwargs)
        self.origin: float | None = 0.0

    def set_origin(self, origin: float | None) -> None:
        self.origin = None if origin is None else float(origin)
        self.picture = None
        self.update()

    def tickValues(self, minVal, maxVal, size):
        o = self.origin or 0.0
        levels = super().tickValues(minVal - o, maxVal - o, size)
        return [(spacing, [v + o for v in values]) for spacing, values in levels]

    def tickStrings(self, values, scale, spacing):
        o = self.origin or 0.0
        return super().tickStrings([v - o for v in values], scale, spacing)

    def describe(self, t: float) -> str:
        """The cursor's time in words: elapsed and GPS seconds of week."""
        if self.origin is None:
            return f"{t:.6g}"
        return f"{t - self.origin:.3f} s since the start = GPS {t:.3f} s of week"


class DecadeAxis(pg.AxisItem):
    """A log axis labelled at 1, 2 and 5 times the decades only (pyqtgraph labels every
    minor tick, and 3, 4, 6, 7, 8, 9 overlap)."""

    def logTickStrings(self, values, scale, spacing):
        strings = super().logTickStrings(values, scale, spacing)
        keep = []
        for v in values:
            mantissa = 10.0 ** (v - np.floor(v + 1e-9))
            keep.append(any(abs(mantissa - m) < 1e-6 * m for m in (1.0, 2.0, 5.0)))
        return [s if k else "" for s, k in zip(strings, keep)]


def legend(item, columns: int = 4):
    """A compact legend in one row at the top right, on a translucent white ground, so it
    hides as little of the curves as possible."""
    return item.addLegend(offset=(-5, 5), colCount=columns, brush=pg.mkBrush(255, 255, 255, 190),
                          labelTextSize="8pt", verSpacing=-5)


def keyed_title(title: str, key) -> str:
    """``title`` followed by a colour key (``(colour, mark, label)``, the mark as the curve
    draws it) as HTML: a key in the title takes no room from the data, where a legend
    inside the axes hides the points under it."""
    marks = "&nbsp;&nbsp;".join(f'<span style="color:{colour}">{mark}&nbsp;{label}</span>'
                                for colour, mark, label in key)
    return f"{title}&nbsp;&nbsp;&nbsp;{marks}"


def time_plot(layout, row: int, col: int = 0, title: str | None = None):
    """A PlotItem with a :class:`TimeAxis` added to a GraphicsLayoutWidget."""
    p = layout.addPlot(row=row, col=col, title=title, axisItems={"bottom": TimeAxis("bottom")})
    plain_axes(p)
    p.showGrid(x=True, y=True, alpha=0.25)
    return p


def plot_widget(title: str = "", left: str = "", bottom: str = "time (s)",
                legend_on: bool = True) -> pg.PlotWidget:
    """A white plot with grid, axis labels and an optional legend; a ``bottom`` of
    ``"time (s)"`` makes a :class:`TimeAxis` with the cursor's time in its label."""
    timed = bottom == "time (s)"
    w = pg.PlotWidget(title=title, axisItems={"bottom": TimeAxis("bottom")} if timed else None)
    w.setMinimumHeight(120)
    item = w.getPlotItem()
    plain_axes(item)
    item.showGrid(x=True, y=True, alpha=0.25)
    if left:
        item.setLabel("left", left)
    if timed:
        item.setLabel("bottom", TIME_LABEL)
        w._readout = TimeReadout(w.scene(), [item])
    elif bottom:
        item.setLabel("bottom", bottom)
    if legend_on:
        legend(item)
    return w


def set_time_origin(plot, origin: float | None) -> None:
    """Count the time axis of ``plot`` from ``origin`` (None: plain numbers)."""
    axis = _plot_item(plot).getAxis("bottom")
    if isinstance(axis, TimeAxis):
        axis.set_origin(origin)


class TimeReadout:
    """Shows the time under the mouse (elapsed and GPS seconds of week) in the bottom
    label of the plot it is over."""

    def __init__(self, scene, plot_items):
        self.plots = list(plot_items)
        scene.sigMouseMoved.connect(self._moved)

    def _moved(self, pos) -> None:
        for p in self.plots:
            if p.sceneBoundingRect().contains(pos):
                self.show(p, p.vb.mapSceneToView(pos).x())
                return

    @staticmethod
    def show(p, t: float) -> None:
        axis = p.getAxis("bottom")
        if isinstance(axis, TimeAxis) and axis.origin is not None:
            p.setLabel("bottom", f"{TIME_LABEL}   ·   cursor: {axis.describe(t)}")


def plain_axes(item) -> None:
    """Axis numbers as they are: a label "north (m) (x0.001)" puzzles a surveyor."""
    for side in ("left", "bottom"):
        item.getAxis(side).enableAutoSIPrefix(False)


def xy_curve(plot, x, y, colour, name: str | None = None, max_points: int = 50000,
             **kwargs) -> pg.PlotDataItem:
    """An x–y curve (a track) thinned by stride, never by x order."""
    x = np.asarray(x)
    step = max(1, int(np.ceil(x.size / max_points)))
    kwargs.setdefault("pen", pg.mkPen(colour, width=1.0))
    item = pg.PlotDataItem(x[::step], np.asarray(y)[::step], name=name, **kwargs)
    _plot_item(plot).addItem(item)
    return item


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


def break_at_wraps(x, y, period: float = 360.0):
    """``x, y`` with a NaN point inserted wherever ``y`` jumps by more than half a
    ``period`` (a heading passing 0/360), for a curve drawn with ``connect="finite"``:
    peak downsampling and clip-to-view keep the break, which a connect mask does not."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    k = np.flatnonzero(np.abs(np.diff(y)) > 0.5 * period) + 1
    return np.insert(x, k, 0.5 * (x[k - 1] + x[k])), np.insert(y, k, np.nan)


#: A σ band is drawn from at most this many points (its edges are smooth).
BAND_POINTS = 4000


def sigma_band(plot, x, centre, sd, colour, k: float = 1.0) -> pg.FillBetweenItem:
    """A translucent band centre ± k·sd behind the curve.

    The edges are thinned to :data:`BAND_POINTS` and not clipped to the view: a clipped
    edge keeps the range of the moment it was made, which for linked axes is wrong.
    """
    x = np.asarray(x)
    step = max(1, int(np.ceil(x.size / BAND_POINTS)))
    sl = slice(None, None, step)
    lo = pg.PlotCurveItem(x[sl], (centre - k * sd)[sl])
    hi = pg.PlotCurveItem(x[sl], (centre + k * sd)[sl])
    brush = pg.mkColor(colour)
    brush.setAlpha(50)
    band = pg.FillBetweenItem(lo, hi, brush=brush)
    band.setZValue(-1)
    _plot_item(plot).addItem(band)
    return band


def scatter(plot, x, y, colour, name: str | None = None, size: float = 3.0,
            max_points: int = 20000) -> pg.ScatterPlotItem:
    """Markers without lines, thinned to ``max_points`` (residuals, samples in windows)."""
    x = np.asarray(x)
    step = max(1, int(np.ceil(x.size / max_points)))
    item = pg.ScatterPlotItem(x[::step], np.asarray(y)[::step], size=size, pen=None,
                              brush=pg.mkBrush(colour), name=name)
    _plot_item(plot).addItem(item)
    return item


def log_axes(plot) -> None:
    """Log-log axes labelled at the decades, plain tick labels (no SI prefix)."""
    item = _plot_item(plot)
    labels = {side: item.getAxis(side).labelText for side in ("left", "bottom")}
    item.setAxisItems({side: DecadeAxis(side) for side in labels})
    item.setLogMode(x=True, y=True)
    plain_axes(item)
    item.showGrid(x=True, y=True, alpha=0.25)       # new axes, so the grid again
    for side, text in labels.items():
        item.setLabel(side, text)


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


def quality_bar(plot, edges, classes, colours) -> pg.BarGraphItem:
    """Coloured runs ``edges[i]..edges[i+1]`` of quality ``classes[i]`` (1-6) as a bar
    ``colours[class - 1]``."""
    item = pg.BarGraphItem(x0=edges[:-1], width=np.diff(edges), y0=0.0, height=1.0, pen=None,
                           brushes=[pg.mkBrush(colours[int(c) - 1]) for c in classes])
    _plot_item(plot).addItem(item)
    return item


def clear(plot) -> None:
    _plot_item(plot).clear()


def _plot_item(plot):
    return plot.getPlotItem() if isinstance(plot, pg.PlotWidget) else plot


class LinkedCursor:
    """A vertical line on every plot of a scene that follows the mouse on any of them
    (the plots of one GraphicsLayoutWidget share the time axis); the lowest plot's label
    tells the time of the line (elapsed and GPS seconds of week)."""

    def __init__(self, scene, plot_items):
        self.plots = list(plot_items)
        self.lines = []
        for p in self.plots:
            line = pg.InfiniteLine(angle=90, movable=False, pen=pg.mkPen((90, 90, 90)))
            line.setVisible(False)
            p.addItem(line, ignoreBounds=True)
            self.lines.append(line)
        scene.sigMouseMoved.connect(self._moved)

    def _moved(self, pos) -> None:
        for p in self.plots:
            if p.sceneBoundingRect().contains(pos):
                self.set_x(p.vb.mapSceneToView(pos).x())
                return

    def set_x(self, x: float) -> None:
        for line in self.lines:
            line.setVisible(True)
            line.setPos(x)
        if self.plots:
            TimeReadout.show(self.plots[-1], x)


def save_image(view, path, kind: str) -> Path:
    """Save what ``view`` (a pyqtgraph GraphicsView) shows as PNG (2x) or SVG, atomically.

    SVG goes through Qt's QSvgGenerator: pyqtgraph 0.14's SVG exporter cannot parse the
    paths Qt 6.12 writes.  Scatter markers are drawn as vector paths for SVG (their pixmap
    cache would embed one bitmap per marker: 130 MB for a 6000-point track).
    """
    from gino.io.atomic import atomic_path
    path = Path(path)
    with atomic_path(path) as tmp:
        if kind == "svg":
            scatters = [i for i in view.scene().items() if isinstance(i, pg.ScatterPlotItem)
                        and i.opts["useCache"]]
            gen = QSvgGenerator()
            gen.setFileName(str(tmp))
            gen.setSize(view.size())
            gen.setViewBox(view.rect())
            gen.setTitle(path.stem)
            for item in scatters:
                item.opts["useCache"] = False
            painter = QPainter(gen)
            try:
                view.render(painter)
            finally:
                painter.end()
                for item in scatters:
                    item.opts["useCache"] = True
        else:
            image = QImage(view.size() * 2, QImage.Format.Format_ARGB32)
            image.fill(Qt.GlobalColor.white)
            painter = QPainter(image)
            view.render(painter, image.rect(), view.rect())
            painter.end()
            if not image.save(str(tmp), "PNG"):
                raise OSError(f"could not write the image {path}")
    return path


def link_x(plots) -> None:
    """Pan and zoom the plots' time axes together."""
    first = _plot_item(plots[0])
    for p in plots[1:]:
        _plot_item(p).setXLink(first)
