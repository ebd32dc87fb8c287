"""The peers' settings per task for the comparison (``somrl compare``): the best of a small sweep
over each classic peer's open parameters (``python benchmarks/compare_sweep.py --runs 20``: 20 runs
of each setting on seed 1, so that the comparison's seed-0 runs did not choose them; best by the
IQM of the ultimate success after 500 trials, then by the trials to 80 %).
docs/comparison/sweep.md lists every setting tried. The deep peers (DQN, PPO) enter with stable-baselines3's defaults."""

PRESETS: dict[str, dict[str, dict]] = {
    "small-angles": {
        "boxes": {
            "units": 8,
            "trust": 50.0,
            "merit": "life"
        },
        "ase-ace": {
            "units": 12,
            "alpha": 100.0,
            "sigma": 0.1
        },
        "sarsa": {
            "tiles": 16,
            "alpha": 0.1,
            "lam": 1.0
        }
    },
    "large-angles": {
        "boxes": {
            "units": 8,
            "trust": 20.0,
            "merit": "life"
        },
        "ase-ace": {
            "units": 6,
            "alpha": 100.0,
            "sigma": 0.01
        },
        "sarsa": {
            "tiles": 16,
            "alpha": 0.05,
            "lam": 1.0
        }
    },
    "two-trailers": {
        "boxes": {
            "units": 12,
            "trust": 20.0,
            "merit": "outcome"
        },
        "ase-ace": {
            "units": 14,
            "alpha": 1000.0,
            "sigma": 0.01
        },
        "sarsa": {
            "tiles": 32,
            "alpha": 0.5,
            "lam": 0.99
        }
    }
}
"""``PRESETS[task][method]``: the fields set on top of the method's defaults."""
