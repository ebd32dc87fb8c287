"""Figures of one trial: trajectory (PNG/SVG/PDF) and animation (GIF)."""

import math

import gymnasium as gym
import numpy as np
import pytest

import somrl
from somrl.cli import main
from somrl.learner import Agent
from somrl.plots.trajectory import rollout, trajectory_figure
from somrl.tasks import get_task


def _agent(task):
    return Agent(version=2, units=6, bounds=get_task(task).input_bounds, seed=0)


@pytest.mark.parametrize("task", ["small-angles", "two-trailers"])
def test_trajectory_png_is_not_blank_and_has_the_requested_size(tmp_path, task):
    import matplotlib.image as mpimg

    trial = rollout(get_task(task), _agent(task), seed=0)
    assert trial.states.shape[0] == len(trial.controls) + 1
    path = trajectory_figure(trial, tmp_path / "t.png", size=(5.0, 4.0), dpi=80)
    img = mpimg.imread(path)
    assert img.shape[:2] == (320, 400)
    assert img[..., :3].std() > 0.05  # drawn, not blank


def test_explicit_start_and_formats(tmp_path):
    task = get_task("small-angles")
    trial = rollout(task, _agent("small-angles"), seed=0, options={"goal_angle": 20.0, "hitch_angles": -5.0})
    x, y = trial.states[0][:2]
    assert math.hypot(x, y) == pytest.approx(72.0)
    for ext, magic in ((".svg", b"<?xml"), (".pdf", b"%PDF-")):
        p = trajectory_figure(trial, tmp_path / f"t{ext}")
        assert p.read_bytes()[:5] == magic
    with pytest.raises(ValueError, match="out: the file name must end in"):
        trajectory_figure(trial, tmp_path / "t.jpg")
    for every in (0, 2.5, True):
        with pytest.raises(ValueError, match=f"every: must be an integer >= 1, got {every}"):
            trajectory_figure(trial, tmp_path / "t.png", every=every)
    assert not (tmp_path / "t.png").exists()


