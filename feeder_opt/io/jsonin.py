"""Reading a JSON input file (a part, a saved design) with one-line errors that name the file."""

from __future__ import annotations

import json

from ..errors import ModelFormatError

__all__ = ["read_json_file", "json_type_name"]


def json_type_name(x) -> str:
    """What an error message calls the decoded JSON value ``x``: ``list``, ``object``, ``str``, ``null``, ...

    >>> json_type_name({}), json_type_name(None), json_type_name(1.5)
    ('object', 'null', 'float')
    """
    return {list: "list", dict: "object", str: "str", bool: "bool", type(None): "null"}.get(type(x), type(x).__name__)


def read_json_file(label: str, what: str):
    """The parsed JSON of the UTF-8 file ``label``.

    Parameters
    ----------
    label : str
        The path, also used to name the file in errors.
    what : str
        What the file should be, for the directory error (``"a part file"``).

    Raises
    ------
    ModelFormatError
        Missing, a directory, unreadable, not UTF-8, empty, or not valid JSON.

    Examples
    --------
    >>> read_json_file("nowhere.json", "a part file")
    Traceback (most recent call last):
    ...
    feeder_opt.errors.ModelFormatError: nowhere.json: no such file
    """
    try:
        with open(label, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise ModelFormatError(f"{label}: no such file") from None
    except IsADirectoryError:
        raise ModelFormatError(f"{label}: is a directory, not {what}") from None
    except UnicodeDecodeError:
        raise ModelFormatError(f"{label}: not a UTF-8 text file") from None
    except OSError as e:
        raise ModelFormatError(f"{label}: cannot read ({e.strerror})") from None
    if not text.strip():
        raise ModelFormatError(f"{label}: empty file")
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ModelFormatError(f"{label}: not valid JSON (line {e.lineno} column {e.colno}: {e.msg})") from None
    except RecursionError:
        raise ModelFormatError(f"{label}: not valid JSON (nested too deeply)") from None
