"""Exceptions raised for user errors and numerical faults.

Every error the command line and the workflow can meet derives from :class:`ShapeRepError`;
its message is one line that names the problem (and the file, where there is one). The CLI
prints that line and exits non-zero instead of showing a traceback. An
:class:`OptionError` also says which option is at fault, so each face names it its own way.
"""

from __future__ import annotations

from collections.abc import Mapping


class ShapeRepError(Exception):
    """Base class: a clear, one-line, user-facing error."""


class MeshError(ShapeRepError):
    """The mesh cannot be read or is not a valid input (bad file, bad geometry)."""


class DataError(ShapeRepError):
    """A registry mesh cannot be found, downloaded or verified."""


class MethodError(ShapeRepError):
    """Unknown method or invalid method parameter."""


class NumericalError(ShapeRepError):
    """A numerical step failed: factorisation, eigen solver convergence, indefinite mass."""



class OptionError(ShapeRepError, ValueError):
    """An option of a run request with a bad value, or two that conflict: structured, so each
    face words it in its own spelling (CLI ``--k``, API ``k=``, workflow config
    ``meshes.horse.k``) instead of the request knowing every face's names.

    ``field`` is the request's name of the option at fault (``k``, ``alpha``, ``params``,
    ``threads``, ``xtol``, ``k_policy``, ``projection``, ...). ``template`` states the
    problem: a ``{name}`` that is not one of ``values`` stands for how the face calls option
    ``name`` (``"{alpha} auto does not apply"``), every other ``{...}`` for its value.
    ``str()`` words it with the bare field names (:attr:`problem`); :meth:`worded` with a
    face's spelling, and :meth:`spelled` gives the same error worded that way (to re-raise).
    """

    def __init__(self, field: str, template: str, **values: object) -> None:
        self.field, self.template, self.values = field, template, values
        super().__init__(self.worded())

    @property
    def options(self) -> tuple[str, ...]:
        """The options the message names (placeholders that are not values), in order."""
        from string import Formatter

        names = (name for _, name, _, _ in Formatter().parse(self.template) if name)
        return tuple(dict.fromkeys(n for n in names if n not in self.values))

    @property
    def problem(self) -> str:
        """The message with the bare field names."""
        return self.worded()

    def worded(self, spelling: Mapping[str, str] | None = None) -> str:
        """The message with each option named as ``spelling`` says (default: its field)."""
        spelling = spelling or {}
        return self.template.format(**{name: spelling.get(name, name) for name in self.options},
                                    **self.values)

    def spelled(self, spelling: Mapping[str, str]) -> OptionError:
        """This error (same field, template and values) worded with ``spelling``."""
        error = OptionError(self.field, self.template, **self.values)
        error.args = (self.worded(spelling),)
        return error

    def __reduce__(self):  # pickles with its structure (the default would pass only args)
        return _rebuild_option_error, (self.field, self.template, self.values, self.args)


def _rebuild_option_error(field, template, values, args) -> OptionError:
    error = OptionError(field, template, **values)
    error.args = args
    return error
