"""Reports from a result store: Tables 5.2-5.4 next to the thesis, learning-curve pages."""

from pathlib import Path

from somrl.files import write_atomic
from somrl.report.tables import (
    TABLES,
    bootstrap_ci,
    case_mad,
    mad,
    markdown_report,
    summarise,
    table_csv,
    thesis_values,
)
from somrl.store import ResultStore

__all__ = ["thesis_values", "summarise", "bootstrap_ci", "mad", "table_csv", "markdown_report", "TABLES",
           "write_report", "headline_lines"]


def headline_lines(summary: dict, claims: list) -> list[str]:
    """The report's headline in a few lines: per table, its cells, our mean ultimate success rate against the
    thesis's and the MAD between them; then how many of Chapter 6's claims hold
    (:func:`somrl.report.claims.check_claims`'s verdicts)."""
    lines = []
    for case, table in TABLES.items():
        cells = [c for k, c in summary.items() if k[0] == case]
        if not cells:
            continue
        paired = [c for c in cells if c.thesis is not None]
        m, n = case_mad(summary, case)
        text = (f"Table {table}: {len(cells)} cell{'s' if len(cells) > 1 else ''}, ours "
                f"{sum(c.ours for c in cells) / len(cells):.1f} % on average")
        if paired:
            theirs = f"the thesis's {sum(c.thesis for c in paired) / n:.1f} %, a MAD of {m:.2f} pp"
            text += (f" against {theirs}" if n == len(cells) else
                     f"; on the {n} with a thesis value, ours {sum(c.ours for c in paired) / n:.1f} % against {theirs}")
        lines.append(text)
    verdicts = [holds for _, holds, _ in claims]
    computed = [v for v in verdicts if v is not None]
    if not computed:
        lines.append(f"claims of Chapter 6: none of the {len(verdicts)} can be checked on this store's cells")
    else:
        missing = len(verdicts) - len(computed)
        lines.append(f"claims of Chapter 6: {sum(computed)} of {len(verdicts)} hold"
                     + (f" ({missing} need cells this store does not have)" if missing else ""))
    return lines


def write_report(store_dir, out_dir=None, thesis_csv=None, curves=None, allow_damaged: bool = False,
                 on_headline=None) -> list:
    """Write ``table-5.x.csv`` and ``report.md``; return the paths. ``on_headline(lines)`` is given
    :func:`headline_lines`' lines.

    ``curves(cells, folder) -> [paths]`` draws the learning-curve pages into ``folder/curves``
    (``somrl.plots.curves.learning_curve_pages``; the report links them); ``None``: no pages.
    A store with damaged cells is refused (naming them) unless ``allow_damaged``."""

    store = ResultStore(store_dir, create=False)
    damaged = store.damaged()
    if damaged and not allow_damaged:
        names = "; ".join(f"{k} ({why})" for k, why in damaged[:5]) + ("; ..." if len(damaged) > 5 else "")
        raise ValueError(f"store: {len(damaged)} damaged cell(s): {names}; recompute them (somrl reproduce "
                         f"resumes), or report the finished cells only (allow_damaged=True)")
    cells = store.cells()
    if not cells:
        raise ValueError(f"dir: {store_dir} holds no finished cells")
    out = Path(out_dir) if out_dir is not None else Path(store_dir)
    out.mkdir(parents=True, exist_ok=True)
    thesis = thesis_values(thesis_csv)
    summary = summarise(cells, thesis)
    written = []
    for case, table in TABLES.items():
        if any(k[0] == case for k in summary):
            p = out / f"table-{table}.csv"
            write_atomic(p, table_csv(summary, case).encode())
            written.append(p)
    p = out / "report.md"
    from somrl.report.claims import check_claims, claims_markdown

    claims = check_claims(summary, cells, thesis)
    text = markdown_report(summary) + "\n" + claims_markdown(summary, cells, thesis, claims)
    if on_headline is not None:
        on_headline(headline_lines(summary, claims))
    if curves is not None:
        pages = curves(cells, out / "curves")
        written += pages
        text += "\n## Learning curves\n\n" + "\n".join(
            f"- [{pg.stem}](curves/{pg.name})" for pg in pages) + "\n"
    write_atomic(p, text.encode())
    written.append(p)
    return written
