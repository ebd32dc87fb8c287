"""The robot build's memory table (Table 6.1 in bytes) and `somrl memory`."""

import json

import pytest

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.learner.memory import CODE_AND_STACK, HANDYBOARD_RAM, ROBOT_SET, footprint
from somrl.learner.system import allocate


@pytest.mark.parametrize("version", [1, 2, 3, 4, 5, 6])
def test_the_bytes_are_those_of_the_allocated_arrays_in_16_bit_words(version):
    eta, d = 7, 3
    cfg = LearnerConfig(version=version, units=eta, **ROBOT_SET)
    f = footprint(cfg, d)
    s = allocate(cfg.kernel_params(d))
    n = eta**d
    direct = version in (3, 4)
    # Table 6.1: input weights eta^d d (direct) or d eta; output weights eta^d; a log unless fixed
    assert f.arrays["input weights"] == ((n * d, 2 * n * d) if direct else (d * eta, 2 * d * eta))
    assert f.arrays["input weights"][0] == s.in_w.size
    for name in ("output weights", "eligibilities", "last-firing times", "fired-unit list"):
        assert f.arrays[name] == (n, 2 * n)
    assert f.arrays["state log"] == ((0, 0) if version in (1, 2) else (200 * d, 400 * d))
    assert f.arrays["cooperation copy"] == ((n, 2 * n) if version % 2 == 0 else (0, 0))
    assert f.arrays["critic baseline"] == (0, 0)  # the task's critic keeps nothing
    assert f.data_bytes == sum(b for _, b in f.arrays.values())
    assert f.per_step["classification distance terms"] == (n * d if direct else d * eta)


def test_the_relative_critic_adds_its_baseline_in_words():
    plain = footprint(LearnerConfig(version=6, units=6, **ROBOT_SET), 2)
    mean = footprint(LearnerConfig(version=6, units=6, critic="relative", critic_trials=12, **ROBOT_SET), 2)
    ema = footprint(LearnerConfig(version=6, units=6, critic="relative", critic_baseline="exponential", **ROBOT_SET), 2)
    assert mean.arrays["critic baseline"] == (12, 24) and mean.data_bytes == plain.data_bytes + 24
    assert ema.arrays["critic baseline"] == (1, 2) and ema.data_bytes == plain.data_bytes + 2  # one 16-bit word


def test_32_bit_words_double_the_word_arrays_and_the_verdict_follows_the_reservation():
    small = footprint(LearnerConfig(version=4, units=10, **ROBOT_SET), 3)
    wide = footprint(LearnerConfig(version=4, units=10, **(ROBOT_SET | {"word_size": 32})), 3)
    assert wide.arrays["output weights"][1] == 2 * small.arrays["output weights"][1]
    assert wide.arrays["last-firing times"] == small.arrays["last-firing times"]  # labels stay 16-bit
    assert small.data_bytes == 17_200 and not small.fits  # 17,200 + 16,384 > 32,768
    assert footprint(LearnerConfig(version=4, units=10, **ROBOT_SET), 3, reserved=15_000).fits
    assert small.reserved == CODE_AND_STACK and HANDYBOARD_RAM == 32_768
    with pytest.raises(ValueError, match="reserved"):
        footprint(LearnerConfig(version=1, units=2), 2, reserved=40_000)


def test_memory_command(capsys):
    assert main(["memory", "--learner-version", "6", "--units", "8", "--task", "small-angles", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["config"]["word_size"] == 16 and out["config"]["log_every"] == 5
    assert out["data_bytes"] == 1472 and out["fits"] is True and out["ram_bytes"] == 32768
    assert main(["memory", "--learner-version", "3", "--units", "8", "--task", "small-angles"]) == 0
    text = capsys.readouterr().out
    assert "1,568" in text and "fits" in text
    assert main(["memory", "--learner-version", "7"]) == 2
    assert "version" in capsys.readouterr().err
    assert main(["memory", "--reserved", "99999"]) == 2
    assert "reserved" in capsys.readouterr().err
