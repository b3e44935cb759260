"""The end-to-end design study of the note: typed steps and the runner.

A study is a list of :class:`Step` objects. Each step is a function of the
:class:`StepContext` and of the typed results of the steps it depends on; it returns a
frozen result (numbers and computed objects, no text), or :class:`Skipped`.
:func:`run_study` resolves the dependencies, runs the steps in order, times them and
returns a :class:`StudyResult`. :mod:`hexiso.report` presents the results (tables,
figures, checks, ``results.json``) and writes the report.

The default steps (:func:`default_steps`, one module each in :mod:`hexiso.study.steps`):

1. ``telescope`` (:class:`TelescopeResult`): the built-in telescope FE model, its mass
   properties, modes with the interface clamped and free;
2. ``cubic`` (:class:`CubicResult`): the cubic hexapod of note Table 4 (the baseline), or
   the user's own design when the file gives one (:mod:`hexiso.study.configurations`:
   it is then first in every step, the note's designs references beside it);
3. ``optimisation`` (:class:`OptimisationResult`, uses ``cubic``): the note's two
   problems (``note-ldi``, ``note-di``) and their design maps;
4. ``transmissibility`` (:class:`TransmissibilityResult`, uses ``optimisation``): the
   user's design (when given), the adopted (``note-di`` optimum) and note Table 4;
5. ``jitter`` (:class:`JitterResult`, needs ``telescope``, uses ``optimisation``): the
   line of sight of note Fig. 5; without the optimisation step it computes the
   ``note-di`` optimum itself;
6. ``summary`` (:class:`SummaryResult`, uses ``cubic``, ``optimisation``,
   ``transmissibility``): what improved, by how much, over which band.

A step that is ``needs``-ed but not listed is added by the runner; a ``uses``-d step
that is not listed is passed as ``None`` (each step documents its fallback).

Adding a step is a function, a frozen result and one entry in the list. A step
that returns a :class:`hexiso.report.Presentation` is laid out as it is; for any other
result give :func:`hexiso.report.write_report` a presenter for its type::

    from hexiso.report import Check, Presentation, Table

    def my_step(ctx: StepContext, cubic: CubicResult) -> Presentation:
        ctx.say("computing something")              # progress (stderr in the CLI)
        with ctx.timer("solve"):                    # a sub-stage in the timing table
            f1 = float(cubic.frequencies_hz[0])     # the cubic step's typed result
        return Presentation(
            numbers={"f1": f1},
            tables=(Table("mine", "My table", ("f1 (Hz)",), ((f"{f1:.3f}",),), "Hz"),),
            checks=(Check("f1 above 0.5 Hz", f1 > 0.5, f"{f1:.3f} Hz"),),
            highlights=(f"f1 {f1:.3g} Hz",),
        )

    steps = (*default_steps(), Step("mine", "My analysis", my_step, needs=("cubic",)))
    study = run_study(load_inputs(None), steps)

No output is produced unless a progress callback is given; nothing is written to disk
here (see :func:`hexiso.report.write_report`).
"""

from __future__ import annotations

from hexiso.reference import (
    NOTE_EQ15,
    NOTE_TABLE4,
    NOTE_TABLE5_COUPLING,
    NOTE_TABLE5_HZ,
    REFERENCE_PAYLOAD,
)
from hexiso.study.inputs import QUICK_MESH_SIZE_MM, StudyInputs, StudySettings, load_inputs
from hexiso.study.run import run_study
from hexiso.study.step import (
    Progress,
    Skipped,
    Step,
    StepContext,
    StepRecord,
    StudyResult,
    resolve_steps,
)
from hexiso.study.steps import (
    CubicResult,
    JitterResult,
    OptimisationResult,
    SummaryResult,
    TelescopeResult,
    TransmissibilityResult,
    cubic_step,
    default_steps,
    jitter_step,
    optimisation_step,
    summary_step,
    telescope_step,
    transmissibility_step,
)

__all__ = [
    "NOTE_EQ15",
    "NOTE_TABLE4",
    "NOTE_TABLE5_COUPLING",
    "NOTE_TABLE5_HZ",
    "QUICK_MESH_SIZE_MM",
    "REFERENCE_PAYLOAD",
    "CubicResult",
    "JitterResult",
    "OptimisationResult",
    "Progress",
    "Skipped",
    "Step",
    "StepContext",
    "StepRecord",
    "StudyInputs",
    "StudyResult",
    "StudySettings",
    "SummaryResult",
    "TelescopeResult",
    "TransmissibilityResult",
    "cubic_step",
    "default_steps",
    "jitter_step",
    "load_inputs",
    "optimisation_step",
    "resolve_steps",
    "run_study",
    "summary_step",
    "telescope_step",
    "transmissibility_step",
]
