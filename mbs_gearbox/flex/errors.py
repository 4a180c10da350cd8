"""Input errors of the flex package that say which input key and which file they are about.

The model layer maps ``key`` (the flex argument name, chosen equal to the model key below
``housing.fe`` / ``housing.step`` / ``housing.shell``) to its own key path and adds the model file.

Example
-------
>>> from mbs_gearbox.flex.errors import InputError
>>> err = InputError("mass_matrix", "file does not exist", file="housing_MASS.mmf")
>>> str(err)
"mass_matrix = 'housing_MASS.mmf': file does not exist"
>>> (err.key, err.reason)
('mass_matrix', 'file does not exist')
"""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Bad input: ``key`` (argument / model key), ``reason`` and, when a file is involved, ``file``."""

    def __init__(self, key: str, reason: str, file: str | Path | None = None) -> None:
        self.key = key
        self.reason = reason
        self.file = None if file is None else str(file)
        where = key if self.file is None else f"{key} = {self.file!r}"
        super().__init__(f"{where}: {reason}")
