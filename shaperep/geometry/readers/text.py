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

Fast paths. The format readers first try a vectorised parse of the whole data (``str.split``
and one ``float``/``int`` conversion per token, no per-token checks: :class:`Rows`), which
applies only to plain text — ASCII, no control character, no underscore in a number —, where
``float`` and ``int`` of a token are exactly :func:`number` and :func:`integer` and
``str.split`` splits exactly on spaces, tabs and line ends. Whenever the fast path sees
anything it does not check itself (a comment in the data, a line of another width, a value
that does not convert, a count that does not match) it gives up, and the line-by-line reader
runs: it finds the first bad line and words the error. The fast path never returns a result
the line-by-line reader would not (tests/test_fast_readers.py compares the two).

Layout. Every vertex line of a file has the same number of values (a number split in two by
one damaged byte must not pass as an extra value): :class:`Layout` checks it line by line and
:meth:`Rows.common_width` on the fast path, for OBJ and OFF alike.
"""

from __future__ import annotations

import codecs
import contextlib
import re
from collections.abc import Collection, Iterable, Iterator

import numpy as np

#: Integers beyond this magnitude cannot be a vertex index or an element count.
MAX_INDEX = 2**62

_LINE_END = re.compile(r"\r\n|\r|\n")
_SPACE = re.compile(r"[ \t]+")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")
_CONTROL_NOT_CR = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")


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
    for number, line in enumerate(split_lines(text), start=1):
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
    return _LINE_END.split(text) if "\r" in text else text.split("\n")


def iter_lines(text: str) -> Iterator[str]:
    """:func:`split_lines`, one line at a time (a reader that needs only the first lines)."""
    pos = 0
    for match in _LINE_END.finditer(text):
        yield text[pos:match.start()]
        pos = match.end()
    yield text[pos:]


def ends_cleanly(text: str) -> bool:
    """False when the last line carries data but no line break follows it: the file may be
    cut short inside its last number (the counts of OFF and PLY cannot see that)."""
    last = text[max(text.rfind("\n"), text.rfind("\r")) + 1:]
    return not last.split("#", 1)[0].strip(" \t")


def floats(tokens: Iterable[str], count: int = -1) -> np.ndarray:
    """float64 values of plain tokens (``ValueError`` if one is not a number)."""
    return np.fromiter(map(float, tokens), dtype=np.float64, count=count)


def integers(tokens: Iterable[str], count: int = -1) -> np.ndarray:
    """int64 values of plain tokens; ``ValueError`` (or ``OverflowError``) if
    one is not an integer or beyond ±:data:`MAX_INDEX`."""
    values = np.fromiter(map(int, tokens), dtype=np.int64, count=count)
    if values.size and max(int(values.max()), -int(values.min())) > MAX_INDEX:
        raise ValueError("an integer beyond the index range")
    return values


class Rows:
    """The tokens of plain ASCII text by line, for the fast paths (module doc).

    ``tokens`` is ``text.split()``; ``start`` (r,) and ``length`` (r,) locate the tokens of
    each line that has any (a *row*), ``line`` (r,) is that row's line number (1-based).
    :meth:`of` gives ``None`` for text that is not ASCII or has control characters (other than
    tabs and line ends), where ``str.split`` would split differently from :func:`tokens`.
    """

    def __init__(self, text: str) -> None:
        self._bytes = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
        b = self._bytes
        lf, cr = b == 10, b == 13
        end = lf | (cr & ~np.append(lf[1:], False)) if cr.any() else lf
        sep = lf | cr | (b == 32) | (b == 9)
        first = ~sep
        first[1:] &= sep[:-1]
        self._number = np.cumsum(end, dtype=np.int64)
        token_line = self._number[first] + 1
        self.tokens = text.split()
        self.ok = len(self.tokens) == len(token_line)
        self.start = np.flatnonzero(np.diff(token_line, prepend=0))
        self.length = np.diff(self.start, append=len(self.tokens))
        self.line = token_line[self.start]

    @classmethod
    def of(cls, text: str) -> Rows | None:
        if not text.isascii() or _CONTROL_NOT_CR.search(text) is not None:
            return None
        rows = cls(text)
        return rows if rows.ok else None

    def lines_with(self, char: str) -> np.ndarray:
        """The line numbers (1-based, ascending, unique) of the lines holding ``char``."""
        return np.unique(self._number[self._bytes == ord(char)] + 1)

    def at(self, index: np.ndarray) -> list[str]:
        """The tokens at the positions ``index`` (any shape, read flat)."""
        return [self.tokens[i] for i in np.ravel(index).tolist()]

    def common_width(self, rows: np.ndarray, allowed: Collection[int],
                     offset: int = 0) -> int | None:
        """The number of tokens each of ``rows`` (indices) has after its first ``offset``: the
        fast paths' layout check (:class:`Layout` is the line-by-line one). None when two rows
        differ or the width is not ``allowed``; 3 (x y z) when there are no rows."""
        widths = set((self.length[rows] - offset).tolist())
        if len(widths) > 1 or not widths <= set(allowed):
            return None
        return widths.pop() if widths else 3

    def take(self, rows: np.ndarray, offset: int = 0, width: int | None = None) -> list[str]:
        """The tokens of each of ``rows`` (indices) from ``offset`` on (``width`` of them, or
        to the row's end), row after row."""
        if len(rows) == 0:
            return []
        count = self.length[rows] - offset if width is None else np.full(len(rows), width)
        lo = int(self.start[rows[0]]) + offset
        hi = int(self.start[rows[-1]] + offset + count[-1])
        if offset == 0 and (count == self.length[rows]).all() and (
                hi - lo == int(count.sum())):
            return self.tokens[lo:hi]  # consecutive whole rows
        begin = np.repeat(self.start[rows] + offset - (np.cumsum(count) - count), count)
        return self.at(begin + np.arange(len(begin)))


class Layout:
    """The width of the first row of one kind (a vertex line, a face's colour), which every
    later row of that kind must repeat: a number split in two (one damaged byte) must not pass
    as an extra value. ``what`` names a row, ``unit`` its values, ``names`` the meaning of a
    width (for the message)."""

    def __init__(self, what: str = "a vertex", unit: str = "values",
                 names: dict[int, str] | None = None) -> None:
        self.what, self.unit, self.names = what, unit, names or {}
        self.first: tuple[int, int] | None = None

    def check(self, width: int, line: int) -> None:
        """Record the first row's ``width`` or refuse another width on ``line``."""
        if self.first is None:
            self.first = (width, line)
            return
        if width != self.first[0]:
            seen, at = self.first
            name = self.names.get(seen)
            raise ParseError(f"line {line}: {self.what} with {width} {self.unit}, but the one "
                             f"on line {at} has {seen}" + (
                                 f" ({name}); every vertex line must have the same layout"
                                 if name else ""))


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
