"""Files uploaded to the later screens (a tire file, a road file, saved results): decoded in memory, bounded.

An upload arrives as a data URL (base64) with a file name the browser gives.
:func:`decoded` checks both before anything reads the content: the name is
cut to its last part (the client's folders are never used), its suffix must
be one the screen reads, and the content must decode and fit the screen's
size. Nothing is written anywhere; each screen then parses the bytes with the
readers of :mod:`vdlab.io` (:func:`text` decodes UTF-8 as those readers do).
"""

from __future__ import annotations

import base64
import binascii
import codecs
from pathlib import PurePosixPath

from vdlab.app import limits
from vdlab.errors import InputError, Problem
from vdlab.io.input_files import decode_utf8


def _size(n: int) -> str:
    return f"{n / 2**20:g} MB" if n >= 2**20 else f"{n // 1024} kB"


def file_name(filename, default: str) -> str:
    """The last part of the name the browser gave (never a path), at most 120 characters."""
    text = limits.text_value("filename", filename or default, 200).replace("\\", "/")
    name = PurePosixPath(text).name or default
    return "".join(c for c in name if c.isprintable())[:120] or default


def decoded(contents, filename, what: str, suffixes: tuple[str, ...], max_bytes: int = limits.MAX_UPLOAD_BYTES,
            field: str = "upload") -> tuple[str, bytes]:
    """``(name, bytes)`` of an upload, or :class:`InputError` at ``field`` saying what is wrong."""
    name = file_name(filename, f"upload{suffixes[0]}")
    if not name.lower().endswith(suffixes):
        raise InputError([Problem(field, f"got a file named {name!r}, expected a {what} ("
                                  f"{' or '.join(suffixes)})", name)])
    max_chars = 4 * max_bytes // 3 + 1_000
    try:
        text = limits.text_value(field, contents, max_chars)
        header, data = text.split(",", 1)
        raw = base64.b64decode(data, validate=True)
    except InputError:
        raise InputError([Problem(field, f"the {what} {name!r} is larger than {_size(max_bytes)}, the most "
                                  "this screen reads", name)]) from None
    except (ValueError, binascii.Error):
        raise InputError([Problem(field, f"the upload of {name!r} could not be read (expected a file as the "
                                  "browser sends it)", name)]) from None
    if not header.startswith("data:") or len(raw) > max_bytes:
        raise InputError([Problem(field, f"the {what} {name!r} has {len(raw)} bytes, at most {max_bytes}", name)])
    return name, raw


def text_problem(raw: bytes, what: str) -> str | None:
    """Why ``raw`` is not the text a reader could parse (UTF-16, or binary: a NUL byte early on), or None."""
    if raw.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        return f"the file is UTF-16 text; a {what} is UTF-8 text: save it as UTF-8"
    if b"\x00" in raw[:8192]:
        return f"the file is binary, not text: a {what} is text"
    return None


def text(raw: bytes, what: str, name: str, field: str = "upload") -> str:
    """UTF-8 text of an upload (a byte-order mark dropped), or :class:`InputError` naming the line."""
    return decode_utf8(raw, what, name, where=field)
