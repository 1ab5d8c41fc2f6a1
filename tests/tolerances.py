"""Named tolerances, each with the reason for its size (as in sdypy-EMA's closeness criteria)."""

#: eigh and the QR state-space route solve the same 15x15 problem in double precision;
#: QR on the 30x30 first-order matrix loses a few digits to M^-1 K conditioning (~1e6).
EIG_ROUTES_REL = 1e-9

#: Table 1 reproduction: the issue's acceptance bound for the calibrated 15-element rod.
TABLE1_REL = 0.02

#: Formulas evaluated in double precision; the paper prints 6 digits for alpha.
FORMULA_REL = 1e-4

#: Same areas (to 4 ulp), two rods: the frequencies of a dense generalised eigh agree to the
#: rounding bound eps·λ_max/λ_1 = 5.9e-11 of the ~1 mm converged rod (measured 2.1e-11).
SAME_ROD_REL = 1e-10

#: The converged rod's promise (fem1d.FINE_ELEMENT_LENGTH): halving its elements moves each of
#: the first four axial frequencies by less than this.
CONVERGED_ROD_REL = 1e-4

#: Node positions are sums of section lengths in double precision (a few ulp).
NODE_ROUNDING_REL = 1e-12

#: Observed convergence order vs theory (2 for linear rod elements), as skfem's tests do.
ORDER_ABS = 0.2

#: Modal superposition is exact; solve_ivp (DOP853, rtol 1e-10) carries ~1e-8 of the peak.
IVP_REL_PEAK = 1e-6

#: M-orthonormality of eigh's vectors: double-precision round-off on a 15x15 problem.
ORTHO_ABS = 1e-10

# --- studies: convergence, renders, study ---

#: pv.compare_images error vs the stored render: pyvista's own image-cache threshold. Measured
#: here: identical render 0, a changed caption ~130, a changed scale ~4100, a turned view ~5700.
RENDER_REFERENCE_ERROR = 500.0

#: Richardson value vs the analytic frequency when the estimated error is below round-off of
#: the eigen solution (P2 at 1e-8 relative): ARPACK/PARDISO give ω² to ~1e-10.
RICHARDSON_FLOOR_REL = 1e-9

# --- geometry: CAD solid, tet meshes, cache ---

#: Areas and volume of the CAD solid vs A(z): the issue's acceptance bound (0.5 %). The loft
#: stations hold the tip to geometry.solids.TIP_AREA_REL = 0.05 %, so this also has margin.
CAD_AREA_REL = 5e-3

#: The tip loft between stations vs the linear law: the bisection target itself, plus round-off.
TIP_STATION_REL = 5e-4 * (1 + 1e-9)

#: STEP round trip: OCC writes coordinates in full precision; volume differences come from
#: recomputing the B-rep mass properties (~1e-12 seen), 1e-7 leaves room for other OCC builds.
STEP_VOLUME_REL = 1e-7

#: Mesh volume vs CAD volume: the issue's bound at the default size (1 %); our test meshes are
#: coarser (h 5-6 mm) yet measured 0.2-0.35 % for the chisel with both meshers.
MESH_VOLUME_REL = 1e-2

#: gmsh keeps the CAD faces: tagged clamp area = CAD area up to round-off of planar triangles.
GMSH_CLAMP_AREA_REL = 1e-9

#: pytetwild after snapping to z = 0: the end-face rim stays within the envelope (0.23 mm) of
#: the CAD edge; measured -2.3 % .. +0.7 % on the 29.2 mm^2 end face at h = 3-6 mm.
PYTETWILD_CLAMP_AREA_REL = 0.05

#: Regular-tet shape measures computed in double precision.
SHAPE_MEASURE_ABS = 1e-12

#: gmsh clamp region with clamp_length_mm > 0: flat triangles on the tip's ruled (twisted)
#: faces; measured +3.1e-5 of the CAD area at h = 3 and 6 mm.
GMSH_RULED_CLAMP_REL = 2e-4

