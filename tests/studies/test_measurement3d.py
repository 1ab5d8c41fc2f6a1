"""The gauge's record simulated in 3D: against the 1D rod, a direct integrator, and its decay."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as sla
import tolerances as tol
from chisel.damping import RayleighCoefficients
from chisel.fem3d import Material, assemble, classify_modes
from chisel.fem3d.gauge import GaugeSpec, bridge_vector
from chisel.fem3d.mesh import box_tet_mesh
from chisel.fem3d.response import Impact, impact_load, modal_response, modes_below, sample_times
from chisel.geometry import ChiselParams, gauge_z
from chisel.geometry.source import parametric_source
from chisel.studies.damping_law import paper_law
from chisel.studies.measurement import rod_strain_same_pulse
from scipy.signal import butter, hilbert, sosfiltfilt

CUTOFF_HZ = 30e3  #: three axial modes of the 231 mm cylinder (5.6, 16.8, 28.0 kHz)
PAPER = RayleighCoefficients(3153.7, 8.86e-7)
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory):
    """The uniform clamped cylinder (gmsh, h = 6 mm, P2), its modes below the cutoff."""
    from chisel.geometry.mesh import mesh_solid

    p = ChiselParams()
    mesh = mesh_solid(parametric_source(p, "uniform_cylinder"), h_mm=6.0, mesher="gmsh",
                      cache_dir=tmp_path_factory.mktemp("cache"))
    assembly = assemble(mesh, Material.from_params(p))
    modes = modes_below(assembly, CUTOFF_HZ)
    spec = GaugeSpec(z=gauge_z(p))
    rows = {b: bridge_vector(assembly.basis, spec, b) for b in ("quarter", "half")}
    return p, modes, classify_modes(modes), rows


def _amplitudes(cylinder, coefficients, impact, bridge):
    _, modes, classes, rows = cylinder
    r = modal_response(modes, coefficients, impact, cutoff_hz=CUTOFF_HZ)
    kinds = np.array(classes.kinds)
    return r.output_amplitudes(rows[bridge]), kinds, modes.frequencies_hz


@pytest.mark.slow
def test_centred_cylinder_gauge_matches_the_rod(cylinder):
    p, modes, _, rows = cylinder
    impact = Impact(duration=0.8 / CUTOFF_HZ)
    t = sample_times(2e-3, 1e6)
    strain = modal_response(modes, PAPER, impact, cutoff_hz=CUTOFF_HZ).output(rows["quarter"], t)
    rod = rod_strain_same_pulse(parametric_source(p, "uniform_cylinder"), paper_law(), impact, t,
                                CUTOFF_HZ)
    change = np.linalg.norm(strain - rod) / np.linalg.norm(rod)
    assert change < tol.GAUGE_3D_VS_1D_RMS, f"3D vs 1D RMS difference {change:.3g}"
    assert strain[np.argmax(np.abs(strain) > 0.3 * np.abs(strain).max())] < 0  # compression


@pytest.mark.slow
def test_centred_blow_shows_no_bending(cylinder):
    amp, kinds, _ = _amplitudes(cylinder, PAPER, Impact(duration=0.8 / CUTOFF_HZ), "quarter")
    axial = np.abs(amp[kinds == "axial"]).max()
    bending = np.abs(amp[kinds == "bending"]).max()
    assert bending < tol.BENDING_FLOOR_REL * axial, f"bending/axial = {bending / axial:.3g}"


def _spectrum(y, fs):
    return np.fft.rfftfreq(len(y), 1 / fs), np.abs(np.fft.rfft(y))


@pytest.mark.slow
def test_eccentric_blow_quarter_sees_bending_half_cancels_it(cylinder):
    _, modes, _, rows = cylinder
    light = RayleighCoefficients(100.0, 1e-8)  # narrow peaks: bending lines are resolved
    impact = Impact(duration=0.8 / CUTOFF_HZ, eccentricity=1e-3)
    r = modal_response(modes, light, impact, cutoff_hz=CUTOFF_HZ)
    t = sample_times(40e-3, 250e3)
    f, quarter = _spectrum(r.output(rows["quarter"], t), 250e3)
    _, half = _spectrum(r.output(rows["half"], t), 250e3)
    amp, kinds, fk = _amplitudes(cylinder, light, impact, "quarter")
    axial_peak = quarter[np.argmin(np.abs(f - fk[kinds == "axial"][0]))]
    strong = [k for k in np.flatnonzero(kinds == "bending")
              if abs(amp[k]) > tol.BENDING_FLOOR_REL * np.abs(amp[kinds == "axial"]).max()]
    assert len(strong) >= 4, f"bending modes seen by the quarter bridge: {fk[strong]}"
    for k in strong:
        band = np.abs(f - fk[k]) < max(0.004 * fk[k], 2 * f[1])  # 2 bins at least
        peak = np.argmax(np.where(band, quarter, 0.0))
        assert quarter[peak] > tol.BENDING_FLOOR_REL * axial_peak, f"no peak at {fk[k]:.0f} Hz"
        assert quarter[peak] >= quarter[peak - 1] and quarter[peak] >= quarter[peak + 1]
        if np.abs(fk[kinds == "axial"] / fk[k] - 1).min() > 0.05:  # clear of axial skirts
            assert half[peak] < quarter[peak] / tol.HALF_BRIDGE_SPECTRUM, f"{fk[k]:.0f} Hz"
    half_amp, _, _ = _amplitudes(cylinder, light, impact, "half")
    ratio = np.abs(amp[strong]) / np.abs(half_amp[strong])
    assert ratio.min() > tol.HALF_BRIDGE_SUPPRESSION, f"half/quarter 1/{ratio.min():.3g}"


def _decay_xi(y, fs, f0):
    sos = butter(4, [0.93 * f0, 1.07 * f0], btype="bandpass", fs=fs, output="sos")
    env = np.abs(hilbert(sosfiltfilt(sos, y)))
    n = len(y)
    window = slice(n // 5, 4 * n // 5)
    slope = np.polyfit(np.arange(n)[window] / fs, np.log(env[window]), 1)[0]
    return -slope / (2 * math.pi * f0)  # ξω = −slope; f0 is ω*/2π, ω = ω*/√(1−ξ²) ≈ ω*


@pytest.mark.slow
def test_decay_at_each_axial_frequency_gives_the_3d_mode_xi(cylinder):
    _, modes, classes, rows = cylinder
    c = RayleighCoefficients(200.0, 2e-8)  # ξ = 3.2e-3, 2.0e-3, 2.3e-3: a law, not a constant
    t = sample_times(20e-3, 250e3)
    y = modal_response(modes, c, Impact(duration=0.8 / CUTOFF_HZ),
                       cutoff_hz=CUTOFF_HZ).output(rows["quarter"], t)
    axial = [k for k, kind in enumerate(classes.kinds) if kind == "axial"]
    assert len(axial) == 3
    for k in axial:
        w = modes.omega[k]
        xi = c.damping_ratios(w)
        f_damped = w * math.sqrt(1 - xi**2) / (2 * math.pi)
        assert _decay_xi(y, 250e3, f_damped) == pytest.approx(xi, rel=tol.DECAY_XI_REL)


@pytest.mark.slow
def test_modal_sum_equals_newmark_on_the_full_damped_system():
    mesh = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=100, cells=(2, 2, 10))
    a = assemble(mesh, Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0))
    cutoff = 100e3
    impact = Impact(duration=2 / cutoff, eccentricity=1e-3, tilt_deg=5.0)
    row = bridge_vector(a.basis, GaugeSpec(z=0.05), "quarter")
    t = sample_times(1e-3, 1e6)
    modal = modal_response(modes_below(a, cutoff), PAPER, impact,
                           cutoff_hz=cutoff).output(row, t)
    K, M = a.stiffness, a.mass
    C = PAPER.matrix(M, K)
    f, g = impact_load(a, impact)[a.free_dofs], row[a.free_dofs]
    dt, every = 2e-7, 5
    lu = sla.splu((K + 2 / dt * C + 4 / dt**2 * M).tocsc())
    u, v, acc = (np.zeros(K.shape[0]) for _ in range(3))
    out = [0.0]
    for k in range(1, (len(t) - 1) * every + 1):  # average acceleration, from rest
        un = lu.solve(f * impact.force(k * dt) + M @ (4 / dt**2 * u + 4 / dt * v + acc)
                      + C @ (2 / dt * u + v))
        v, acc, u = 2 / dt * (un - u) - v, 4 / dt**2 * (un - u) - 4 / dt * v - acc, un
        if k % every == 0:
            out.append(g @ u)
    after = t > impact.duration
    error = np.abs(np.array(out) - modal)[after].max() / np.abs(modal).max()
    assert error < tol.MODAL_VS_NEWMARK_PEAK, f"modal vs Newmark: {error:.3g} of the peak"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_fem3d_uses_damping_and_never_fem1d():
    files = sorted((ROOT / "fem3d").glob("*.py"))
    every = {f.name: _imports(f) for f in files}
    assert not [(n, i) for n, s in every.items() for i in s if i.startswith("chisel.fem1d")]
    assert "chisel.damping" in every["response.py"]


def test_impact_load_has_the_resultant_and_moment_asked():
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=40, cells=(2, 2, 4))
    a = assemble(mesh, Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0))
    impact = Impact(duration=1e-5, eccentricity=1.5e-3, tilt_deg=10.0, direction_deg=30.0)
    f = impact_load(a, impact)
    split = a.basis.split_indices()  # P2: the edge dofs carry force too
    resultant = np.array([f[idx].sum() for idx in split])
    assert np.allclose(resultant, impact.force_direction, atol=1e-12)
    xy = a.basis.doflocs[:2, split[2]]
    centre = xy @ f[split[2]] / resultant[2]  # where the axial resultant acts
    assert np.allclose(centre, impact.offset, atol=1e-9), centre


def test_bad_impact_and_gauge_input():
    with pytest.raises(ValueError, match="pulse duration"):
        Impact(duration=0.0)
    with pytest.raises(ValueError, match="tilt"):
        Impact(duration=1e-5, tilt_deg=95.0)
    with pytest.raises(ValueError, match="gauge length and width"):
        GaugeSpec(z=0.1, length=0.0)


@pytest.mark.parametrize("order", [1, 2])
def test_gauge_reads_stretch_and_bending_fields_exactly(order):
    """u_z = ε0 z + κ y z: the +y flat reads ε0 + κ d/2, the half bridge ε0 (P1/P2 exact)."""
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=60, cells=(2, 3, 6))
    a = assemble(mesh, Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0),
                 order=order, clamp=None)
    _, y, z = a.basis.doflocs[:, a.basis.split_indices()[2]]
    eps0, kappa = 1e-4, 2e-2  # [-], [1/m]
    u = np.zeros(a.basis.N)
    u[a.basis.split_indices()[2]] = eps0 * z + kappa * y * z
    spec = GaugeSpec(z=0.031, length=4e-3, width=2e-3)
    assert bridge_vector(a.basis, spec, "quarter") @ u == pytest.approx(eps0 + kappa * 6e-3,
                                                                          rel=1e-12)
    assert bridge_vector(a.basis, spec, "half") @ u == pytest.approx(eps0, rel=1e-12)


@pytest.mark.slow
def test_fig6_panel_labels_bending_only_for_the_eccentric_blow(cylinder, tmp_path):
    from chisel.studies.damping_law import DampingLawOptions
    from chisel.studies.measurement import Simulate3DOptions, SolvedSolid, measure
    from chisel.studies.report.measurement_figure import lateral_peaks, measurement_figure
    from chisel.studies.report.output import save_figure

    p, modes, classes, _ = cylinder
    solid = SolvedSolid(assembly=modes.assembly, modes=modes, classes=classes,
                        top_hz=CUTOFF_HZ)
    source = parametric_source(p, "uniform_cylinder")
    runs = [measure(source, solid, Simulate3DOptions(cutoff_hz=CUTOFF_HZ, check_cutoff=False,
                                                     eccentric_mm=e),
                    DampingLawOptions()) for e in (0.0, 1.0)]
    assert lateral_peaks(runs[0]) == []
    labels = lateral_peaks(runs[1])
    assert labels and all(text.startswith("B") for _, text in labels)
    path = save_figure(measurement_figure(runs, ["3D centred", "3D 1 mm eccentric"],
                                          title="t"), tmp_path / "fig6_3d.png")
    assert path.stat().st_size > 10000


def test_free_amplitude_is_the_envelope_of_each_modal_coordinate():
    from chisel.fem3d.response import free_amplitudes, modal_coordinates

    omega = 2 * math.pi * np.array([5e3, 17e3, 40e3])
    c, impact = RayleighCoefficients(300.0, 5e-8), Impact(duration=2e-5)
    t = np.linspace(impact.duration, 3e-3, 300001)
    eta = modal_coordinates(omega, np.ones(3), c, impact, t)
    envelope = free_amplitudes(omega, np.ones(3), c, impact)[:, None] * np.exp(
        -c.damping_ratios(omega)[:, None] * omega[:, None] * t)
    assert np.all(np.abs(eta) <= envelope * (1 + 1e-9))
    assert np.max(np.abs(eta) / envelope, axis=1) == pytest.approx(1.0, abs=1e-4)  # touches


def test_gauge_over_an_edge_and_blow_off_the_face_are_refused():
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=60, cells=(2, 3, 6))
    a = assemble(mesh, Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0))
    with pytest.raises(ValueError, match="runs over an edge"):  # aimed at the (5, 6) corner
        bridge_vector(a.basis, GaugeSpec(z=0.03, width=2e-3, angle_deg=50.0), "quarter")
    with pytest.raises(ValueError, match="lies outside the impact face"):
        impact_load(a, Impact(duration=1e-5, eccentricity=20e-3))
