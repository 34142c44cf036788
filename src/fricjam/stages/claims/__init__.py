"""The paper's headline claims (docs/model.md#headline-claims) measured on the
aggregate files of a study (``fricjam claims``; ``results/claims.csv``).

Every claim is split into checkable statements, one row each of the catalogue
(``catalogue.tsv``, read by ``catalogue.entries``): the claim id, the key of the paper's
words (``paper.tsv``), the kind and target of the verdict, the tolerance, the resolution
(``F * CLAIM``: ``F`` times an earlier claim's measured value), ``limit`` (also judged per
size and at ``N -> inf`` by the finite-size study), ``over`` (the block of rows is repeated,
e.g. for every ``Q_opt`` reading), the measure (``measures.MEASURES``) and its arguments
(``KEY=VALUE``; ``low``, ``high``, ``high_modes`` and ``log_mu_star`` are
``measures.NAMED`` numbers) and the statement as tested, a template of the arguments,
``target``, ``tolerance``, ``band`` and ``slope_mu_max``. A row of the table holds the
statement, the measured value ``m`` with its standard error ``se``, the packings
and parameter points it rests on, and a verdict from ``verdict``:

- ``value`` (the paper gives a number ``t``): with the paper's precision ``tol`` (half a
  unit of the last digit it quotes: ``0.84`` -> 0.005, ``4`` -> 0.5, ``1%`` -> 0.5%; an
  order of magnitude such as ``mu* ~ 0.1`` -> half a decade), ``m`` is *consistent* when
  ``|m - t| <= tol + 2 se``, else the row ``disagrees``. A consistent row ``agrees`` when
  ``2 se <= resolution`` (the claim's ``tol`` unless it says otherwise: error bars no wider
  than the paper's precision) and is ``not resolved`` when the error bars are wider. Without
  a standard error (one packing) a value inside the tolerance agrees and any other is not
  resolved.
- ``above`` / ``below`` a bound ``b`` (``z_pp > 3``, "grows", "at least half"): ``agrees``
  when ``m - 2 se > b`` (``m + 2 se < b``), ``disagrees`` when ``m + 2 se < b``
  (``m - 2 se > b``), else ``not resolved`` (also without a standard error).
- ``exact`` (counts of one packing, Fig. 1): ``agrees`` when ``m == t``.

A row whose points or variables the study lacks is ``not resolved`` and its note names
them. Standard errors of derived values: differences and ratios by first-order
propagation of independent errors; crossovers (the ``mu`` where a curve passes half-way
between its values at the lowest and the highest ``mu``, interpolated in ``log10 mu``) by a
parametric bootstrap of the means (``measures.BOOTSTRAP`` draws, fixed seed, so reruns agree);
power-law slopes by weighted least squares on ``log10`` values.

Friction points: "low friction" is ``mu = LOW_MU`` and "high friction" ``mu = HIGH_MU``, the
ends of the paper's range; "large friction" for GA against CS is the largest ``mu >= 1``
both models have; the mode claims at "high friction" use ``MODES_HIGH_MU``
(``measures``). The main
curves are at ``main_N`` (``figures.main_N``; default the largest ``N``), GA with
``Na = models.MAIN_NA`` (the slopes of Fig. 5: ``Na = 32``, the paper's inset) when present.
"""


from .catalogue import (claim_rows, claims, entries, limit_measures, limit_rows, reading_ids,
                        value_claims)
from .measures import (Measure, Study, crossing_log10, difference, quotient,
                       relative_excess)
from .render import (catalogue_markdown, read_csv, results_markdown, summary, to_csv,
                     to_html, to_markdown)
from .rules import COLUMNS, KINDS, VERDICTS, Claim, Missing, verdict

__all__ = ["COLUMNS", "KINDS", "VERDICTS", "Claim", "Measure", "Missing", "Study",
           "catalogue_markdown", "claim_rows", "claims", "crossing_log10", "difference",
           "entries", "limit_measures", "limit_rows", "quotient", "read_csv", "reading_ids",
           "relative_excess", "results_markdown", "summary", "to_csv", "to_html",
           "to_markdown", "value_claims", "verdict"]
