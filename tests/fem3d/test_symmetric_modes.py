"""A reduced solid (its faces on the mirror planes sliding) has exactly the symmetric modes of
the whole: checked against the unfolded mesh solved whole, clamped and free–free."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.geometry.symmetry import PLANES, mirrored_mesh

P = ChiselParams()
#: the reduced and the whole mesh pose the same discrete problem for the symmetric modes:
#: their frequencies agree to the eigen solution's round-off (residuals ~1e-10: ω² to ~1e-15)
SAME_PROBLEM_REL = 1e-9
#: energy and mass fractions of the same mode on either mesh, to round-off
SAME_FRACTION_ABS = 1e-8


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    from chisel.geometry.graded_mesh import graded_mesh

    quarter = graded_mesh(parametric_source(P, "drawing"), h_mm=6.0, mirror_planes=PLANES,
                          cache_dir=tmp_path_factory.mktemp("meshes"))
    return quarter, mirrored_mesh(quarter)


@pytest.fixture(scope="module")
def clamped(meshes):
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material

    return tuple(find_axial_modes(m, Material.from_params(P), n_axial=4) for m in meshes)


def test_the_reduced_solid_has_the_whole_solids_axial_modes(clamped):
    reduced, whole = clamped
    assert reduced.modes.assembly.mirror_planes == PLANES and not whole.modes.assembly.mirror_planes
    assert reduced.modes.n_modes < whole.modes.n_modes
    np.testing.assert_allclose(reduced.axial_frequencies_hz, whole.axial_frequencies_hz,
                               rtol=SAME_PROBLEM_REL)
    r, w = reduced.classes, whole.classes
    i, j = list(reduced.axial), list(whole.axial)
    for a, b in ((r.energy_fractions, w.energy_fractions),
                 (r.circumferential_fraction, w.circumferential_fraction),
                 (r.effective_mass_fractions, w.effective_mass_fractions)):
        np.testing.assert_allclose(a[i], b[j], atol=SAME_FRACTION_ABS)


def test_every_reduced_mode_is_a_mode_of_the_whole(clamped):
    reduced, whole = clamped
    f, g = reduced.modes.frequencies_hz, whole.modes.frequencies_hz
    below = f < g.max()
    nearest = np.abs(g[None, :] / f[below, None] - 1.0).min(axis=1)
    assert np.all(nearest <= SAME_PROBLEM_REL), nearest


def test_a_free_reduced_solid_keeps_one_rigid_mode_and_the_whole_symmetric_spectrum(meshes):
    from chisel.fem3d.forms import Material
    from chisel.fem3d.modal import assemble, modes_from_assembly

    material = Material.from_params(P)
    reduced, whole = (modes_from_assembly(assemble(m, material, clamp=None), n_modes=n)
                      for m, n in zip(meshes, (3, 24), strict=True))
    assert len(reduced.rigid_eigenvalues) == 1 and len(whole.rigid_eigenvalues) == 6
    f, g = reduced.frequencies_hz, whole.frequencies_hz
    assert f.max() < g.max()
    nearest = np.abs(g[None, :] / f[:, None] - 1.0).min(axis=1)
    assert np.all(nearest <= SAME_PROBLEM_REL), (f, g)
