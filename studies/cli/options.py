"""One module per ``chisel`` subcommand group; each exposes ``register(subparsers, common)``.

Options are declared once, in the study layer's options dataclasses: an argparse option has
``default=None`` and its help shows the dataclass default (:func:`default_of`), and
:func:`options_from` builds the dataclass from the options given, so the dataclass validates
them and supplies every default.
"""

from __future__ import annotations

import argparse
import inspect
import re
from collections.abc import Callable
from dataclasses import MISSING, fields
from typing import Any, TypeVar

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
