"""The report against a reference table (the paper's), side by side, with rank agreement and the bar.

``configs/reference/paper_table.yaml`` holds the paper's Table "Performance comparison of control
methods across test terrains" as data; :func:`load_reference` validates such a file and
:func:`compare` sets the report's cells beside it:

* per cell (method × material): volume mean ± std, volume over the material's best mean, P-stop
  rate with the paper's 95 % Wilson interval, completion, and which differences go beyond the
  paper's own spread (:func:`beyond_spread`);
* Spearman's ρ between simulation and paper over the cells both have, for the P-stop rate and
  for the normalised volume;
* the fidelity bar (:func:`evaluate_bar`), one PASS/FAIL line per claim, N/A when a cell it
  needs is missing.

:func:`attach` adds the comparison to a rendered report in any of its formats.
"""

from excavate.report.reference.bar import Check, Values, evaluate_bar
from excavate.report.reference.compare import (
    Comparison,
    Correlation,
    Row,
    beyond_spread,
    compare,
    spearman,
    wilson_interval,
)
from excavate.report.reference.render import attach, comparison_dict, renderable
from excavate.report.reference.table import (
    ReferenceCell,
    ReferenceSource,
    ReferenceTable,
    load_reference,
)

__all__ = [
    "Check",
    "Comparison",
    "Correlation",
    "ReferenceCell",
    "ReferenceSource",
    "ReferenceTable",
    "Row",
    "Values",
    "attach",
    "beyond_spread",
    "compare",
    "comparison_dict",
    "evaluate_bar",
    "load_reference",
    "renderable",
    "spearman",
    "wilson_interval",
]