# --- fem3d: 3D modal analysis, classification, CalculiX and the 1D-vs-3D comparison ---

#: Observed order of P1/P2 tets vs theory (2p for frequencies of a smooth mode), fitted over
#: three refinements as skfem's tests do; the fit also carries round-off of ~1e-10.
FEM3D_ORDER_ABS = 0.2

#: ν = 0 prism: the axial mode is exactly the rod's, so the finest P2 mesh of the rate test
#: (8 cells along z, error ~(kh)^4/1440 ~ 2e-6) must match n c / 2L to this.
FEM3D_EXACT_ROD_REL = 2e-5

#: Rayleigh–Love is first order in (ν k r_p)²: on a 20 x 20 x 100 mm prism its correction
#: (−0.29 %, −1.16 %) matches 3D P2 (−0.30 %, −1.30 %) to 3 % and 11 %; 15 % of the correction.
RAYLEIGH_LOVE_SHARE = 0.15

#: St Venant torsion of a square prism (β = 0.1406, Saint-Venant's series to 4 digits) vs 3D
#: P2 at 5 mm cells: 0.18 % measured, mostly the mesh; 0.5 % bounds it.
TORSION_REL = 5e-3

#: Clamped 10 x 10 x 200 mm prism, first bending vs Euler–Bernoulli: Timoshenko shear and
#: rotary inertia lower it by ~(β r_g)²(1 + E/κG)/2 ≈ 0.15 %, the 3D clamp and P2 mesh raise it
#: (+0.15 % measured); 0.5 % bounds both.
BENDING_EB_REL = 5e-3

#: Fixed–free prism vs (2n−1)c/4L: the clamp blocks the Poisson contraction of the clamped face
#: (stiffer) and lateral inertia softens; measured +0.19 % for mode 1 of the 10 x 12 x 200 mm
#: prism; 0.5 % bounds these explained effects.
CLAMPED_ROD_REL = 5e-3

#: Free–free: six rigid modes at ω² < 1e-6 of the elastic ones (ARPACK/PARDISO round-off of
#: K·rigid ~ 1e-12 relative); the first elastic mode is far above.
RIGID_HZ = 1.0

#: P2 (mass exact, degree 4) vs C3D10 (4-point mass) on the same straight-edged mesh: the mass
#: quadrature differs, measured 4e-7..8e-5 on axial modes of coarse meshes; the issue asks 1e-4.
CALCULIX_REL = 1e-4

#: φᵀMφ = I and φᵀKφ = diag(ω²) from Lanczos at tol=0 on ~10^4 dofs: round-off ~1e-13.
FEM3D_ORTHO_ABS = 1e-9

# --- damping identification ---

#: The time-domain fit's model is exact for a noiseless, unquantised sum of damped modes;
#: least squares (xtol 1e-12) then recovers f and xi to round-off of a 5000-sample residual.
IDENT_EXACT_REL = 1e-7

#: Gaussian interpolation on a 4x padded spectrum: measured bias ~0.002 bins on a sinusoid.
PEAK_BIN_ABS = 0.01

#: Extrema refined by a parabola on ~44 samples/period: the a_i/a_{i+2k} reading of one pure
#: damped mode then carries ~1e-5 relative error in xi.
RATIO_DECREMENT_REL = 1e-3

#: Band-pass estimators (log decrement, Hilbert) on one noiseless mode at xi <= 0.06: the
#: filter's ring-down and the envelope's edge effects leave under 1 % bias (measured 0.8 %).
BANDPASS_XI_REL = 0.02

#: A calibrated xi_std puts the truth within 2 sigma in 95 % of records; over 20 seeded records
#: at least 16 (binomial probability of fewer is ~2 %, and the seeds are fixed).
CALIBRATION_MIN_FRACTION = 0.8

