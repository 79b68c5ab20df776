"""What camlie reports to its users: input errors (the CLI's exit code 2) and warnings."""

from __future__ import annotations

from dataclasses import dataclass


class CamlieWarning(UserWarning):
    """Something in the input or the result that a user should know of; the output is still written."""


class CamlieNotice(CamlieWarning):
    """Not a problem, but a choice camlie made that the user should hear of (frames re-ordered, lens
    details a format cannot carry); the CLI prints it as a ``note:`` on standard error."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input: where it is (keyframe index, field) and what would fix it."""

    message: str
    key: int | None = None
    field: str | None = None

    def where(self) -> str:
        parts = [f"keyframe {self.key}" if self.key is not None else "", f"field '{self.field}'" if self.field else ""]
        return ", ".join(p for p in parts if p)

    def __str__(self) -> str:
        where = self.where()
        return f"{where}: {self.message}" if where else self.message


class InputError(ValueError):
    """Bad input or usage: a keyframe file that fails validation, an impossible option combination.

    ``source`` names the file (or ``<stdin>``); ``problems`` lists every problem found, each with
    its keyframe index and field where it has them.
    """

    def __init__(self, problems: list[Problem] | str, source: str | None = None) -> None:
        self.problems = [Problem(problems)] if isinstance(problems, str) else list(problems)
        self.source = source
        super().__init__(str(self))

    def with_source(self, source: str) -> "InputError":
        return self if self.source else InputError(self.problems, source)

    def __str__(self) -> str:
        head = f"{self.source}: " if self.source else ""
        if len(self.problems) == 1:
            return head + str(self.problems[0])
        lines = [f"{head}{len(self.problems)} problems"]
        shown = self.problems[:MAX_SHOWN]
        lines += [f"  {p}" for p in shown]
        if len(self.problems) > MAX_SHOWN:
            lines.append(f"  ... and {len(self.problems) - MAX_SHOWN} more")
        return "\n".join(lines)


MAX_SHOWN = 20


class KeyWarning(CamlieWarning):
    """A warning about one keyframe's field, held as a :class:`Problem`; ``source`` names the file.

    The keyframe checks do not know the file: a reader re-issues the warning with its ``source``
    and the line the keyframe came from (:func:`camlie.readers._common.keyed_by_lines`)."""

    def __init__(self, problem: Problem, source: str | None = None) -> None:
        self.problem = problem
        self.source = source
        super().__init__(f"{source}: {problem}" if source else str(problem))


def shown_time(seconds: float) -> str:
    """A time in seconds as its shortest exact decimal (``repr``), so that two different times never
    print alike (``1403715572.2121432``, where ``:g`` gives ``1.40372e+09`` for every key of a TUM file)."""
    text = repr(float(seconds))
    return text[:-2] if text.endswith(".0") else text


def shown_value(value: object, most: int = 40) -> str:
    """A value from a file for a message: its ``repr``, cut to ``most`` characters; an integer too
    large for a float (400 digits, say) as how many digits it has."""
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            try:
                digits = str(len(str(abs(value))))
            except ValueError:  # past Python's limit on converting integers to text
                digits = f"about {int(value.bit_length() * 0.30103) + 1}"
            return f"an integer of {digits} digits, too large for a floating-point number"
    text = repr(value)
    return text if len(text) <= most else text[: most - 3] + "..."
