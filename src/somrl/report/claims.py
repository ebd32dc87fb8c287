"""The claims of Chapter 6, each checked by a stated numeric criterion on our results.

Every check returns ``(holds, detail)`` (``holds`` is None when the cells it needs are missing); where a claim can be judged from the thesis's own
tables too, the same criterion is applied to them, so that the criterion itself can be read.
"""

from __future__ import annotations

import itertools

import numpy as np

from somrl.thesis import VERSIONS, cell_position

__all__ = ["check_claims"]


def _ult(summary, case, units, v):
    s = summary.get((case, units, v))
    return None if s is None else s.ours


def _best_counts(values: dict[tuple[int, int, int], float], tol: float) -> tuple[dict[int, int], int]:
    counts = {v: 0 for v in VERSIONS}
    sets = sorted({(c, u) for c, u, _ in values})
    n = 0
    for c, u in sets:
        row = {v: values[(c, u, v)] for v in VERSIONS if (c, u, v) in values}
        if len(row) < len(VERSIONS):
            continue
        n += 1
        best = max(row.values())
        for v, x in row.items():
            if x >= best - tol:
                counts[v] += 1
    return counts, n


def claim_v6_best(summary, thesis, tol=1.0):
    ours, n = _best_counts({k: s.ours for k, s in summary.items()}, tol)
    th, _ = _best_counts({k: thesis[k] for k in summary if k in thesis}, tol)
    if n == 0:
        return None, "no complete experiment set"
    holds = bool(ours[6] == max(ours.values()))
    fmt = lambda c: ", ".join(f"v{v} {c[v]}" for v in VERSIONS)
    return holds, (f"best or within {tol:g} pp of the best, over {n} complete experiment sets — ours: {fmt(ours)}; "
                   f"thesis (same criterion): {fmt(th)}")


def claim_v2_fast(cells_by_key):
    parts, ok = [], True
    found = False
    for u in (7, 8):
        c = cells_by_key.get((1, u, 2))
        if c is None:
            continue
        found = True
        rate = 100 * c.success[:, 50:100].mean()
        ok &= rate > 95
        parts.append(f"{u} units: {rate:.1f} % over trials 51-100")
    if not found:
        return None, "cells not computed"
    return bool(ok), "; ".join(parts) + " (criterion: > 95 %)"


def claim_v1v2_nothing_small(summary):
    vals = {(v, u): _ult(summary, 2, u, v) for v in (1, 2) for u in range(2, 6)}
    present = {k: x for k, x in vals.items() if x is not None}
    if not present:
        return None, "cells not computed"
    holds = bool(all(x < 5.0 for x in present.values()))
    detail = ", ".join(f"v{v}@{u}: {x:.1f}" for (v, u), x in sorted(present.items()))
    return holds, f"case 2, units 2-5 (criterion: every ultimate success rate < 5 %): {detail}"


def claim_direct_falls(summary):
    parts, ok = [], True
    for v in (3, 4):
        mid = [x for u in (5, 6, 7) if (x := _ult(summary, 2, u, v)) is not None]
        high = [x for u in (8, 9, 10) if (x := _ult(summary, 2, u, v)) is not None]
        if not mid or not high:
            return None, "cells not computed"
        drop = max(mid) - float(np.mean(high))
        ok &= drop >= 15
        parts.append(f"v{v}: best of 5-7 units {max(mid):.1f}, mean of 8-10 units {np.mean(high):.1f} (drop {drop:.1f})")
    return bool(ok), "case 2 (criterion: drop >= 15 pp): " + "; ".join(parts)


def claim_v2_odd_even(summary):
    vals = {u: _ult(summary, 3, u, 2) for u in range(4, 11)}
    if any(x is None for x in vals.values()):
        return None, "cells not computed"
    evens_high = all(vals[u] > vals[u - 1] and vals[u] > vals[u + 1] for u in (6, 8))
    detail = ", ".join(f"{u}: {x:.1f}" for u, x in vals.items())
    return bool(evens_high), f"case 3 v2 by units (criterion: 6 and 8 units above both odd neighbours): {detail}"