#: Noisy-record checks: |xi - truth| within this many reported xi_std (4 sigma: 6e-5 chance).
SIGMA_BOUND = 4.0

#: Overlay of a record simulated by fem1d itself (noise-free): R^2 = 1 up to the Brent search's
#: shift tolerance of 1e-3 sample.
OVERLAY_R2_MIN = 0.9999

#: CLI smoke check on a stubby (L/a = 10) clamped prism with 10 mm P2 cells: clamp restraint
#: and mesh put mode 1 +0.5 % above c/4L; 1 % still fails a wrong clamp or unit (x1000, x2).
CLI_ROD_REL = 1e-2

# --- certified 3D: graded curved meshes ---

#: Volume of quadratic (isoparametric) tets vs the CAD cylinder: the issue's bound (1e-4).
CURVED_VOLUME_REL = 1e-4

#: Observed rate of the curved volume error vs h: quadratic arcs lose O(h^4) of a circle's
#: area; fitted over h = 4 .. 2 mm with a non-nested mesher, so ±1 around 4.
CURVED_VOLUME_ORDER_ABS = 1.0

#: Block kernels vs skfem.asm on a curved MeshTet2: the same sums in another order (round-off).
KERNEL_CURVED_REL = 1e-12

#: Rerun of the certified path: gmsh on one thread is bit-identical, PARDISO and ARPACK with a
#: fixed start vector repeat to round-off; the issue asks 1e-9.
RERUN_REL = 1e-9

#: Graded vs uniform: the observed order (in h) of the clamped short cylinder's axial mode
#: with ν = 0.3 must exceed the uniform meshes' by this much (measured: see test).
GRADED_ORDER_MARGIN = 0.5

# --- formats: CalculiX export, PVD, UFF ---

#: `chisel export` .inp through ccx vs our P2 on the same h = 6 mm chisel mesh, first 10 modes:
#: measured up to 1.6e-6 (C3D10's 4-point mass vs skfem's exact one); the issue asks 1e-5.
EXPORT_CCX_REL = 1e-5

#: UFF 55/58 write numbers as %13.5e / %20.11e text: 6 significant digits for dataset 55
#: (half an ulp of the last digit is 5e-6 relative), 12 for dataset 58.
UFF55_REL = 5e-6
UFF58_REL = 5e-12

#: identify on the 5 ms paper-replica synth record (40 dB SNR) vs its damped frequencies:
#: measured 4.8e-4 and 3.7e-4 for modes 1 and 2 (noise and the 5 ms length); 4x margin.
UFF_IDENTIFY_REL = 2e-3

#: ∫ρ|u|² over the P1 interpolant of a P2 mass-normalised shape's vertex values, 2x2x12 prism:
#: interpolation error, measured within 1.6 % for the six modes up to the first axial one
#: (it grows with the mode number: 22 % at mode 16); a mm/m mix would give 1e±6.
PVD_MASS_NORM_REL = 0.05

#: The viewer's canvas is "not blank": the prism covers 6.5-15 % of it (measured, both
#: renderers, pixel std 37-65); a blank white canvas gives 0 and std 0.
VIEWER_DRAWN_FRACTION = 0.03
VIEWER_PIXEL_STD = 10.0
#: Mean |RGB difference| after picking another mode or rotating: measured 15-29 here; a
#: redraw of the same picture gives exactly 0.
VIEWER_CHANGED_MEAN = 1.0
# --- design sweeps ---

#: A 1D case on a Dask worker vs in this process: the same code on the same inputs, LAPACK on
#: one thread in both, so only the issue's bound on round-off differences is allowed.
SWEEP_1D_REL = 1e-12

#: A 3D case on a worker vs in this process on the same cached mesh: PARDISO and ARPACK on one
#: thread; the Lanczos iteration stops at its tolerance, so the last digits may differ.
SWEEP_3D_REL = 1e-9

