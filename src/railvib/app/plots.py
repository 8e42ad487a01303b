"""The explorer's Bokeh figures: curves with their pins, updated in place.

Each figure has one ``ColumnDataSource`` named after it (``transmissibility``, ``transmissibility-phase``)
with the column ``x`` and one column per curve (``force (mounts / applied)``), so what the browser draws
can be read back from the page's document by name, and an update of a figure is one change of one
source. The axes are fixed ranges set by the server: a log axis spans whole decades around the data and
moves only when the data leave it, so a slider drag changes the data and nothing of the layout (a range
the browser computes itself would be sent back to the server on every redraw). Marks and pinned designs
(one dashed multi-line per figure, a colour per pin) are sent only when they change.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from bokeh.models import ColumnDataSource, CustomJSTickFormatter, HoverTool, Range1d, Span
from bokeh.palettes import Category10_10, Dark2_8
from bokeh.plotting import figure

__all__ = ["AmplitudePlot", "CurvePlot", "MountPlot", "decades", "pin_colour"]

WIDTH, HEIGHT = 560, 250
SPAN_DECADES = 7
"""A log axis shows at most this many decades below the largest value (a zero or a deep notch would
otherwise stretch it without end)."""


_LOG_LABELS = """
const sup = {'0': '\u2070', '1': '\u00b9', '2': '\u00b2', '3': '\u00b3', '4': '\u2074', '5': '\u2075',
             '6': '\u2076', '7': '\u2077', '8': '\u2078', '9': '\u2079', '-': '\u207b'};
