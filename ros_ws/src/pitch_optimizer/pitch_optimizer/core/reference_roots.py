"""Where a request may point the optimizer: the reference roots.

A SolveCase request may name a ``reference_file``. Any client on the DDS domain may send one,
so the optimizer reads it only if the path, resolved (``..`` and every symlink followed), lies
under one of its reference roots: the node parameter ``reference_roots``, whose entry "" (its
default, ``[""]``) stands for this package's data directory and ``$PITCH_DATA`` if set
(:func:`reference_roots`). Anything else is refused before a byte of
it is read; the refusal names the roots, the path as the request gave it, and nothing of the
host's files. The operator's own ``reference_file`` parameter is not confined: the operator
owns the host (docs/security.md).
"""
from __future__ import annotations

import os
import pathlib
from collections.abc import Sequence

from pitch_model.core.share import package_data_file
from .cases import RequestError

PITCH_DATA = "PITCH_DATA"   # environment variable: a team's directory of reference files


def default_reference_roots() -> list[str]:
    """This package's data directory (installed share or source tree) and ``$PITCH_DATA`` if set."""
    roots = [str(package_data_file("pitch_optimizer", "cases.yaml", __file__).parent)]
    if os.environ.get(PITCH_DATA):
        roots.append(os.environ[PITCH_DATA])
    return roots


def reference_roots(entries: Sequence[str]) -> list[str]:
    """The directories of the ``reference_roots`` parameter: each "" replaced by the defaults."""
    return [root for entry in entries for root in (default_reference_roots() if entry == "" else [entry])]


def confined(path: str, roots: Sequence[str]) -> pathlib.Path:
    """``path`` resolved, if it lies under one of ``roots`` (each resolved too; ``~`` is not
    expanded: a request names a path, not a user); else :class:`RequestError`."""
    resolved = pathlib.Path(path).resolve()
    allowed = [pathlib.Path(root).resolve() for root in roots]
    if not any(resolved.is_relative_to(root) for root in allowed):
        raise RequestError(f"reference_file {path!r} is not under the allowed reference roots "
                           f"{[str(root) for root in allowed]}")
    return resolved