#: An analytic sensitivity index vs SALib's estimate: within twice the reported 95 % half-width
#: (about 4 standard errors; the seeds are fixed, so the check is deterministic).
SALIB_CONF_FACTOR = 2.0
# --- the measurement simulated in 3D ---

#: 3D quarter-bridge strain of the centred uniform cylinder vs the 1D rod's (same pulse, same
#: α, β, modes below the same cutoff), RMS over 2 ms: measured 2.4 % (gmsh and pytetwild,
#: h = 6 mm): lateral inertia and P2 frequency error shift the phases of modes 2–3 by ~1e-3.
GAUGE_3D_VS_1D_RMS = 0.05

#: A centred blow on an axisymmetric solid drives bending only through mesh asymmetry:
#: measured ≤ 0.25 % of the largest axial amplitude at the gauge; an eccentricity of 1 mm gives
#: 20 %, so 1 % separates them.
BENDING_FLOOR_REL = 1e-2

#: Bending at a quarter bridge with a 1 mm eccentric blow: measured 2–20 % of the axial
#: amplitude; the half bridge suppresses each bending mode's amplitude ~300× (mesh asymmetry
#: is what is left), so a factor 30 is the stated claim.
HALF_BRIDGE_SUPPRESSION = 30.0

#: The same in the spectrum, at the bending peak's bin: the half bridge's value there is the
#: skirt of the axial lines (light damping, 40 ms record), measured ≥ 15× below the quarter's.
HALF_BRIDGE_SPECTRUM = 5.0

#: ξ from the log-envelope slope of the band-passed record vs α/(2ω)+βω/2 of that 3D mode:
#: the band-pass's own ring-down and neighbours' leakage bias it by < 1 % at ξ ~ 3e-3.
DECAY_XI_REL = 0.03

#: Modal sum (modes below 100 kHz) vs Newmark average acceleration (dt = 0.2 µs) on the full
#: M, C, K of a coarse prism, after the pulse: the modes above the cutoff that the 20 µs pulse
#: still drives leave 1.3 % of the peak (halving dt changes nothing: truncation, not Newmark).
MODAL_VS_NEWMARK_PEAK = 0.02
# --- geometry: drawing-faithful solid, B-rep slicing, STEP input ---

#: OCC section areas vs the hand formulas: the issue's bound; OCC integrates the exact B-rep
#: faces (seen: 1e-8 on the blade's ruled loft, 1e-15 on the prisms and lenses).
HAND_AREA_REL = 1e-4

#: ∫A dz of the sliced profile vs the B-rep volume: the interpolant is held to 1e-4 at its check
#: slices (slicing.PROFILE_REL) except inside the 0.5 mm end intervals of the groove balls and
#: fillet; measured 4e-6 on the default drawing.
PROFILE_VOLUME_REL = 1e-4

#: STEP round trip of the drawing solid: the issue's bound. OCC writes coordinates in full
#: precision; the principal axis is snapped onto the end faces' normal, so only round-off stays.
ROUND_TRIP_REL = 1e-6

#: Uniform rod of 1 mm linear elements vs (2n-1)c/(4L): twice the leading consistent-mass
#: dispersion (kh)^2/24 of mode 4 at L = 200 mm (1.3e-4).
UNIFORM_ROD_REL = 2.5e-4
# --- identification on records nobody tuned it to ---

#: Close pair 3 % apart at 60 dB: the fit's xi_std there is ~1e-3 relative, so 3 % bounds a
#: resolved pair with room, while a merged pair is off by the other mode's ~40 % weight.
CLOSE_PAIR_XI_REL = 0.03

#: Joint fit of 3 records against one: sqrt(3) fewer std in theory; at least 1.3x smaller
#: leaves room for the records' different noise draws.
JOINT_STD_GAIN = 1.3

#: Unit conversions in the readers are exact multiplications of parsed decimals.
UNIT_REL = 1e-12
# --- reliability ---

