"""What the text readers share: decoding, line splitting, strict numbers, the parse error.

Decoding. A UTF-8 byte-order mark is skipped (Windows tools write one; read as text it would
make the first line unreadable); UTF-16 and UTF-32 files with a byte-order mark are decoded;
UTF-16 without one (NUL bytes every other byte) and other NUL bytes are refused. Bytes that
are not UTF-8 are replaced by U+FFFD, which can only pass in comments and names: every number
is parsed strictly (below), so a damaged digit is an error, never another number.

Lines end with ``\\n``, ``\\r\\n`` or a lone ``\\r`` (and nothing else: Python's
``str.splitlines`` would also split on form feeds and other control characters). Tokens are
separated by spaces and tabs only; any other control character outside a comment is an error.

Numbers. ``float()`` and ``int()`` accept more than a mesh file means: Unicode digits
(``'١٢'``), underscores (``'1_0'`` is 10) and surrounding whitespace. :func:`number` and
:func:`integer` take ASCII only, and integers must fit in 63 bits (a face index such as
99999999999999999999 is an error here, not an ``OverflowError`` later).
"""

from __future__ import annotations

import codecs
import contextlib
import re

#: Integers beyond this magnitude cannot be a vertex index or an element count.
MAX_INDEX = 2**62

_LINE_END = re.compile(r"\r\n|\r|\n")
_SPACE = re.compile(r"[ \t]+")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


class ParseError(Exception):
    """A reader found malformed content (the message names the line, never the file)."""


def decode(raw: bytes) -> str:
    """Bytes of a text mesh file → text, honouring a byte-order mark (see the module doc)."""
    for bom, codec in ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
                       (codecs.BOM_UTF16_LE, "utf-16"), (codecs.BOM_UTF16_BE, "utf-16")):
        if raw.startswith(bom):
            try:
                return raw.decode(codec)
            except UnicodeDecodeError as exc:
                raise ParseError(f"not valid {codec.upper()} text after its byte-order mark "
                                 f"(byte {exc.start}: {exc.reason}; truncated file?)") from None
    if raw.startswith(codecs.BOM_UTF8):
        raw = raw[len(codecs.BOM_UTF8):]
    if b"\0" in raw:
        head = raw[:400]
        if len(head) >= 4 and (head[1::2].count(0) > 0.9 * len(head[1::2])
                               or head[0::2].count(0) > 0.9 * len(head[0::2])):
            raise ParseError("UTF-16 text without a byte-order mark: save the file as UTF-8 "
                             "(or UTF-16 with a byte-order mark)")
        raise ParseError(f"binary content (NUL bytes, first at byte {raw.index(0)}) in a "
                         "text file")
    return raw.decode("utf-8", errors="replace")


def lines(text: str, comment: str | None = "#") -> list[tuple[int, list[str]]]:
    """Numbered token lists of the lines that carry data (comments and blank lines dropped).

    Raises :class:`ParseError` for a control character outside a comment.
    """
    out = []
    for number, line in enumerate(_LINE_END.split(text), start=1):
        out_line = tokens(line, number, comment)
        if out_line:
            out.append((number, out_line))
    return out


def tokens(line: str, number: int, comment: str | None = "#") -> list[str]:
    """The tokens of one line (before its comment), checked for control characters. A comment
    must start a line or follow a space or tab: ``0#.25`` is a damaged number, not ``0``."""
    if comment is not None and comment in line:
        line, _, _ = line.partition(comment)
        if line and line[-1] not in " \t":
            raise ParseError(f"line {number}: {comment!r} right after '{clip(line.split()[-1])}'"
                             " (a comment must follow a space)")
    bad = _CONTROL.search(line)
    if bad:
        raise ParseError(f"line {number}: control character {bad.group()!r} in the data")
    return [t for t in _SPACE.split(line) if t]


def split_lines(text: str) -> list[str]:
    """The lines of ``text`` (``\\n``, ``\\r\\n`` and ``\\r`` all end a line)."""
    return _LINE_END.split(text)


def ends_cleanly(text: str) -> bool:
    """False when the last line carries data but no line break follows it: the file may be
    cut short inside its last number (the counts of OFF and PLY cannot see that)."""
    last = split_lines(text)[-1]
    return not last.split("#", 1)[0].strip(" \t")


def line_end_notes(text: str) -> list[str]:
    """A note when the file mixes line-end styles: a lone ``\\r`` in a ``\\n`` file (or the
    reverse) is what one damaged byte makes of a sign or a digit, and it splits a line."""
    crlf = text.count("\r\n")
    cr, lf = text.count("\r") - crlf, text.count("\n") - crlf
    kinds = [f"{n} {name}" for n, name in ((lf, "\\n"), (crlf, "\\r\\n"), (cr, "lone \\r")) if n]
    if len(kinds) < 2:
        return []
    return [f"mixed line ends ({', '.join(kinds)}): a damaged byte may have split a line"]


UNTERMINATED = ("the last line has no line break: if the file was cut short, its last number "
                "may be incomplete")


def number(token: str, line: int, what: str = "a number") -> float:
    """A float from an ASCII token (``nan``/``inf`` pass here; validation refuses them)."""
    if token.isascii() and "_" not in token:
        with contextlib.suppress(ValueError):
            return float(token)
    raise ParseError(f"line {line}: cannot read {what} from '{clip(token)}'")


def integer(token: str, line: int, what: str = "an integer") -> int:
    """An int from an ASCII token, within ±2⁶²."""
    value = None
    if token.isascii() and "_" not in token:
        with contextlib.suppress(ValueError):
            value = int(token)
    if value is None:
        raise ParseError(f"line {line}: cannot read {what} from '{clip(token)}'")
    if abs(value) > MAX_INDEX:
        raise ParseError(f"line {line}: {what} {clip(token)} does not fit a 64-bit integer")
    return value


def clip(text: str, width: int = 60) -> str:
    """Shorten ``text`` for a message and make control characters visible."""
    text = text if len(text) <= width else text[: width - 1] + "…"
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def count_note(count: int, singular: str, plural: str | None = None) -> str:
    """``1 vertex`` / ``2 vertices``."""
    return f"{count} {singular if count == 1 else (plural or singular + 's')}"