const expos = ticks.map(t => Math.round(Math.log10(t)));
if (new Set(expos).size < expos.length) return String(Number(tick.toPrecision(3)));
return '10' + String(expos[index]).split('').map(c => sup[c]).join('');
"""
"""A log axis' labels as Bokeh's own (``10`` and its exponent, or the plain number when two ticks share
a decade), each one plain text with a superscript exponent: Bokeh measures and draws every label on each
redraw, and its base-and-exponent label is two texts with all their styles read again."""


def _figure(title: str, y_label: str, x_range, x_label: str = "frequency (Hz)", log_x: bool = True,
            log_y: bool = True, height: int = HEIGHT, y_range=None):
    fig = figure(title=title, width=WIDTH, height=height, x_axis_type="log" if log_x else "linear",
                 y_axis_type="log" if log_y else "linear", x_axis_label=x_label, y_axis_label=y_label,
                 tools="pan,wheel_zoom,box_zoom,reset,save", toolbar_location="right", x_range=x_range,
                 y_range=y_range if y_range is not None else Range1d(0.1, 10.0))
    fig.title.text_font_size = "11pt"
    for axis, log in ((fig.xaxis, log_x), (fig.yaxis, log_y)):
        if log:
            axis.formatter = CustomJSTickFormatter(code=_LOG_LABELS)
    return fig


def pin_colour(i: int) -> str:
    return Dark2_8[i % len(Dark2_8)]


def decades(values: Sequence[np.ndarray], current: tuple[float, float] | None = None) -> tuple[float, float]:
    """The log axis range for ``values``: whole decades around their finite positive values (at most
    :data:`SPAN_DECADES` below the largest); ``current`` is kept while it holds them and is not more than
    a decade too wide at either end."""
    pos = [v[np.isfinite(v) & (v > 0)] for v in (np.asarray(a, float) for a in values)]
    pos = [p for p in pos if p.size]
    if not pos:
        return current if current is not None else (0.1, 10.0)
    hi = max(float(p.max()) for p in pos)
    lo = max(min(float(p.min()) for p in pos), hi * 10.0 ** -SPAN_DECADES)
    if current is not None:
        a, b = current
        if a <= lo and hi <= b and lo < 10 * a and b < 10 * hi:
            return current
    return 10.0 ** math.floor(math.log10(lo)), 10.0 ** math.ceil(math.log10(hi) + 1e-12)


class _Curves:
    """Named curves on one figure (one source), a vertical-marks layer and a pins layer."""

    def __init__(self, fig, name: str, curves: Sequence[str], legend: bool = True, log_y: bool = True) -> None:
        self.fig, self.name, self.curves, self.log_y = fig, name, list(curves), log_y
        self.source = ColumnDataSource({"x": [], **{c: [] for c in curves}}, name=name)
        for i, c in enumerate(curves):
            kw = {"legend_label": c} if legend else {}
            fig.line("x", c, source=self.source, line_width=2, color=Category10_10[i % 10], **kw)
        self.marks = ColumnDataSource({"x": []}, name=f"{name}:marks")
        fig.vspan(x="x", source=self.marks, line_color="#888888", line_dash="dotted", line_width=1)
        self.pins = ColumnDataSource({"xs": [], "ys": [], "color": [], "pin": []}, name=f"{name}:pins")
        fig.multi_line("xs", "ys", source=self.pins, line_color="color", line_dash="dashed", line_width=1.5)
        if legend and curves:
            fig.legend.location = "bottom_left"
            fig.legend.label_text_font_size = "8pt"
            fig.legend.background_fill_alpha = 0.6
            fig.legend.click_policy = "hide"
        tips = [("f", "@x{0.00} Hz")] + [(c, f"@{{{c}}}{{0.000e}}") for c in curves]
        fig.add_tools(HoverTool(tooltips=tips, mode="vline", renderers=fig.renderers[:1]))
        self._marks: list[float] | None = None
        self._pins: tuple | None = None

    def set(self, x: np.ndarray, ys: dict[str, np.ndarray], marks: Sequence[float] = (),
            pins: Sequence[tuple[str, dict[str, np.ndarray]]] = (), pins_key=None) -> None:
        """Show curves ``ys`` over ``x``; ``pins_key`` (hashable): the pins are sent only when it changes."""
        empty = np.full(len(x), np.nan)
        self.source.data = {"x": x, **{c: ys.get(c, empty) for c in self.curves}}
        marks = [float(m) for m in marks]
        if marks != self._marks:
            self._marks = marks
            self.marks.data = {"x": marks}
        if pins_key is None or pins_key != self._pins:
            self._pins = pins_key
            xs, yv, col, lab = [], [], [], []
            for i, (label, curves) in enumerate(pins):
                for c, y in curves.items():
                    if c in self.curves:
                        xs.append(x)
                        yv.append(y)
                        col.append(pin_colour(i))
                        lab.append(label)
            self.pins.data = {"xs": xs, "ys": yv, "color": col, "pin": lab}
        if self.log_y:
            r = self.fig.y_range
            start, end = decades([*ys.values(), *(y for _, p in pins for y in p.values())], (r.start, r.end))
            if (start, end) != (r.start, r.end):
                r.update(start=start, end=end)


class CurvePlot:
    """Magnitude and phase of complex curves over frequency (log axes), with marks and pins."""

    def __init__(self, name: str, title: str, y_label: str, curves: Sequence[str], freq: np.ndarray) -> None:
        x_range = Range1d(float(freq[0]), float(freq[-1]))
        self.magnitude = _Curves(_figure(title, y_label, x_range), name, curves)
        phase = _figure("phase", "phase (deg)", x_range, log_y=False, height=180, y_range=Range1d(-185, 185))
        self.phase = _Curves(phase, f"{name}-phase", curves, legend=False, log_y=False)
        self.figures = (self.magnitude.fig, phase)
        self._pins_key, self._pins_mag, self._pins_deg = object(), [], []

    def _pins_for(self, pins, pins_key) -> None:
        if pins_key is None or pins_key != self._pins_key:
            self._pins_key = pins_key
            self._pins_mag = [(lab, {c: np.abs(h) for c, h in p.items()}) for lab, p in pins]
            self._pins_deg = [(lab, {c: np.angle(h, deg=True) for c, h in p.items()}) for lab, p in pins]

    def set(self, freq: np.ndarray, curves: dict[str, np.ndarray], marks: Sequence[float] = (),
            pins: Sequence[tuple[str, dict[str, np.ndarray]]] = (), pins_key=None, phase: bool = True) -> None:
        """Show the magnitude of ``curves`` (complex, over ``freq``), and their phase unless ``phase`` is
        False (:meth:`set_phase` then shows it later)."""
        self._pins_for(pins, pins_key)
        self.magnitude.set(freq, {c: np.abs(h) for c, h in curves.items()}, marks, self._pins_mag, pins_key)
        if phase:
            self.set_phase(freq, curves, marks, pins, pins_key)

    def set_phase(self, freq: np.ndarray, curves: dict[str, np.ndarray], marks: Sequence[float] = (),
                  pins: Sequence[tuple[str, dict[str, np.ndarray]]] = (), pins_key=None) -> None:
        """Show the phase of ``curves``."""
        self._pins_for(pins, pins_key)
        self.phase.set(freq, {c: np.angle(h, deg=True) for c, h in curves.items()}, marks, self._pins_deg, pins_key)


class AmplitudePlot:
    """Real amplitudes over the running frequency (linear x, log y), with marks and pins."""

    def __init__(self, name: str, title: str, y_label: str, curves: Sequence[str], freq: np.ndarray) -> None:
        x_range = Range1d(float(freq[0]), float(freq[-1]))
        self.curves = _Curves(_figure(title, y_label, x_range, "running frequency (Hz)", log_x=False), name, curves)
        self.figures = (self.curves.fig,)

    def set(self, freq, values: dict[str, np.ndarray], marks: Sequence[float] = (), pins=(), pins_key=None) -> None:
        self.curves.set(freq, values, marks, pins, pins_key)


class MountPlot:
    """Static deflection of every mount (mm) against its limit."""

    def __init__(self, name: str = "static") -> None:
        self.source = ColumnDataSource({"element": [], "mm": [], "color": []}, name=f"{name}:mounts")
        self.fig = figure(title="static deflection per mount (static stiffness) and its limit", width=WIDTH,
                          height=220, y_range=[], x_range=Range1d(0.0, 12.0), x_axis_label="deflection (mm)",
                          tools="save", toolbar_location=None)
        self.fig.hbar(y="element", right="mm", height=0.7, color="color", source=self.source)
        self.limit = Span(location=10.0, dimension="height", line_color="#a40000", line_dash="dashed", line_width=2)
        self.fig.add_layout(self.limit)
        self.fig.title.text_font_size = "11pt"
        self.figures = (self.fig,)

    def set(self, elements: Sequence[str], mm: Sequence[float], limit_mm: float) -> None:
        if list(self.fig.y_range.factors) != list(elements):  # a new layout only for a new set of mounts
            self.fig.y_range.factors = list(elements)
            self.fig.height = max(160, 60 + 22 * len(elements))
        self.source.data = {"element": list(elements), "mm": [float(v) for v in mm],
                            "color": ["#a40000" if v > limit_mm else "#2b7bba" for v in mm]}
        self.limit.location = float(limit_mm)
        end = 1.15 * max([float(limit_mm), *map(float, mm)])
        if not 0.8 * end < self.fig.x_range.end < 1.5 * end:  # moves only when the bars leave it
            self.fig.x_range.end = end
