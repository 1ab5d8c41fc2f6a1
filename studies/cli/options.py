"""The options every command shares, and how argparse values become options dataclasses.

Options are declared once, in the study layer's options dataclasses: an argparse option has
``default=None`` and its help shows the dataclass default (:func:`default_of`), and
:func:`options_from` builds the dataclass from the options given, so the dataclass validates
them and supplies every default. The shared groups: the solid source (:func:`source_from`),
the memory bound, the damping law, the certified 3D sequence and the informed rod's regions.
"""

from __future__ import annotations

import argparse
import inspect
import re
from collections.abc import Callable
from dataclasses import MISSING, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from chisel.geometry import ChiselParams
    from chisel.geometry.source import SolidSource
    from chisel.studies.convergence.certified import CertifyOptions
    from chisel.studies.damping_law import DampingLawOptions
    from chisel.studies.informed import InformedOptions

T = TypeVar("T")


def default_of(cls: type, name: str) -> Any:
    """The default of field ``name`` of dataclass ``cls`` (for help texts)."""
    field = next(f for f in fields(cls) if f.name == name)
    if field.default is not MISSING:
        return field.default
    if field.default_factory is not MISSING:
        return field.default_factory()
    raise ValueError(f"{cls.__name__}.{name} has no default")


def default_arg(func: Callable[..., Any], name: str) -> Any:
    """The default of keyword ``name`` of ``func`` (for help texts)."""
    return inspect.signature(func).parameters[name].default


def options_from(cls: Callable[..., T], args: argparse.Namespace, names: dict[str, str],
                 **fixed: Any) -> T:
    """``cls(**fixed, field=args.attr ...)`` for each ``field: attr`` of ``names`` given (not None).

    Sequences become tuples (the dataclasses are frozen and hashable). A ``ValueError`` from
    the dataclass's validation names the command-line option (``--n-axial``), not the field.
    """
    given = {field: getattr(args, attr) for field, attr in names.items()
             if getattr(args, attr, None) is not None}
    given = {k: tuple(v) if isinstance(v, list) else v for k, v in given.items()}
    try:
        return cls(**fixed, **given)
    except ValueError as err:
        message = str(err)
        for field, attr in names.items():
            message = re.sub(rf"(?<![\w-]){field}\b", "--" + attr.replace("_", "-"), message)
        raise ValueError(message) from err


def add_source_options(parser: argparse.ArgumentParser, *, kind: bool = False,
                       default_kind: str | None = None) -> None:
    """The options that build the command's solid source: ``--cad`` and its frame options,
    and with ``kind`` the parametric ``--kind`` (its default named in the help:
    ``default_kind``, else the drawing)."""
    from chisel.geometry.solids import DEFAULT_KIND, KINDS
    from chisel.geometry.step import AXES, CLAMP_ENDS, UNITS

    if kind:
        parser.add_argument("--kind", default=None,
                            help=f"the parametric solid: {', '.join(KINDS)} (default "
                                 f"{default_kind or DEFAULT_KIND})")
    g = parser.add_argument_group("a chisel from STEP")
    g.add_argument("--cad", type=Path, metavar="FILE.step",
                   help="use the solid of this STEP file instead of the parametric chisel")
    g.add_argument("--cad-units", choices=UNITS, default=None,
                   help="length unit of a STEP file that names none (default mm)")
    g.add_argument("--axis", choices=AXES, default=None,
                   help="chisel axis of --cad (default: principal axis of least inertia)")
    g.add_argument("--clamp-end", choices=CLAMP_ENDS, default=None,
                   help="clamp the end face of smaller (min, default) or larger area")


def source_from(args: argparse.Namespace, params: ChiselParams) -> SolidSource:
    """The solid source the options name (checked before any work): the STEP file of
    ``--cad`` in its frame, else the parametric solid ``--kind`` (default: the drawing)."""
    from chisel.geometry.solids import DEFAULT_KIND
    from chisel.geometry.source import parametric_source, step_source

    frame = {"units": args.cad_units, "axis": args.axis, "clamp_end": args.clamp_end}
    kind = getattr(args, "kind", None)
    if args.cad is None:
        if any(v is not None for v in frame.values()):
            raise ValueError("--cad-units, --axis and --clamp-end need --cad FILE.step")
        return parametric_source(params, kind or DEFAULT_KIND, cache_dir=mesh_cache(args))
    if kind is not None:
        raise ValueError("--kind names a parametric solid: it cannot be combined with --cad")
    return step_source(args.cad, params, units=frame["units"], axis=frame["axis"] or "principal",
                       clamp_end=frame["clamp_end"] or "min", cache_dir=mesh_cache(args))


def add_memory_option(parser: argparse.ArgumentParser) -> None:
    """``--max-memory-gb`` (the same option, help and default everywhere)."""
    from chisel.studies.memory import AVAILABLE_FRACTION

    parser.add_argument(
        "--max-memory-gb", type=float, default=None, metavar="GB",
        help=f"refuse work estimated above this memory [GB] (default {AVAILABLE_FRACTION:g} "
             "x the machine's available memory)")


def add_damping_options(parser: argparse.ArgumentParser) -> None:
    """``--xi``, ``--alpha``, ``--beta`` and ``--damping`` (default: the paper's eq. 5.4)."""
    g = parser.add_argument_group("damping (default: the paper's eq. 5.4 alpha, beta)")
    g.add_argument("--xi", type=float, help="damping ratio at the model's first two axial "
                                            "modes (eq. 1.2)")
    g.add_argument("--alpha", type=float, help="Rayleigh alpha [1/s] (with --beta)")
    g.add_argument("--beta", type=float, help="Rayleigh beta [s] (with --alpha)")
    g.add_argument("--damping", type=Path, metavar="FILE.json", dest="damping_file",
                   help="the rayleigh block of `chisel identify --json` output")


