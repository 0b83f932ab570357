"""The drawn parts of a video frame (`pegrl.evaluation.video`): where each part sits
(`FrameLayout`), the force trace (`ForceOverlay`) and the text panel (`TextPanel`). Pure
drawing (numpy, matplotlib, PIL): no physics, no policy."""

from __future__ import annotations

from collections.abc import Callable

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from PIL import Image, ImageDraw, ImageFont

TRACE_COLOURS = np.array([[220, 40, 40], [30, 150, 40], [40, 80, 230]], dtype=np.uint8)
"""Fx red, Fy green, Fz blue."""


class FrameLayout:
    """Where each part of a `width` x `height` video frame sits (pixel boxes, `(row0, row1,
    col0, col1)`, end-exclusive).

    The top `VIEW_FRACTION` of the frame holds two camera views side by side: the wide view
    of the arm (left) and the close-up of the hole (right); the strip below them holds the
    force plot (left `PLOT_FRACTION` of the width) and the text panel (step, pz, |F|).
    Nothing is drawn over a camera view, so the plot never covers the hole block.
    """

    VIEW_FRACTION = 0.7
    PLOT_FRACTION = 0.62

    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height
        view_h = max(8, int(round(height * self.VIEW_FRACTION)) // 2 * 2)
        half = width // 2
        plot_w = max(8, int(round(width * self.PLOT_FRACTION)))
        self.wide = (0, view_h, 0, half)
        self.closeup = (0, view_h, half, width)
        self.plot = (view_h, height, 0, plot_w)
        self.text = (view_h, height, plot_w, width)

    @staticmethod
    def size(box: tuple[int, int, int, int]) -> tuple[int, int]:
        """(height, width) of a box."""
        return box[1] - box[0], box[3] - box[2]


class ForceOverlay:
    """A plot of (Fx, Fy, Fz) against time, `width` x `height` pixels, updated one point
    per step.

    Args:
        width, height: size of the plot image.
        t_max: the longest the episode can last, s (the time axis never goes past it).
        f_max: the force axis spans [-f_max, f_max], N.
        first_span: the time axis' first end, `t_max / first_span`: it doubles (the trace
            redrawn) whenever the episode outlasts it, so that an episode that ends early
            fills at least half the plot instead of a sliver of `t_max`.
    """

    def __init__(
        self, width: int, height: int, t_max: float, f_max: float, first_span: int = 8
    ) -> None:
        self.w = max(16, int(width))
        self.h = max(12, int(height))
        self.t_limit, self.f_max = float(t_max), float(f_max)
        self.t_max = self.t_limit / max(1, first_span)
        self.background, self._to_px = self._draw_background()
        self.image = self.background.copy()
        self._last: np.ndarray | None = None  # last point, pixel (col, row) x 3 channels
        self._history: list[tuple[str, float, np.ndarray | None]] = []
        """What was drawn, ("add" | "mark", t, force), to redraw on a longer axis."""

    def _extend(self, t: float) -> None:
        """Double the time axis until it holds t (at most `t_limit`), redrawing the trace."""
        if t <= self.t_max or self.t_max >= self.t_limit:
            return
        while t > self.t_max and self.t_max < self.t_limit:
            self.t_max = min(2.0 * self.t_max, self.t_limit)
        self.background, self._to_px = self._draw_background()
        self.image = self.background.copy()
        self._last = None
        history, self._history = self._history, []
        for kind, when, force in history:
            self.mark(when) if kind == "mark" else self.add(when, force)  # type: ignore[arg-type]

    def _draw_background(self) -> tuple[np.ndarray, Callable[[float, np.ndarray], np.ndarray]]:
        matplotlib.use("Agg", force=False)
        dpi = 100
        fig = Figure(figsize=(self.w / dpi, self.h / dpi), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        fig.patch.set_facecolor("white")
        labelled = self.w >= 180 and self.h >= 90
        if labelled:
            ax = fig.add_axes((0.13, 0.26, 0.84, 0.68))
            ax.set_xlabel("simulated time t (s)", fontsize=7, labelpad=1)
            ax.set_ylabel("F (N)", fontsize=7, labelpad=1)
            ax.tick_params(labelsize=6, length=2, pad=1)
            handles = [Line2D([], [], color=c / 255.0, lw=1.5) for c in TRACE_COLOURS]
            ax.legend(handles, ["Fx", "Fy", "Fz"], fontsize=6, loc="upper right", ncol=3,
                      frameon=False, handlelength=1.2, columnspacing=0.8)  # fmt: skip
        else:
            ax = fig.add_axes((0.02, 0.04, 0.96, 0.92))
            ax.set_xticks([])
            ax.set_yticks([])
        ax.set_xlim(0.0, self.t_max)
        ax.set_ylim(-self.f_max, self.f_max)
        ax.axhline(0.0, color="0.75", lw=0.6)
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        image = np.ascontiguousarray(rgba[: self.h, : self.w, :3])
        transform = ax.transData
        height = rgba.shape[0]

        def to_px(t: float, values: np.ndarray) -> np.ndarray:
            pts = np.stack([np.full(len(values), t), np.clip(values, -self.f_max, self.f_max)], 1)
            xy = transform.transform(pts)
            return np.stack([xy[:, 0], height - xy[:, 1]], axis=1)  # (col, row)

        self._plot_box = ax.get_window_extent()
        return image, to_px

    def _segment(self, a: np.ndarray, b: np.ndarray, colour: np.ndarray) -> None:
        n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) + 2
        cols = np.rint(np.linspace(a[0], b[0], n)).astype(int)
        rows = np.rint(np.linspace(a[1], b[1], n)).astype(int)
        for dr in (0, 1):  # 2 px thick
            r = np.clip(rows + dr, 0, self.h - 1)
            c = np.clip(cols, 0, self.w - 1)
            self.image[r, c] = colour

    def add(self, t: float, force: np.ndarray) -> None:
        """Append the point (t, F) to the trace."""
        self._extend(t)
        force = np.asarray(force, dtype=float)[:3]
        self._history.append(("add", t, force))
        px = self._to_px(min(t, self.t_max), force)
        if self._last is None:
            self._last = px
        for i in range(3):
            self._segment(self._last[i], px[i], TRACE_COLOURS[i])
        self._last = px

    def mark(self, t: float) -> None:
        """A vertical grey line at time t (the hand-over)."""
        self._extend(t)
        self._history.append(("mark", t, None))
        col = self._to_px(min(t, self.t_max), np.zeros(1))[0, 0]
        c = int(np.clip(round(col), 0, self.w - 1))
        self.image[:, c] = (150, 150, 150)


class TextPanel:
    """The on-screen figures of the current step: phase and step, pz (the height above the
    goal, mm; the task frame's origin is the goal), |F| (N) and simulated time, black on
    white, drawn with PIL (about 0.1 ms a frame)."""

    def __init__(self, width: int, height: int) -> None:
        self.w, self.h = int(width), int(height)
        self.font = ImageFont.load_default(size=max(8, min(self.h // 5, self.w // 11)))

    @staticmethod
    def lines(phase: str, step: int, pz_m: float, force_n: float, t: float) -> list[str]:
        return [
            f"{phase}  step {step}",
            f"pz {pz_m * 1e3:6.2f} mm above goal",
            f"|F| {force_n:6.1f} N",
            f"t {t:6.3f} s",
        ]

    def draw(self, lines: list[str]) -> np.ndarray:
        image = Image.new("RGB", (self.w, self.h), (255, 255, 255))
        draw = ImageDraw.Draw(image)
        pitch = self.h / (len(lines) + 0.5)
        for i, line in enumerate(lines):
            draw.text((4, 2 + i * pitch), line, fill=(0, 0, 0), font=self.font)
        return np.asarray(image)