#: A 3D step recomputed (after a damaged entry or a kill) differs from the first run in the
#: last bits (ARPACK's start vector, MKL threads): 4e-16 in f, 1e-13 after the Richardson
#: differences (measured); 1e-9 is far below any change a flipped byte makes to a result.
RECOMPUTED_REL = 1e-9
RECOMPUTED_ABS = 1e-12  #: the same, for values that are zero (errors of the finest level)
#: S(f)/S̄ of an MA(1) noise (ρ₁ = 0.4) from 20000 residual samples: ρ₁'s sampling error is
#: 1/√N = 0.007, i.e. 0.014 in S(f)/S̄; 0.05 is 3.5 of those.
NOISE_COLOUR_ABS = 0.05
# --- fast 1D rod ---

#: The banded (tridiagonal, Rayleigh-quotient) eigenvalues of a 240-element uniform rod against
#: the closed form of its discrete spectrum: 6e-16 measured; 1e-13 leaves rounding room only.
BANDED_EXACT_REL = 1e-13
#: Dense ``eigh`` of the ~230-DOF converged rod is off by up to 2e-11 in ω² (measured against a
#: 50-digit Sturm bisection, where the banded path is within 6e-16); the two paths agree to it.
BANDED_VS_DENSE_REL = 1e-10
#: The ν = 0 cylinder's certified bar must be a real bound: below 0.1 % of f (P2 on three
#: graded levels h = 8, 5.7, 4 mm gives ~1e-5; 0.1 % is the study's coarsest useful bar).
CERTIFIED_EXACT_BAR_REL = 1e-3
#: C3D10 vs our P2 on the same curved mesh, now that curved faces are sized by radius (arcs of
#: h/5.7 rad per element, so more curved tets): measured 3.1e-4 at h = 4 mm (6.2e-4 at 6 mm),
#: C3D10's 4-point rule being inexact on curved tets; it falls with h.
CALCULIX_CURVED_SIZED_REL = 5e-4
#: Singular-edge sample points of a STEP solid against its parametric solid (pairwise distances,
#: so the frame drops out) [mm]: 1e-12 measured (STEP write/read and read_cad's rotation);
#: 1e-9 is round-off, far below the 0.5 mm sample spacing a misplaced edge would show.
STEP_SINGULAR_POINT_MM = 1e-9

#: A strain read in a wrong unit is off by 1e3 or more; the prepared record's peak is the file's
#: less the DC offset removed (measured 1e-5 relative on the 50 dB two-mode record).
STRAIN_UNIT_PEAK_REL = 1e-2

#: identify on the 5 ms two-mode synth record (50 dB) read from a lab's CSV: f_n off by 1.6e-6
#: and 1.4e-4 (noise and the 5 ms length); over 10x margin.
LAB_CSV_FN_REL = 2e-3

# --- the informed rod (fem1d/informed.py, fem3d/junction.py) ---

#: OCC's area and polar moment of a planar section (BRepGProp on the exact face): integration
#: round-off (measured 0 on a rectangle, 3e-14 on a circle).
OCC_SECTION_REL = 1e-9

#: (1 − c/c₀) of the exact Pochhammer–Chree branch over its first-order term ν²π²(a/Λ)² at
#: ka = 0.05: the next term is O((ka)²) smaller (measured 1 + 4.0e-4; 1 + 1.6e-3 at ka = 0.1).
PC_FIRST_ORDER_REL = 1e-3

#: Slope of log|c_Love − c_PC| against log(ka) over ka = 0.2, 0.1, 0.05: Love is exact to
#: first order, so 4; the fit is over three points of a smooth curve (measured 4.00).
LOVE_PC_SLOPE_ABS = 0.1

#: Informed over plain rod, both 400 linear elements, against (1 + ν²k²J/A)^(−1/2): the
#: discretisation moves the mode's wavenumber by O((kh)²) in both rods (measured 1.1e-7).
LOVE_FE_REL = 1e-6

