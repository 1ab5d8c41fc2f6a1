"""The user's damping law: ``--xi``, ``--alpha/--beta`` or ``--damping FILE.json``.

One options dataclass (:class:`DampingLawOptions`) and one resolver (:func:`resolve_damping`)
that turns the options into Rayleigh coefficients with a statement of where they came from:

* ``--xi XI``: eq. 1.2 at the model's first two axial ω (the 1D rod's or the 3D solid's);
* ``--alpha A --beta B``: given;
* ``--damping FILE.json``: the ``rayleigh`` block that ``chisel identify --json`` writes
  (``alpha`` [1/s], ``beta`` [s]): one record's, or with several records the joint fit's
  (``joint.rayleigh``), else the only record's that has one;
* nothing: the paper's eq. 5.4 values, ``PAPER["measured"]`` α, β.

Every JSON that applies damping carries :meth:`DampingLaw.to_dict`: ``law``, ``source``,
``alpha_per_s``, ``beta_s`` (and ``xi`` with the two ω of eq. 1.2 for ``--xi``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from chisel.damping import RayleighCoefficients, rayleigh_coefficients
from chisel.studies.paper import PAPER


class Law(StrEnum):
    """Where α, β come from."""

    PAPER = "paper"
    XI = "xi"
    ALPHA_BETA = "alpha_beta"
    FILE = "file"


@dataclass(frozen=True, kw_only=True)
class DampingLawOptions:
    """The damping options as typed (None: not given)."""

    xi: float | None = None  #: one damping ratio at the model's first two modes [-]
    alpha: float | None = None  #: Rayleigh α [1/s]
    beta: float | None = None  #: Rayleigh β [s]
    damping_file: Path | None = None  #: ``chisel identify --json`` output

    def __post_init__(self) -> None:
        given = [self.xi is not None, self.alpha is not None or self.beta is not None,
                 self.damping_file is not None]
        if sum(given) > 1:
            raise ValueError("give one damping law: --xi, --alpha/--beta or --damping")
        if (self.alpha is None) != (self.beta is None):
            raise ValueError("--alpha needs --beta (Rayleigh C = alpha M + beta K)")
        if self.alpha is not None and not (self.alpha >= 0 and self.beta >= 0):
            raise ValueError(f"--alpha and --beta must be >= 0, got {self.alpha}, {self.beta}")
        if self.xi is not None and not 0.0 <= self.xi < 1.0:
            raise ValueError(f"--xi must be in [0, 1), got {self.xi}")
        if self.damping_file is not None:
            read_damping_file(self.damping_file)  # bad files fail before any solve

    @property
    def law(self) -> Law:
        """Which law the options select."""
        if self.xi is not None:
            return Law.XI
        if self.alpha is not None:
            return Law.ALPHA_BETA
        return Law.FILE if self.damping_file is not None else Law.PAPER


@dataclass(frozen=True, kw_only=True)
class DampingLaw:
    """Rayleigh coefficients and where they came from."""

    coefficients: RayleighCoefficients  #: α [1/s], β [s]
    law: Law  #: which option gave them
    source: str  #: human-readable origin (paper equation, file, model frequencies)
    xi: float | None = None  #: ξ of eq. 1.2 (law ``xi``)
    omegas: tuple[float, float] | None = None  #: ω1, ω2 of eq. 1.2 [rad/s] (law ``xi``)

    def to_dict(self) -> dict[str, Any]:
        """The ``damping`` object of every JSON that applies damping."""
        out: dict[str, Any] = {"law": str(self.law), "source": self.source,
                               "alpha_per_s": self.coefficients.alpha,
                               "beta_s": self.coefficients.beta}
        if self.xi is not None and self.omegas is not None:
            out.update(xi=self.xi, omega1_rad_s=self.omegas[0], omega2_rad_s=self.omegas[1])
        return out


def _rayleigh_block(path: Path) -> dict[str, Any]:
    """The one ``rayleigh`` block of an identify JSON file."""
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"--damping {path}: cannot read JSON ({err})") from err
    if isinstance(data, dict) and "records" in data:
        joint = data.get("joint")
        if isinstance(joint, dict) and isinstance(joint.get("rayleigh"), dict):
            return joint["rayleigh"]  # several files: their joint fit
        blocks = [r.get("rayleigh") for r in data["records"] if r.get("rayleigh")]
        if len(blocks) != 1:
            raise ValueError(f"--damping {path}: {len(blocks)} records carry a rayleigh block; "
                             "give the identify output of one record")
        return blocks[0]
    block = data.get("rayleigh") if isinstance(data, dict) else None
    if not isinstance(block, dict):
        raise ValueError(f"--damping {path}: no 'rayleigh' block (write one with "
                         "`chisel identify --modes 2 --json FILE > out.json`)")
    return block


def read_damping_file(path: Path) -> RayleighCoefficients:
    """α, β from the ``rayleigh`` block of ``chisel identify --json`` output."""
    block = _rayleigh_block(Path(path))
    alpha = block.get("alpha_per_s", block.get("alpha"))
    beta = block.get("beta_s", block.get("beta"))
    ok = all(isinstance(v, int | float) and math.isfinite(v) and v >= 0 for v in (alpha, beta))
    if not ok:
        raise ValueError(f"--damping {path}: rayleigh alpha, beta must be finite numbers "
                         f">= 0, got {alpha!r}, {beta!r}")
    return RayleighCoefficients(float(alpha), float(beta))


def paper_law() -> DampingLaw:
    """The paper's eq. 5.4 α, β (``PAPER["measured"]``)."""
    pm = PAPER["measured"]
    return DampingLaw(coefficients=RayleighCoefficients(pm["alpha"], pm["beta"]),
                      law=Law.PAPER, source="paper eq. 5.4 (xi = 0.06 at w1* = "
                      f"{pm['omega1']:.0f}, w2* = {pm['omega2']:.0f} rad/s)")


def resolve_damping(options: DampingLawOptions,
                    model_omegas: Callable[[], tuple[float, float]]) -> DampingLaw:
    """The :class:`DampingLaw` of ``options``; ``model_omegas()`` gives ω1, ω2 for ``--xi``."""
    law = options.law
    if law is Law.XI:
        w1, w2 = model_omegas()
        return DampingLaw(coefficients=rayleigh_coefficients(options.xi, w1, w2), law=law,
                          source="eq. 1.2 at the model's first two axial modes",
                          xi=options.xi, omegas=(w1, w2))
    if law is Law.ALPHA_BETA:
        return DampingLaw(coefficients=RayleighCoefficients(options.alpha, options.beta),
                          law=law, source="given (--alpha, --beta)")
    if law is Law.FILE:
        return DampingLaw(coefficients=read_damping_file(options.damping_file), law=law,
                          source=f"chisel identify rayleigh block in {options.damping_file}")
    return paper_law()