def claim_v4_crash_recover(cells_by_key):
    parts, ok, found = [], True, False
    for u in (8, 9, 10):
        c = cells_by_key.get((3, u, 4))
        if c is None:
            continue
        found = True
        curve = 100 * c.success.mean(axis=0)
        block = 50  # blocks of the claim's trials 201-250 (§6.2.9's "after trial 250"), not the ultimate window
        blocks = curve[: (len(curve) // block) * block].reshape(-1, block).mean(axis=1)
        peak_before = blocks[:4].max()  # trials 1-200
        at_250 = blocks[4]  # trials 201-250
        end = blocks[-1]
        crash = peak_before - at_250 >= 10
        recover = end - at_250 >= 10
        ok &= crash and recover
        parts.append(f"{u} units: best {block}-trial block before 200 {peak_before:.1f}, 201-250 {at_250:.1f}, "
                     f"last {block} {end:.1f}")
    if not found:
        return None, "cells not computed"
    return bool(ok), ("case 3 v4 (criterion: a fall of >= 10 pp by trials 201-250 and a rise of >= 10 pp after): "
                + "; ".join(parts))


def _drops(series):
    return float(sum(max(0.0, a - b) for a, b in itertools.pairwise(series)))


def claim_v6_smooth(summary, thesis):
    parts, ok = [], True
    for case in (1, 2, 3):
        units = sorted({u for c, u, _ in summary if c == case})
        if len(units) < 3 or any((case, u, v) not in summary for u in units for v in VERSIONS):
            continue
        drops = {v: _drops([_ult(summary, case, u, v) or 0.0 for u in units]) for v in VERSIONS}
        th = {v: _drops([thesis.get((case, u, v), 0.0) for u in units]) for v in VERSIONS}
        best = min(drops, key=drops.get)
        ok &= drops[6] <= min(drops.values()) + 1e-9
        parts.append(f"case {case}: " + ", ".join(f"v{v} {drops[v]:.0f}" for v in VERSIONS)
                     + f" (smallest: v{best}; thesis: " + ", ".join(f"v{v} {th[v]:.0f}" for v in VERSIONS) + ")")
    if not parts:
        return None, "no case with three or more complete sizes"
    return bool(ok), "sum of decreases from one size to the next, pp (criterion: v6 smallest in every case): " + "; ".join(parts)


def check_claims(summary, cells, thesis) -> list[tuple[str, bool, str]]:
    by_key = {cell_position(c): c for c in cells}
    return [
        ("v6 does best or ties most often across the experiment sets (§6.2.8)", *claim_v6_best(summary, thesis)),
        ("v2 exceeds 95 % within 50 trials at 7-8 units on case 1 (§4.3.2, §6.2.3)", *claim_v2_fast(by_key)),
        ("v1 and v2 learn nothing below 6 units on case 2 (§6.2.2-6.2.3)", *claim_v1v2_nothing_small(summary)),
        ("v3 and v4 fall sharply at >= 8 units on case 2 (§6.2.4-6.2.5)", *claim_direct_falls(summary)),
        ("v2 oscillates between odd and even sizes on case 3 (§6.2.3)", *claim_v2_odd_even(summary)),
        ("v4 crashes mid-run on case 3 at >= 8 units and recovers after trial 250 (§6.2.9)",
         *claim_v4_crash_recover(by_key)),
        ("v6 shows the smoothest progression with size (§6.2.7)", *claim_v6_smooth(summary, thesis)),
    ]


def claims_markdown(summary, cells, thesis, claims=None) -> str:
    """The claims' table; ``claims``: :func:`check_claims`' verdicts where the caller has them already."""
    lines = ["## Claims of Chapter 6", "", "| claim | holds? | numbers |", "|---|---|---|"]
    for name, holds, detail in claims if claims is not None else check_claims(summary, cells, thesis):
        verdict = "not computed" if holds is None else ("holds" if holds else "does not hold")
        lines.append(f"| {name} | {verdict} | {detail} |")
    return "\n".join(lines) + "\n"
