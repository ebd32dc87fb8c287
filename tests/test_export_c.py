"""The C export: compiles cleanly as C99 and is the Python 16-bit build, trial by trial."""

import ctypes
import math
import re
import shutil
import subprocess

import numpy as np
import pytest

from somrl.cli import main
from somrl.env import make_env
from somrl.export import export_c
from somrl.learner import Agent, LearnerConfig
from somrl.learner.presets import ROBOT_SET
from somrl.tasks import TASKS, cart_pole

CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]


def _build(tmp_path, cfg, task):
    export_c(tmp_path, cfg, task.input_bounds, check_memory=False, thesis_versions=False)
    subprocess.run([CC, *FLAGS, "-c", "somrl_learner.c", "-o", "somrl_learner.o"], cwd=tmp_path, check=True)
    subprocess.run([CC, *FLAGS, "-shared", "-fPIC", "somrl_learner.c", "-o", "libsomrl.so"], cwd=tmp_path,
                   check=True)
    return ctypes.CDLL(str(tmp_path / "libsomrl.so"))


@pytest.mark.parametrize("version", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("case", ["small-angles", "large-near-wrap", "critic-mean-truck", "critic-measure-truck",
                                  "critic-exp-graded-pole"])
def test_the_c_learner_acts_and_learns_as_the_python_16_bit_build(tmp_path, version, case):
    if case == "small-angles":
        task, extra, trials = TASKS["small-angles"], {}, 80
    elif case == "large-near-wrap":  # from 2 ft, both outcomes often; weights near the word's limit wrap; a short log
        task = TASKS["large-angles"].replace(distance_range=(24.0, 24.0))
        extra, trials = {"overflow": "wrap", "base_eligibility": 20000, "saturation": 30000, "output_init": 30000,
                         "som_update": "gamma-first", "som_init": "grid", "som_width_start": 6.0,
                         "som_width_trials": 20, "som_width_shape": "exponential", "input_resolution": 50.0,
                         "log_length": 15}, 40
    elif case == "critic-mean-truck":  # the relative critic on the truck's nearness: a ring of 3 that wraps
        task, extra, trials = TASKS["small-angles"], {"critic": "relative", "critic_trials": 3}, 60
    elif case == "critic-measure-truck":  # the measure critic: a success is compared too
        task, extra, trials = TASKS["small-angles"].replace(distance_range=(24.0, 24.0)), {"critic": "measure",
                                                                                          "critic_trials": 3}, 60
    else:  # the cart-pole's lengths against an exponential baseline, graded
        task = cart_pole(trial_cap=300, theta_range=(-3.0, 3.0))
        extra, trials = {"critic": "relative", "critic_baseline": "exponential", "critic_half_life": 2.0,
                         "critic_signal": "graded", "critic_scale": 40, "input_resolution": 20.0, "half_life": 5}, 50
    cfg = LearnerConfig(version=version, units=5, **(ROBOT_SET | extra))
    lib = _build(tmp_path, cfg, task)
    agent = Agent(config=cfg, bounds=task.input_bounds, seed=3)
    s = agent.system
    n, (rows, cols) = s.out_w.size, s.in_w.shape  # (d, eta), or a direct map's (units, d)
    d = task.n_inputs
    out_w = (ctypes.c_int16 * n).in_dll(lib, "somrl_out_w")
    in_w = (ctypes.c_int16 * (rows * cols)).in_dll(lib, "somrl_in_w")
    elig = (ctypes.c_int16 * n).in_dll(lib, "somrl_elig")
    lib.somrl_set_weights((ctypes.c_int16 * n)(*s.out_w.tolist()), (ctypes.c_int16 * (rows * cols))(*s.in_w.ravel().tolist()))
    scale = cfg.kernel_params(d).input_scale
    env = make_env(task)
    obs, _ = env.reset(seed=5)
    outcomes = []
    for trial in range(trials):
        while True:
            x = np.asarray(obs, dtype=np.float64)
            xq = np.floor(x * scale).astype(np.int16)  # what the A/D converters read
            a = agent.act(x)
            assert lib.somrl_act((ctypes.c_int16 * d)(*xq.tolist())) == a, f"trial {trial}: another action"
            np.testing.assert_array_equal(np.array(elig[:]), s.elig)
            obs, _, terminated, truncated, info = env.step(a)
            if terminated or truncated:
                break
        ok = bool(info["is_success"])
        outcomes.append(ok)
        measure = math.floor(info["measure"])  # a whole number, as the robot's program would count it
        agent.end_trial(ok, measure)
        lib.somrl_end_trial(int(ok), ctypes.c_int32(measure))
        np.testing.assert_array_equal(np.array(out_w[:]), s.out_w, err_msg=f"trial {trial}: output weights")
        np.testing.assert_array_equal(np.array(in_w[:]).reshape(rows, cols), s.in_w, err_msg=f"trial {trial}")
        if cfg.has_baseline:
            baseline = (ctypes.c_int16 * s.baseline.size).in_dll(lib, "somrl_baseline")
            np.testing.assert_array_equal(np.array(baseline[:]), s.baseline, err_msg=f"trial {trial}: baseline")
        obs, _ = env.reset()
    assert not all(outcomes)  # failures: eq 4.3 with f = -1, and eq 4.6's replay
    if case in ("small-angles", "critic-measure-truck"):
        assert any(outcomes)  # successes: eq 4.3 with f = +1


def test_export_command_and_refusals(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["export-c", str(out), "--learner-version", "6", "--units", "8", "--task", "small-angles"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["somrl_learner.c", "somrl_learner.h"]
    header = (out / "somrl_learner.h").read_text()
    assert "#define SOMRL_ETA 8" in header and "#define SOMRL_LOG_EVERY 5" in header
    code = (out / "somrl_learner.c").read_text()
    assert not re.search(r"\bmalloc\b|\bfloat\b|\bdouble\b", code)  # static memory, integers only
    subprocess.run([CC, *FLAGS, "-c", "somrl_learner.c", "-o", "l.o"], cwd=out, check=True)
    assert main(["export-c", str(tmp_path / "x"), "--learner-version", "3"]) == 2
    err = capsys.readouterr().err
    assert "the thesis ran versions 1, 2, 5, 6 on the robot" in err and not (tmp_path / "x").exists()
    assert main(["export-c", str(tmp_path / "x"), "--learner-version", "4", "--any-version"]) == 0
    assert "#define SOMRL_DIRECT 1" in (tmp_path / "x" / "somrl_learner.h").read_text()
    capsys.readouterr()
    assert main(["export-c", str(tmp_path / "z"), "--learner-version", "6", "--units", "60"]) == 2
    err = capsys.readouterr().err
    assert "units: version 6 at 60 units does not fit the Handyboard (37,040 B of data" in err
    assert not (tmp_path / "z").exists()
    assert main(["export-c", str(tmp_path / "y"), "--set", "word_size=32"]) == 2
    assert "16-bit" in capsys.readouterr().err


def test_the_module_docstring_lists_the_versions_the_export_implements_and_refuses_by_default():
    import somrl.export.c as export_c_module
    from somrl.export.c import C_VERSIONS
    from somrl.learner.memory import HANDYBOARD_VERSIONS

    def listed(versions):
        return f"versions {', '.join(map(str, versions[:-1]))} and {versions[-1]}"

    text = " ".join(export_c_module.__doc__.split())
    assert f"configuration: {listed(C_VERSIONS)} (:data:`C_VERSIONS`" in text
    assert f"by default only {listed(HANDYBOARD_VERSIONS)}, the versions that ran on the Handyboard" in text
