"""Headless episode video (pegrl.evaluation.video): the frame's layout (two camera views, the force
plot and the text below them), motion, held search steps, the frame cap, the mp4, and the
episode figures beside it."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.evaluation.video import (
    EpisodeRenderer,
    ForceOverlay,
    FrameLayout,
    TextPanel,
    hold_frames,
    render_episode,
    render_video,
)


def test_insert_frames_size_and_motion() -> None:
    frames: list[np.ndarray] = []
    out = render_episode("guide", "insert", frames.append, seed=0, width=160, height=120,
                         max_frames=6)  # fmt: skip
    assert out["frames"] == len(frames) == 6 and out["video_capped"]
    # the episode's record (the one `pegrl eval` computes): every frame limit leaves it whole
    assert out["seed"] == 0 and out["phase"] == "insert"
    assert out["steps"] > 6 and out["success"] == (out["failure"] is None)
    assert out["peak_substep_force_n"] >= out["peak_force_n"] >= out["mean_abs_force_n"] >= 0
    for f in frames:
        assert f.shape == (120, 160, 3) and f.dtype == np.uint8
    lay = FrameLayout(160, 120)
    r0, r1, c0, c1 = lay.closeup
    for a, b in zip(frames, frames[1:], strict=False):
        assert np.any(a[r0:r1, c0:c1] != b[r0:r1, c0:c1]), "the close-up did not move"


def test_layout_views_on_top_plot_and_text_below() -> None:
    """The camera images go into the frame untouched (nothing covers the hole block); the
    plot and the text fill the strip below them; the boxes tile the frame."""
    w, h = 320, 240
    lay = FrameLayout(w, h)
    view_h = lay.wide[1]
    assert lay.wide == (0, view_h, 0, 160) and lay.closeup == (0, view_h, 160, 320)
    assert lay.plot[0] == lay.text[0] == view_h and lay.plot[1] == lay.text[1] == h
    assert lay.plot[3] == lay.text[2] and lay.text[3] == w and 0.6 * h < view_h < 0.8 * h
    sink: list[np.ndarray] = []
    renderer = EpisodeRenderer(sink.append, w, h, t_max=1.0, f_max=50.0)
    rng = np.random.default_rng(0)
    wide = rng.integers(0, 256, (view_h, 160, 3), dtype=np.uint8)
    closeup = rng.integers(0, 256, (view_h, 160, 3), dtype=np.uint8)
    renderer._state = ("insert", 12, 0.0123, 4.5, 0.06)
    frame = renderer.compose(wide, closeup)
    assert frame.shape == (h, w, 3)
    np.testing.assert_array_equal(frame[:view_h, :160], wide)
    np.testing.assert_array_equal(frame[:view_h, 160:], closeup)
    p0, p1, q0, q1 = lay.plot
    np.testing.assert_array_equal(frame[p0:p1, q0:q1], renderer.overlay.image)
    t0, t1, s0, s1 = lay.text
    text = frame[t0:t1, s0:s1]
    dark = (text.max(axis=-1) < 80).sum()
    assert 100 < dark < 0.3 * text.shape[0] * text.shape[1]  # black text on white
    renderer._state = ("insert", 13, 0.0100, 9.0, 0.065)
    again = renderer.compose(wide, closeup)
    assert np.any(again[t0:t1, s0:s1] != text)  # the figures changed
    np.testing.assert_array_equal(again[:t0], frame[:t0])  # and nothing else did


def test_text_panel_lines() -> None:
    assert TextPanel.lines("insert", 7, 0.0125, 3.25, 0.035) == [
        "insert  step 7",
        "pz  12.50 mm above goal",
        "|F|    3.2 N",
        "t  0.035 s",
    ]


def test_overlay_draws_trace() -> None:
    ov = ForceOverlay(200, 100, t_max=1.0, f_max=50.0)
    before = ov.image.copy()
    ov.add(0.0, np.array([0.0, 0.0, 0.0]))
    ov.add(0.5, np.array([20.0, -20.0, 40.0]))
    assert ov.image.shape == (100, 200, 3)
    changed = np.any(before != ov.image, axis=-1)
    assert changed.sum() > 20
    col = int(ov._to_px(0.5, np.zeros(1))[0, 0])  # the pixel column of t = 0.5 s
    new_red = np.all(ov.image == (220, 40, 40), axis=-1) & changed
    assert new_red.any() and not new_red[:, col + 2 :].any()  # Fx drawn up to t = 0.5 s


def test_overlay_axis_spans_the_episode_not_the_step_limit() -> None:
    """An episode that ends at a quarter of `t_max` (here 0.25 s of 1 s) gets an axis of
    0.25 s (1/8, doubled once), not 1 s; the trace drawn before the doubling is redrawn."""
    ov = ForceOverlay(200, 100, t_max=1.0, f_max=50.0)
    assert ov.t_max == 0.125
    ov.add(0.0, np.array([0.0, 0.0, 0.0]))
    ov.add(0.1, np.array([40.0, 0.0, 0.0]))
    ov.add(0.25, np.array([40.0, 0.0, 0.0]))
    assert ov.t_max == 0.25
    red = np.all(ov.image == (220, 40, 40), axis=-1)
    start, end = (int(ov._to_px(t, np.zeros(1))[0, 0]) for t in (0.0, 0.25))
    assert set(np.flatnonzero(red.any(axis=0))) <= set(range(start, end + 2))
    assert red[:, end - 1].any()  # the trace reaches the right end of the axis
    ov.add(5.0, np.array([0.0, 0.0, 0.0]))  # past t_max: the axis stops at it
    assert ov.t_max == 1.0


def test_search_steps_are_held() -> None:
    """Search steps (50 ms) are held 10 frames each, insert steps (5 ms) one frame."""
    assert hold_frames(load_recipe()) == {"search": 10, "insert": 1}
    frames: list[np.ndarray] = []
    out = render_episode("guide", "search", frames.append, seed=0, width=64, height=48)
    assert not out["video_capped"]
    assert out["frames"] == len(frames) == 10 * (out["steps"] + 1)  # the reset frame too
    for k in range(0, len(frames), 10):
        group = frames[k : k + 10]
        assert all(np.array_equal(group[0], f) for f in group)
    assert not np.array_equal(frames[0], frames[10])


def test_frame_cap_keeps_the_final_state(tmp_path) -> None:
    """A capped video has exactly max_frames frames and its last shows the episode's end."""
    recipe = tmp_path / "short.yaml"
    recipe.write_text("insert:\n  max_steps: 12\n")  # a short episode: the guide's
    kw = {"seed": 0, "width": 64, "height": 48, "recipe": str(recipe)}
    frames: list[np.ndarray] = []
    out = render_episode("guide", "insert", frames.append, max_frames=4, **kw)
    assert out["video_capped"] and out["frames"] == len(frames) == 4 and out["steps"] == 12
    full: list[np.ndarray] = []
    render_episode("guide", "insert", full.append, **kw)
    assert len(full) == 13
    np.testing.assert_array_equal(frames[-1], full[-1])
    np.testing.assert_array_equal(frames[:3], full[:3])


def test_assemble_video_file(tmp_path) -> None:
    import imageio.v2 as imageio

    path = tmp_path / "a.mp4"
    out = render_video("guide", "assemble", path, fps=10, seed=0, width=96, height=64,
                       max_frames=5)  # fmt: skip
    assert path.is_file() and out["frames"] == 5 and out["phase"] == "assemble"
    reader = imageio.get_reader(str(path))
    try:
        frames = [f for f in reader]
    finally:
        reader.close()
    assert len(frames) == 5 and frames[0].shape == (64, 96, 3)


def test_bad_size_is_one_line_error() -> None:
    with pytest.raises(PegrlError, match="even"):
        render_episode("guide", "insert", lambda f: None, width=161, height=120)
    with pytest.raises(PegrlError, match="max_frames must be >= 2"):
        render_episode("guide", "insert", lambda f: None, width=64, height=48, max_frames=1)