#: K⁻¹ of a 200-element rod at its free end against the sum of the element flexibilities:
#: round-off of a dense solve of condition 1.1e5 (measured 3e-13).
STATIC_COMPLIANCE_REL = 1e-10

#: A step's compliance spread by the static ū − u₁, or lumped in the two elements at the
#: jump: frequencies of a 2 m rod (kd ≤ 0.08; measured 6.5e-6 on mode 4; 2.6e-5 on 1 m,
#: 5.4e-4 on 0.2 m).
SPREAD_LUMPED_REL = 1e-4

#: Their largest difference on a 1 m over a 2 m rod: 4 for a difference ∝ k² (measured 3.91).
LONG_WAVE_RATIO_ABS = 0.3

#: Extra flexibility accumulated below MARGIN_DIAMETERS diameters from a step, over the
#: step's total: the slowest end-mode of a cylinder decays as exp(−5.4 z/d), 3e-4 at 1.5 d
#: (measured 1.1e-4).
MARGIN_DECAY_REL = 5e-4

#: Axisymmetric compliances (a step, a clamped cylinder): the production solve against the
#: independent tensor-mesh P4 work at 16 cells, and the latter at 12 against 16 cells
#: (measured 4e-5 and 8e-5 for the step, 2e-7 and 3e-6 for the clamp).
COMPLIANCE_REFERENCE_REL = 2e-4

#: The production axisymmetric solve against itself twice finer, and a clamped cylinder 1.5
#: and 3 diameters long: the end-mode decays by 3e-4 over 1.5 diameters (measured 6e-6, 7e-8).
COMPLIANCE_MESH_REL = 1e-4

#: A sliding prism under end traction is in uniform stress, which P2 holds exactly: its extra
#: flexibility is round-off of the solve (measured 5e-16 of ∫dz/EA). (A curved cylinder's is
#: its mesh's area error, 6e-5 at h = 3 mm on r = 4 mm.)
UNIFORM_STRESS_REL = 1e-8

#: The 3D slab solve of a step on coarse test meshes (h = 1.5 mm = 0.6 r, grading over
#: R = 4 mm) against the axisymmetric value: P2's energy below the exact one (measured −4.2 %;
#: −9.5 % at h = 2 mm).
SOLID_COARSE_REL = 0.06

#: Love's term on the sliced rod of the uniform cylinder (1 mm elements) against
#: (1 + ν²k²J/A)^(−1/2): the discretisation moves k by O((kh)²) in both rods, OCC's J/A of a
#: circle is exact to round-off.
LOVE_SLICED_REL = 1e-5

#: ``calibrate --rod informed`` of one length to one target: the informed rod solved again on
#: the fitted chisel against the target; the fixed point stops when the length moves by less
#: than xtol = 1e-4, and f ~ 1/L, so the target is met to about that.
CALIBRATED_INFORMED_REL = 2e-4
# --- damping: numpy replacements of scipy.signal ---

#: FFT band-pass vs scipy's sosfiltfilt of the same Butterworth design, relative to the output's
#: peak: 1e-14 to 3e-13 measured (round-off of the two recursions and of FFTs; the FFT grid's
#: wrap is below filters.IMPULSE_TAIL), 2e-9 for a 600 Hz, ±2 % band on 100 samples (the
#: recursion's round-off on poles 1e-4 from the unit circle).
BAND_PASS_VS_SCIPY_REL = 1e-8

#: our Levenberg–Marquardt vs scipy's MINPACK lmder on the same problem, relative to x: the
#: iterates agree to round-off (1e-11 measured), the stopping tests then fire on the same step
LM_VS_SCIPY_REL = 1e-9

#: a PARDISO LDLᵀ solve of a well-conditioned 60x60 system (condition ~1e2) against a dense
#: LAPACK solve: both backward stable, so they agree to a few hundred ulps
FACTOR_SOLVE_REL = 1e-12
