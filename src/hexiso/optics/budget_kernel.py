"""What the budgets of many isolators on one telescope share, computed once.

A Monte Carlo of the budget or a design search evaluates :func:`hexiso.optics.budget.
jitter_budget` for many isolators under the same telescope and the same sources. Two
things in it depend on neither the isolator nor its struts:

- the telescope's modal terms (:class:`hexiso.response.condensed.CondensedPayload`): its
  Craig-Bampton modes condensed on its boundary at each frequency;
- each broadband source's CSD (the wheels spread over their speed range, a measured
  spectrum) on the grid.

:class:`BudgetKernel` keeps both at the frequencies every design is solved at (the
analysis grid, the band edges, the wheel lines at their sampled speeds); each design
then adds only its own (the grid points around its own modes, the speeds the worst-case
search tries). The budget is the same, term for term, as without it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from hexiso.disturbance.base import Source
from hexiso.optics.jitter import JitterAnalysis
from hexiso.response.condensed import CondensedPayload
from hexiso.response.grid import FrequencyMemo

__all__ = ["BudgetKernel"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


class BudgetKernel:
    """The condensed telescope and the sources' spectra, kept across budgets.

    Pass one to :func:`hexiso.optics.budget.jitter_budget` (``kernel=``) for every
    isolator of a loop; a kernel built on one telescope is not used for another (the
    configurations it does not carry go through the general solve). Pickled, it travels
    empty: each worker process fills its own.

    Examples
    --------
    >>> from hexiso.optics.budget_kernel import BudgetKernel
    >>> kernel = BudgetKernel()
    >>> kernel.payload is None  # until the first budget names its telescope
    True
    """

    def __init__(self) -> None:
        self.payload: CondensedPayload | None = None
        self._spectra: dict[int, tuple[Source, FrequencyMemo]] = {}

    def __getstate__(self) -> dict[str, object]:
        # a kernel travels empty (to a worker process, a Dask worker): each process
        # fills its own tables
        return {}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__init__()  # type: ignore[misc]

    def payload_for(self, analysis: JitterAnalysis) -> CondensedPayload | None:
        """The condensed telescope of ``analysis``' isolated configurations (built from
        the first one on the first call; None when none is a Craig-Bampton payload on
        struts)."""
        if self.payload is None:
            for model in analysis.models.values():
                if CondensedPayload.applies(model):
                    self.payload = CondensedPayload(model)
                    break
        return self.payload

    def _memo(self, source: Source) -> FrequencyMemo:
        known = self._spectra.get(id(source))
        if known is not None and known[0] is source:
            return known[1]
        memo = FrequencyMemo(lambda f: (np.asarray(source.csd(f)),))
        self._spectra[id(source)] = (source, memo)
        return memo

    def remember(self, sources: Sequence[Source], grid: Array, lines: Array) -> None:
        """Keep the spectra of the broadband ``sources`` on ``grid`` and the telescope's
        terms on ``grid`` and ``lines`` (Hz)."""
        for src in sources:
            if not hasattr(src, "lines") or getattr(src, "rpm_range", None) is not None:
                self._memo(src).remember(grid)
        if self.payload is not None:
            self.payload.remember(np.union1d(grid, lines))

    def csd(self, source: Source, f: Array) -> CArray:
        """``source.csd(f)``, (N, 6, 6): from the table where it was remembered."""
        return np.asarray(self._memo(source)(f)[0])
