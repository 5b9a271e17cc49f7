"""One declared option: :class:`Field`, its type, unit, valid range, default and help.

Every option of a solve (:data:`topp_human.solver.options.OPTIONS`), every key of the TOML
configuration (:data:`topp_human.config.SCHEMA`) and every parameter of a registered constraint
family (:func:`topp_human.constraints.register_family`) is one :class:`Field`. The TOML schema,
the command-line flags and the validation messages are generated from these declarations, so
that a range is written once.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Field", "NO_DEFAULT", "number"]


class _NoDefault:
    """The default of a field that has none (a required key, or an option whose default is
    computed, such as the pattern's own step length)."""

    def __repr__(self) -> str:
        return "NO_DEFAULT"


#: The ``default`` of a field without a fixed default value.
NO_DEFAULT = _NoDefault()


@dataclass(frozen=True)
class Field:
    """One option: what it is, in which unit, which values are valid, its default.

    Attributes
    ----------
    kind : {"float", "int", "str", "bool", "path", "object"}
        The type of its value (``"path"``: a built-in name or a file path; ``"object"``: a
        Python object, no TOML key).
    unit : str
        Its unit (``"-"``: dimensionless), e.g. ``"kg"``, ``"N*m/rad"``.
    doc : str
        A one-line description (named in error messages).
    lo, hi : float or None
        Ends of the valid range (None: unbounded on that side).
    lo_open, hi_open : bool
        Whether the range excludes that end.
    choices : tuple or None
        The valid values of a string option.
    false_is_none : bool
        ``false`` in TOML switches the option off (None; TOML has no null).
    default : object
        The default value (:data:`NO_DEFAULT` when it has none of its own).
    help : str
        The longer text of its command-line flag (empty: :attr:`doc`).
    flag : bool
        Whether the command line has a flag ``--name-with-dashes`` for it (generated).
    toml : bool
        Whether it is a key of its TOML table.
    recorded : bool
        Whether ``Result.settings`` records it under its name.
    metavar : str
        The flag's placeholder (empty: from the unit and kind).
    """

    kind: str
    unit: str
    doc: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None
    false_is_none: bool = False
    default: object = NO_DEFAULT
    help: str = ""
    flag: bool = False
    toml: bool = True
    recorded: bool = False
    metavar: str = ""

    @property
    def range(self) -> tuple:
        """``(lo, hi)``."""
        return self.lo, self.hi

    def interval(self) -> str:
        """The valid range as text, e.g. ``"(0, 5]"`` (empty when unbounded)."""
        if self.lo is None and self.hi is None:
            return ""
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{left}{lo}, {hi}{right}"

    def valid(self) -> str:
        """The valid values, as text."""
        if self.false_is_none:
            plain = Field(self.kind, self.unit, self.doc, self.lo, self.hi, self.lo_open,
                          self.hi_open, self.choices)  # fmt: skip
            return plain.valid() + " or false"
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.lo is not None or self.hi is not None:
            kind = "an integer" if self.kind == "int" else "a number"
            unit = "" if self.unit == "-" else f" {self.unit}"
            return f"{kind} in {self.interval()}{unit}"
        return {"str": "a string", "path": "a built-in name or a file path"}.get(self.kind, "")

    def contains(self, x: float) -> bool:
        """Whether the number ``x`` is inside the range."""
        too_low = self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo)
        too_high = self.hi is not None and (x >= self.hi if self.hi_open else x > self.hi)
        return not (too_low or too_high)


def number(unit: str, doc: str, lo, hi, lo_open: bool = False, hi_open: bool = False,
           **more) -> Field:  # fmt: skip
    """A float :class:`Field` in ``[lo, hi]`` (ends open as asked)."""
    return Field("float", unit, doc, lo, hi, lo_open, hi_open, **more)
