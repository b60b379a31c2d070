"""Tables: the CSV files of a result as a dict of numpy arrays."""

from __future__ import annotations

import numpy as np

__all__ = ["Table"]

# Columns of the CLI's CSV files that hold names, not numbers (cli/SCHEMA.md).
TEXT_COLUMNS = frozenset({"mode", "kind", "from", "to", "stage"})


class Table(dict):
    """Columns of equal length by name, as numpy arrays: one CSV file of a result.

    A ``dict`` (column name -> array), so it goes wherever a dict of arrays does
    (``identify(trace=table)``, ``pandas.DataFrame(table)``), with a few
    conveniences: columns as attributes (``table.t``; ``table["from"]`` for
    names that are Python keywords), ``rows``, ``columns``, ``to_pandas()``.

    dtypes follow the column: float64 for numbers (NaN where the CLI writes
    ``nan``), int64 for counts and flags (``index``, ``ok``, ``steps``, ...),
    numpy unicode strings for names (``mode``, ``kind``, ``from``, ``to``,
    ``stage``).
    """

    def __init__(self, columns=(), name: str = ""):
        super().__init__()
        self.name = name
        for key, value in dict(columns).items():
            if isinstance(value, np.ndarray):
                self[key] = value
            elif key in TEXT_COLUMNS or _are_names(value):
                self[key] = np.array(value, dtype=str)
            else:
                self[key] = np.asarray(value, dtype=float)

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self[name]
        except KeyError:
            table = self.__dict__.get("name", "")
            raise AttributeError(f"table {table!r} has no column {name!r} "
                                 f"(columns: {', '.join(self)})") from None

    def __dir__(self):
        return sorted(set(super().__dir__()) | {k for k in self if k.isidentifier()})

    @property
    def columns(self) -> list[str]:
        """The column names, in the file's order."""
        return list(self)

    @property
    def rows(self) -> int:
        """The number of rows (0 for a table without columns)."""
        return len(next(iter(self.values()))) if self else 0

    def to_dict(self) -> dict[str, np.ndarray]:
        """A plain dict of the columns (the same arrays)."""
        return dict(self)

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` (pandas must be installed)."""
        import pandas
        return pandas.DataFrame(dict(self))

    def __repr__(self) -> str:
        head = f"Table {self.name!r}: {self.rows} rows x {len(self)} columns"
        if not self:
            return head
        shown = min(self.rows, 5)
        cells = [[_cell(self[c][i]) for c in self] for i in range(shown)]
        widths = [max([len(c)] + [len(row[k]) for row in cells]) for k, c in enumerate(self)]
        lines = [head, "  " + "  ".join(c.rjust(w) for c, w in zip(self, widths))]
        lines += ["  " + "  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in cells]
        if self.rows > shown:
            lines.append(f"  ... {self.rows - shown} more rows")
        return "\n".join(lines)

    def _repr_pretty_(self, printer, cycle):
        printer.text(repr(self))


def _are_names(values) -> bool:
    return len(values) > 0 and all(isinstance(v, str) for v in values)


def _cell(x) -> str:
    if isinstance(x, (float, np.floating)):
        return f"{x:.10g}"
    return str(x)