def damping_options(args: argparse.Namespace) -> DampingLawOptions:
    """The :class:`DampingLawOptions` of parsed arguments (raises ValueError on bad input)."""
    from chisel.studies.damping_law import DampingLawOptions

    return DampingLawOptions(xi=args.xi, alpha=args.alpha, beta=args.beta,
                             damping_file=args.damping_file)


#: the command-line options of the certified sequence (their CertifyOptions field names)
CERTIFY_OPTIONS = ("rtol", "h0_mm", "max_levels", "symmetry")


def add_certify_options(parser: argparse.ArgumentParser) -> None:
    """``--rtol``, ``--h0-mm``, ``--max-levels`` and ``--symmetry`` of the certified 3D
    sequence."""
    from chisel.studies.convergence.certified import CertifyOptions

    d = CertifyOptions()
    g = parser.add_argument_group("certified 3D values (graded curved P2 levels)")
    g.add_argument("--rtol", type=float, default=None,
                   help="refine until every axial frequency's estimated relative error is "
                        "below RTOL")
    g.add_argument("--h0-mm", type=float, default=None,
                   help=f"size of the coarsest level (default {d.h0_mm:g} mm; each level "
                        "divides it by sqrt(2))")
    g.add_argument("--max-levels", type=int, default=None,
                   help=f"most levels (default {d.max_levels})")
    g.add_argument("--symmetry", action="store_const", const=True, default=None,
                   help="solve the levels on the solid's part beyond its mirror planes "
                        "x = 0, y = 0 (a quarter of a parametric chisel; a STEP solid's planes "
                        "are found on its B-rep), the finest level again whole")


def certify_options(args: argparse.Namespace, *, rtol: float, n_axial: int,
                    max_memory_gb: float) -> CertifyOptions:
    """The :class:`CertifyOptions` of the command line at ``rtol`` (unset options keep their
    defaults); a ``ValueError`` names the option."""
    from chisel.studies.convergence.certified import CertifyOptions

    return options_from(CertifyOptions, args,
                        {name: name for name in CERTIFY_OPTIONS if name != "rtol"},
                        rtol=rtol, n_axial=n_axial, max_memory_gb=max_memory_gb)


def refuse_certify_options(args: argparse.Namespace, why: str) -> None:
    """Raise ``ValueError`` if a certified-sequence option was given where nothing is
    certified (``why``), instead of ignoring it."""
    given = [f"--{n.replace('_', '-')}" for n in CERTIFY_OPTIONS
             if getattr(args, n, None) is not None]
    if given:
        raise ValueError(f"{', '.join(given)} shape the certified 3D sequence: {why}")


def add_mesh_cache_option(parser: argparse.ArgumentParser) -> None:
    """``--mesh-cache`` (the same option, help and default everywhere)."""
    parser.add_argument("--mesh-cache", type=Path, default=None, metavar="DIR",
                        help="mesh cache directory (default $CHISEL_CACHE, else "
                             "$XDG_CACHE_HOME/chisel, else ~/.cache/chisel)")


def mesh_cache(args: argparse.Namespace) -> str | None:
    """The ``--mesh-cache`` given, as the options dataclasses take it (None: the default, also
    for a command without the option)."""
    given = getattr(args, "mesh_cache", None)
    return None if given is None else str(given)


def add_solid_command_options(parser: argparse.ArgumentParser, *, certify: bool = False,
                              damping: bool = False, default_kind: str | None = None) -> None:
    """The groups of a command on a solid: its source (``--kind``, ``--cad``...), the memory
    bound, the mesh cache, and if asked the certified sequence's and the damping law's
    options."""
    if certify:
        add_certify_options(parser)
    if damping:
        add_damping_options(parser)
    add_memory_option(parser)
    add_mesh_cache_option(parser)
    add_source_options(parser, kind=True, default_kind=default_kind)


def add_informed_options(parser: argparse.ArgumentParser, *, optional: bool = False) -> None:
    """``--region-h-mm``: the slab mesh of the informed rod's non-round regions; with
    ``optional``, ``--no-informed`` too."""
    from chisel.studies.informed import SOLID_H_RANGE_MM, InformedOptions

    lo, hi = SOLID_H_RANGE_MM
    g = parser.add_argument_group("the informed rod (regions solved statically, cached)")
    if optional:
        g.add_argument("--no-informed", action="store_true",
                       help="skip the informed rod (its regions' static solves, cached)")
    g.add_argument("--region-h-mm", type=float, default=None, metavar="MM",
                   help="graded curved P2 mesh size of a non-round region's slab (default "
                        f"{default_of(InformedOptions, 'solid_h_mm'):g} mm, in [{lo:g}, "
                        f"{hi:g}])")


def informed_options(args: argparse.Namespace) -> InformedOptions:
    """The :class:`InformedOptions` of the command line (a ``ValueError`` names the option)."""
    from chisel.studies.informed import InformedOptions

    return options_from(InformedOptions, args, {"solid_h_mm": "region_h_mm"})


def optional_informed_options(args: argparse.Namespace, default: InformedOptions
                              ) -> InformedOptions | None:
    """The informed rod's options of a command with ``--no-informed`` (None: skipped),
    ``default`` where ``--region-h-mm`` is not given."""
    if args.no_informed:
        if args.region_h_mm is not None:
            raise ValueError("--region-h-mm sizes the informed rod's regions: it cannot be "
                             "combined with --no-informed")
        return None
    return default if args.region_h_mm is None else informed_options(args)
