"""Bounds on the strings of a request: any client on the DDS domain may send one.

A name (a frame, joint, muscle, pitch id, formulation) has at most :data:`MAX_NAME_LENGTH`
characters, a list of names at most :data:`MAX_NAMES` entries, a path at most
:data:`MAX_PATH_LENGTH` characters. A longer one is refused by its field and its length, never
echoed: an answer or a log line on ``/rosout`` does not carry back what a client sent (docs/security.md).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

MAX_NAME_LENGTH = 128     # characters of one name: the model's longest frame or muscle name is under 40
MAX_NAMES = 1024          # names in one list (frames, joints, muscles of a query)
MAX_PATH_LENGTH = 4096    # characters of a path: PATH_MAX of Linux (<linux/limits.h>)


class RequestStringError(ValueError):
    """A request string or list over its bound, or a path with a NUL; the message names the field, not the value."""


def check_lengths(names: Mapping[str, str | Sequence[str]] = {}, paths: Mapping[str, str] = {}) -> None:
    """Raise :class:`RequestStringError` for the first field over its bound. ``names``: field ->
    a name or a list of names; ``paths``: field -> a path (a NUL character is refused too)."""
    for field, value in names.items():
        values = [value] if isinstance(value, str) else list(value)
        if len(values) > MAX_NAMES:
            raise RequestStringError(f"{field} lists {len(values)} names; at most {MAX_NAMES}")
        longest = max((len(v) for v in values), default=0)
        if longest > MAX_NAME_LENGTH:
            raise RequestStringError(f"{field} has a name of {longest} characters; at most {MAX_NAME_LENGTH}")
    for field, value in paths.items():
        if len(value) > MAX_PATH_LENGTH:
            raise RequestStringError(f"{field} has {len(value)} characters; at most {MAX_PATH_LENGTH}")
        if "\0" in value:
            raise RequestStringError(f"{field} holds a NUL character: not a path")
