"""The cheapest study path with every kind of cache entry, for the fault and kill tests.

The study's own 1D steps (``paper``, ``converge-1d``), 3D steps (a clamped prism's nested
P1/P2 refinement, :func:`chisel.studies.convergence.nested.refinement_sweep`, each level a
step) and a step holding a tet mesh in a dataclass (a
:class:`~chisel.studies.report.render.RenderSet`, as the ``compare`` step does), each
cached by :class:`~chisel.studies.steps.StepCache` under ``OUT/.cache``, inside ``OUT``'s
lock, with the results written by :mod:`chisel.studies.report.output`. Run as a script:
``python tests/reliability_study.py OUT``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from chisel.geometry import ChiselParams
from chisel.studies.report.output import output_lock, to_jsonable, write_csv, write_json
from chisel.studies.steps import StepCache

LEVELS_1D = 4  #: 1D levels (the quick study uses 5)


def _render_set(params: ChiselParams):
    """A RenderSet on the prism: the structure of the compare step's cached renders."""
    from chisel.fem3d.mesh import box_tet_mesh
    from chisel.studies.report.modeset import ModeSet
    from chisel.studies.report.render import RenderSet

    mesh = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=params.total_length_mm,
                        cells=(1, 1, 4))
    shape = np.sin(np.linspace(0.0, np.pi, mesh.n_points))[:, None] * np.ones(3)
    modes = ModeSet(mesh=mesh, frequencies_hz=np.array([5000.0]), kinds=("axial",),
                    axial_energy_fractions=np.array([0.99]), damping_ratios=np.array([0.05]),
                    shapes_m=shape[None], damping_law="Rayleigh")
    return {"mesh": {"nodes": mesh.n_points, "label": "prism"}}, RenderSet(modes=modes,
                                                                           picked=(0,))


def _prism(params: ChiselParams, cache: StepCache) -> list:
    """P1 (3 levels) and P2 (2 levels) nested refinement of a clamped square prism."""
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import box_tet_mesh
    from chisel.studies.convergence.nested import refinement_sweep

    prism = box_tet_mesh(width_mm=8.9, depth_mm=8.9, length_mm=params.total_length_mm,
                         cells=(1, 1, 8))
    material = Material.from_params(params)
    return [refinement_sweep(prism, material, order=o, levels=4 - o, n_axial=2, cache=cache,
                             inputs={"prism": 8}) for o in (1, 2)]


def run(out: Path) -> dict:
    """Run the steps into ``out`` and write ``results.json``; return the results."""
    from chisel.geometry.source import parametric_source
    from chisel.studies.convergence.rod import convergence_1d
    from chisel.studies.paper import reproduce_paper
    from chisel.studies.study import CODE_1D, StudyOptions, step_inputs

    params = ChiselParams()
    options = StudyOptions.preset(quick=True, levels_1d=LEVELS_1D)
    inputs = step_inputs(parametric_source(params), options)
    with output_lock(out):
        cache = StepCache(out / ".cache")
        paper, _ = cache.run("paper", lambda: reproduce_paper(params), inputs=inputs["paper"],
                             code=CODE_1D)
        conv1d, _ = cache.run("converge-1d", lambda: convergence_1d(params, levels=LEVELS_1D),
                              inputs=inputs["converge-1d"], code=CODE_1D)
        (info, renders), _ = cache.run("renders", lambda: _render_set(params),
                                       inputs={"prism": 4}, code=("chisel.studies.report.render",))
        prism = _prism(params, cache)
        results = to_jsonable({
            "paper": paper.to_dict(), "convergence_1d": conv1d.to_dict(), "renders": info,
            "render_shapes": renders.shapes_m, "render_points": renders.mesh.points_mm,
            "convergence_3d": [s.to_dict() for s in prism], "computed": cache.computed,
            "rejected": cache.rejected})
        write_csv(out / "levels.csv", ("step",), [(name,) for name in cache.computed])
        write_json(out / "results.json", results)
    return results


if __name__ == "__main__":
    run(Path(sys.argv[1]))
