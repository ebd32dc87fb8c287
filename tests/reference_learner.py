"""A plain-Python reference of the learning system, written from the thesis (§4, §6.3.3).

It shares nothing with the compiled kernels but the draw order of the initial weights
(which any two implementations must agree on to be compared run by run) and the
conventions documented in ``LearnerConfig``. It is deliberately naive: winners and
neighbourhoods are found by scanning every unit with the thesis's formulas.
"""

from __future__ import annotations

import itertools

import numpy as np


class ReferenceLearner:
    def __init__(self, cfg, bounds, seed):
        self.cfg = cfg
        self.bounds = [(float(a), float(b)) for a, b in bounds]
        self.d = len(self.bounds)
        self.eta = cfg.units
        self.partition = ["fixed", "direct", "indexed"][(cfg.version - 1) // 2]
        self.cooperative = cfg.version % 2 == 0
        # all labels (d-tuples, 0-based) in the thesis's label order
        self.labels = list(itertools.product(range(self.eta), repeat=self.d))
        rng = np.random.default_rng(seed)
        self.w = [cfg.output_init * (2.0 * rng.random() - 1.0) for _ in self.labels]
        centres = [[lo + (j + 0.5) * (hi - lo) / self.eta for j in range(self.eta)] for lo, hi in self.bounds]
        grid = getattr(cfg, "som_init", "random") == "grid"
        if self.partition == "fixed" or (grid and self.partition == "indexed"):
            self.v = centres
        elif grid:
            self.v = [[centres[i][lab[i]] for i in range(self.d)] for lab in self.labels]
        elif self.partition == "direct":
            self.v = [[lo + (hi - lo) * rng.random() for (lo, hi) in self.bounds] for _ in self.labels]
        else:
            self.v = [[lo + (hi - lo) * rng.random() for _ in range(self.eta)] for lo, hi in self.bounds]
        self.v0 = [list(row) for row in self.v]
        self.T = 0
        self._new_trial()

    def _new_trial(self):
        self.t = 0
        self.trace = {}  # unit -> (eligibility at last firing, time of last firing)
        self.log = []
        self.prev = None

    # --------------------------------------------------------------- classification
    def winner(self, x):
        """Eq 4.1-4.2: Manhattan distance over every unit; ties to the lowest label."""
        if self.partition == "direct":
            dists = [sum(abs(vi - xi) for vi, xi in zip(v, x)) for v in self.v]
            return min(range(len(dists)), key=lambda u: (dists[u], u))
        if self.partition == "fixed":
            # every unit of the product grid has weight vector (centre_1[c_1], ..., centre_d[c_d])
            dists = [sum(abs(self.v[i][lab[i]] - x[i]) for i in range(self.d)) for lab in self.labels]
            return min(range(len(dists)), key=lambda u: (dists[u], u))
        lab = []
        for i in range(self.d):
            dd = [abs(vj - x[i]) for vj in self.v[i]]
            lab.append(min(range(self.eta), key=lambda j: (dd[j], j)))
        return self.labels.index(tuple(lab))

    # --------------------------------------------------------------- eligibility
    def _decayed(self, e, n):
        L = self.cfg.half_life
        if self.cfg.decay == "exact":
            return e * 0.5 ** (n / L)
        e_hat = e / 2 ** (n // L)  # eq 6.2
        return e_hat - e_hat * (n % L) / (2 * L)  # eq 6.3

    def act(self, x):
        x = [float(a) for a in x]
        s = self.winner(x)
        self.t += 1
        if self.partition != "fixed" and len(self.log) < self.cfg.log_length:
            self.log.append(x)
        entry_only = self.cfg.fire_on == "entry"
        if not (entry_only and s == self.prev):
            if s in self.trace:
                e, t0 = self.trace[s]
                e = self._decayed(e, self.t - t0)
            else:
                e = 0.0
            self.trace[s] = (min(e + self.cfg.base_eligibility, self.cfg.saturation), self.t)
        self.prev = s
        return 1 if self.w[s] > 0 else 0

    # --------------------------------------------------------------- end of trial
    @staticmethod
    def _lattice_distance(a, b):
        return max(abs(p - q) for p, q in zip(a, b))

    def end_trial(self, success):
        self.T += 1
        T, t_final, cfg = self.T, self.t, self.cfg
        if self.partition != "fixed" and not success and t_final > 0:
            W0 = 2 * (self.eta - 1) if cfg.som_width_start is None else cfg.som_width_start
            if cfg.som_width_trials <= 1 or T >= cfg.som_width_trials:
                W = 0.0
            elif cfg.som_width_shape == "exponential":
                W = W0 * 0.5 ** (5 * (T - 1) / (cfg.som_width_trials - 1))
            else:
                W = W0 * (1 - (T - 1) / (cfg.som_width_trials - 1))
            gain = (1 / T) * min(1.0, 2 / t_final)  # alpha (4.7) * gamma (4.8), f' = 1
            for x in self.log:
                if self.partition == "direct":
                    s = self.winner(x)
                    for u, lab in enumerate(self.labels):
                        if self._lattice_distance(lab, self.labels[s]) <= W / 2:  # eq 4.5
                            self.v[u] = [vi + gain * (xi - vi) for vi, xi in zip(self.v[u], x)]  # eq 4.6
                else:
                    for i in range(self.d):
                        dd = [abs(vj - x[i]) for vj in self.v[i]]
                        c = min(range(self.eta), key=lambda j: (dd[j], j))
                        for j in range(self.eta):
                            if abs(j - c) <= W / 2:
                                self.v[i][j] += gain * (x[i] - self.v[i][j])
        f = 1.0 if success else -1.0
        sig = 1 / (1 + ((T - 1) // 10 if cfg.schedule == "staircase" else (T - 1) / 10))  # eq 4.4
        for u, (e, t0) in self.trace.items():
            e = self._decayed(e, t_final - t0)
            sign = 1.0 if self.w[u] > 0 else -1.0
            self.w[u] = sign * (abs(self.w[u]) + e * sig * f)  # eq 4.3
        if self.cooperative and T <= cfg.coop_trials and cfg.coop_width >= 2:
            b = 1 / (2 + ((T - 1) // 10 if cfg.schedule == "staircase" else (T - 1) / 10))  # eq 4.11
            old = list(self.w)
            for i, lab in enumerate(self.labels):
                hood = [n for n, other in enumerate(self.labels)
                        if self._lattice_distance(lab, other) <= cfg.coop_width / 2]
                self.w[i] = (1 - b) * old[i] + b * sum(old[n] for n in hood) / len(hood)  # eq 4.10
        self._new_trial()