@pytest.mark.parametrize("argv, message", [
    (["--every", "0"], "every: must be an integer >= 1, got 0"),
    (["--out", "{tmp}/t.jpg"], "out: the file name must end in .png, .svg or .pdf, got 't.jpg'"),
    (["--out", "{tmp}/T.PNG", "--every", "-1"], "every: must be an integer >= 1, got -1"),
])
def test_cli_trajectory_refuses_its_options_before_training(argv, message, tmp_path, capsys, monkeypatch):
    def no_training(*args, **kwargs):
        raise AssertionError("trained before the options were checked")

    monkeypatch.setattr("somrl.cli.plot._trained_agent", no_training)
    args = ["plot", "trajectory", "--out", str(tmp_path / "t.png"), *(a.format(tmp=tmp_path) for a in argv)]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"somrl: error: {message}"  # one line, and before the system is trained (no progress)
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_cli_trajectory_and_animation(tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "t.png"
    assert main(["plot", "trajectory", "--task", "small-angles", "--learner-version", "1", "--units", "4",
                 "--trials", "20", "--out", str(out)]) == 0
    assert out.exists() and out.stat().st_size > 1000
    gif = tmp_path / "a.gif"
    assert main(["plot", "animate", "--task", "small-angles", "--learner-version", "1", "--units", "4", "--trials", "20",
                 "--every", "10", "--out", str(gif)]) == 0
    with Image.open(gif) as im:
        assert im.size == (400, 400) and im.n_frames > 2
        frame = np.asarray(im.convert("RGB"))
        assert frame.std() > 5
    capsys.readouterr()
    assert main(["plot", "animate", "--out", str(tmp_path / "a.mp4")]) == 2
    assert "out: an animation is written as .gif" in capsys.readouterr().err


@pytest.mark.parametrize("version, task", [(2, "small-angles"), (4, "small-angles"), (6, "large-angles"),
                                           (3, "two-trailers")])
def test_partition_colours_are_the_policy(tmp_path, version, task):
    """The figure colours each point by Agent.actions, which must equal agent.act point by point."""
    import matplotlib.image as mpimg

    from somrl.learner import LearnerConfig
    from somrl.plots.partitions import partition_figure
    from somrl.runner import run_snapshots

    t = get_task(task)
    cfg = LearnerConfig(version=version, units=4)
    snaps = run_snapshots(t, cfg, [0, 30])
    assert snaps[0][0] == 0 and snaps[1][0] == 30
    assert not np.array_equal(snaps[0][1].out_w, snaps[1][1].out_w)  # learning happened between snapshots
    agent = Agent.from_system(cfg, t.input_bounds, snaps[1][1])
    agent.learning = False
    rng = np.random.default_rng(0)
    pts = rng.uniform(t.input_bounds[:, 0], t.input_bounds[:, 1], (400, t.n_inputs))
    np.testing.assert_array_equal(agent.actions(pts), [agent.act(p) for p in pts])
    path = partition_figure(t, cfg, snaps, tmp_path / "p.png", resolution=60)
    img = mpimg.imread(path)
    assert img.shape[1] > img.shape[0] and img[..., :3].std() > 0.05


def test_snapshots_continue_one_run():
    """Snapshots taken in chunks equal one uninterrupted batch run."""
    from somrl.learner import LearnerConfig
    from somrl.runner import run_batch, run_snapshots

    cfg = LearnerConfig(version=6, units=4)
    snaps = run_snapshots(get_task("small-angles"), cfg, [0, 7, 40], seed=3)
    full = run_batch("small-angles", cfg, runs=1, trials=40, seed=3, keep_first=True)
    np.testing.assert_array_equal(snaps[-1][1].out_w, full.first_system.out_w)
    np.testing.assert_array_equal(snaps[-1][1].in_w, full.first_system.in_w)


def test_cli_partitions(tmp_path):
    out = tmp_path / "p.svg"
    assert main(["plot", "partitions", "--task", "two-trailers", "--learner-version", "5", "--units", "3",
                 "--after", "0,10", "--slice", "2", "--out", str(out)]) == 0
    assert out.read_bytes()[:5] == b"<?xml"
    assert main(["plot", "partitions", "--after", "x", "--out", str(tmp_path / "x.png")]) == 2


def test_bootstrap_band_brackets_the_mean_and_narrows_with_runs():
    from somrl.plots.curves import bootstrap_band

    rng = np.random.default_rng(0)
    few = rng.random((10, 50)) < 0.5
    many = rng.random((400, 50)) < 0.5
    lo, hi = bootstrap_band(few)
    m = 100 * few.mean(axis=0)
    assert np.all(lo <= m + 1e-9) and np.all(m <= hi + 1e-9)
    lo2, hi2 = bootstrap_band(many)
    assert (hi2 - lo2).mean() < (hi - lo).mean() / 3  # about sqrt(40) narrower
    assert np.all(bootstrap_band(np.ones((5, 4), bool))[0] == 100)


def test_cli_curves_from_a_store(tmp_path, capsys):
    import matplotlib.image as mpimg

    store = tmp_path / "s"
    assert main(["reproduce", "--out", str(store), "--case", "1", "--units", "3", "--runs", "3", "--trials", "30",
                 "--no-progress"]) == 0
    out = tmp_path / "c.png"
    assert main(["plot", "curves", str(store), "--case", "1", "--units", "3", "--out", str(out)]) == 0
    img = mpimg.imread(out)
    assert img.shape[:2] == (1000, 850) and img[..., :3].std() > 0.05
    capsys.readouterr()
    assert main(["plot", "curves", str(store), "--case", "2", "--units", "3", "--out", str(out)]) == 2
    assert "no cell of case 2" in capsys.readouterr().err


def test_sizes_figure_from_a_store(tmp_path, capsys):
    import matplotlib.image as mpimg

    store = tmp_path / "s"
    assert main(["reproduce", "--out", str(store), "--case", "1", "--units", "2-3", "--versions", "1,5", "--runs", "2",
                 "--trials", "20", "--no-progress"]) == 0
    out = tmp_path / "sizes.png"
    assert main(["plot", "sizes", str(store), "--case", "1", "--out", str(out)]) == 0
    img = mpimg.imread(out)
    assert img.shape[:2] == (900, 850) and img[..., :3].std() > 0.05
    capsys.readouterr()
    assert main(["plot", "sizes", str(store), "--case", "3", "--out", str(out)]) == 2
    assert "no cell of case 3" in capsys.readouterr().err


def test_run_figure(tmp_path, capsys):
    import matplotlib.image as mpimg

    store = tmp_path / "s"
    assert main(["reproduce", "--out", str(store), "--case", "1", "--units", "4", "--versions", "2", "--runs", "3",
                 "--trials", "60", "--no-progress"]) == 0
    out = tmp_path / "r.png"
    assert main(["plot", "run", str(store), "--case", "1", "--units", "4", "--learner-version", "2", "--run", "1",
                 "--out", str(out)]) == 0
    img = mpimg.imread(out)
    assert img.shape[:2] == (380, 650) and img[..., :3].std() > 0.05
    capsys.readouterr()
    assert main(["plot", "run", str(store), "--case", "1", "--units", "4", "--learner-version", "2", "--run", "3",
                 "--out", str(out)]) == 2
    assert "run: must be in 0-2" in capsys.readouterr().err


@pytest.mark.parametrize("task", ["small-angles", "large-angles", "two-trailers"])
@pytest.mark.parametrize("version", [1, 3, 5])
def test_partition_panels_cover_the_input_bounds(task, version):
    """The drawn regions (rectangles or direct-map cells) span the bounds edge to edge, every point
    of the panel belongs to a unit, and every region met is a valid output unit."""
    from somrl.learner import LearnerConfig
    from somrl.plots.partitions import panel_points
    from somrl.runner import run_snapshots

    t = get_task(task)
    xs, ys, pts = panel_points(t, resolution=50)
    assert (xs[0], xs[-1]) == tuple(t.input_bounds[0]) and (ys[0], ys[-1]) == tuple(t.input_bounds[-1])
    cfg = LearnerConfig(version=version, units=4)
    snaps = run_snapshots(t, cfg, [0, 20])
    agent = Agent.from_system(cfg, t.input_bounds, snaps[-1][1])
    units = agent.units_of(pts)
    # every point's unit is the winner by the definition (eq 4.1-4.2), computed here from the weights:
    # the nearest unit in Manhattan distance for a direct map, the nearest unit of each input's map
    # (first input most significant) for the fixed and indexed partitions; ties to the lowest label
    in_w = agent.system.in_w
    if cfg.partition == "direct":
        expected = np.abs(pts[:, None, :] - in_w[None, :, :]).sum(axis=2).argmin(axis=1)
    else:
        expected = np.zeros(len(pts), dtype=np.int64)
        for k in range(t.n_inputs):
            expected = expected * 4 + np.abs(pts[:, k:k + 1] - in_w[k][None, :]).argmin(axis=1)
    np.testing.assert_array_equal(units, expected)
    assert len(np.unique(units)) > 4  # the panel meets many regions, not one
    if version in (1, 5):  # rectangles: the first input's coordinate depends on the column alone and
        lab = units.reshape(50, 50)  # the goal angle's on the row alone (rows: goal, columns: first input)
        first = lab // 4 ** (t.n_inputs - 1)
        last = lab % 4
        assert np.all(first == first[:1, :]) and np.all(last == last[:, :1])
        assert len(np.unique(first)) > 1 and len(np.unique(last)) > 1


def test_curves_from_train_json(tmp_path, capsys):
    import json as _json

    import matplotlib.image as mpimg

    assert main(["train", "--task", "small-angles", "--learner-version", "2", "--units", "4", "--runs", "3",
                 "--trials", "40", "--json"]) == 0
    data = _json.loads(capsys.readouterr().out)
    assert len(data["success_by_run"]) == 3 and len(data["success_by_run"][0]) == 40
    src = tmp_path / "r.json"
    src.write_text(_json.dumps(data))
    out = tmp_path / "c.png"
    assert main(["plot", "curves", str(src), "--out", str(out)]) == 0
    assert mpimg.imread(out)[..., :3].std() > 0.05
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    capsys.readouterr()
    assert main(["plot", "curves", str(bad), "--out", str(out)]) == 2
    assert "not the JSON output" in capsys.readouterr().err


def test_animation_fps_is_gif_frames_per_second(tmp_path):
    from PIL import Image

    from somrl.plots.trajectory import animate_trial, rollout

    agent = Agent(version=1, units=4, observation_space=gym.make(somrl.ENV_ID).observation_space, seed=0)
    trial = rollout("small-angles", agent, seed=0, frames=True, render_size=(64, 64))
    path = animate_trial(trial, tmp_path / "a.gif", fps=10, every=3)
    with Image.open(path) as im:
        assert im.info["duration"] == 100  # the first frame: 1/10 s, whatever `every` is


def test_rgb_frames_keep_their_whole_border():
    env = gym.make(somrl.ENV_ID, task="small-angles", render_mode="rgb_array", render_size=(160, 160))
    env.reset(seed=0)
    frame = env.render()
    dark = frame.min(axis=2) < 128
    body = slice(40, 120)
    # the border is drawn on the right and bottom edges too, not cut off
    assert dark[body, -4:].any(axis=1).all() and dark[-4:, body].any(axis=0).all()
    env.close()


def test_curve_pages_of_a_partial_store_keep_their_axis_labels(tmp_path):
    import matplotlib.figure

    from somrl.plots.curves import six_panel_page

    seen = []
    original = matplotlib.figure.Figure.savefig

    def spy(fig, *a, **k):
        seen.append([(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes])
        return original(fig, *a, **k)

    matplotlib.figure.Figure.savefig = spy
    try:
        six_panel_page({1: np.ones((2, 10), dtype=bool)}, "partial", tmp_path / "p.png")
    finally:
        matplotlib.figure.Figure.savefig = original
    labels = seen[0]
    assert [x for x, _ in labels[4:]] == ["trial", "trial"]  # the bottom row, though v5 and v6 are missing
    assert [y for _, y in labels[::2]] == ["success rate (%)"] * 3


def test_the_block_curve_of_one_run_does_not_drop_to_zero_at_its_ends(tmp_path, monkeypatch):
    import matplotlib.figure
    from matplotlib.patches import StepPatch

    from somrl.plots.curves import robot_run_figure

    figs = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda fig, *a, **k: figs.append(fig))
    robot_run_figure(np.ones(30, dtype=bool), np.ones((3, 30), dtype=bool), tmp_path / "r.png")
    (step,) = [p for p in figs[0].axes[0].patches if isinstance(p, StepPatch)]
    assert step.get_data().baseline is None  # no vertical edge down to 0 at the first and last trial
    np.testing.assert_array_equal(step.get_data().values, [100.0, 100.0, 100.0])


def test_a_learning_curve_is_drawn_where_its_data_says(tmp_path, monkeypatch):
    """Pixels of the saved PNG at the data's points: the curve's colour on the curve (50 % over trials
    1-50, 80 % over 51-100) and none at 30 % over trials 51-100, where neither the curve nor its band is."""
    import matplotlib.image as mpimg

    from somrl.plots import curves

    figures = []
    real = curves.save_figure
    monkeypatch.setattr(curves, "save_figure", lambda fig, path: figures.append(fig) or real(fig, path))
    success = np.zeros((10, 100), dtype=bool)
    success[:5, :50] = True
    success[:8, 50:] = True
    path = curves.single_curve_figure(success, tmp_path / "c.png")
    img = mpimg.imread(path)[..., :3]
    ax = figures[0].axes[0]
    h = img.shape[0]

    def pixels(x, y, rows=0):  # the pixel at (x, y) and those ``rows`` above and below it
        px, py = ax.transData.transform((x, y))
        row, col = round(h - py), round(px)
        return img[row - rows:row + rows + 1, col]

    for x, y in ((25, 50), (40, 50), (75, 80), (90, 80)):  # the 0.8 px line: within a pixel of the point
        blue = pixels(x, y, rows=1)
        assert (blue[:, 2] - blue[:, 0]).max() > 0.3, (x, y, blue)  # the curve's blue (#1f5fa8)
    assert pixels(75, 30).min() > 0.9  # white: neither the curve nor its band
    assert pixels(25, 90).min() > 0.9


def test_an_animation_renders_only_the_frames_it_keeps():
    """rollout(frame_every=k) renders every k-th step's frame and the last: the frames animate_trial keeps from a
    rollout of every frame, the same images."""
    import numpy as np

    from somrl.learner import Agent
    from somrl.plots.trajectory import rollout
    from somrl.tasks import TASKS

    task = TASKS["small-angles"]
    agent = Agent(version=2, units=4, task="small-angles", seed=0)
    full = rollout(task, agent, seed=3, frames=True, render_size=(80, 80))
    thin = rollout(task, agent, seed=3, frames=True, render_size=(80, 80), frame_every=5)
    kept = full.frames[::5] + ([] if (len(full.frames) - 1) % 5 == 0 else [full.frames[-1]])
    assert thin.frame_every == 5 and len(thin.frames) == len(kept)
    assert all(np.array_equal(a, b) for a, b in zip(thin.frames, kept))
