"""Files a model names (mesh tables, stiffness maps, FE housing files): where they may lie and how they are read.

A referenced file is resolved against the folder of the model file and must lie inside that folder tree, or
inside one of the folders the user allowed (``--allow-path DIR`` on the command line, kept on the model as
``GearboxModel.allowed_paths``). Symbolic links are followed before the check, so a link inside the tree
that points outside it counts as outside. The model file itself may lie anywhere.

An error names the model file, the key, the referenced file and what was expected; it never quotes the
referenced file's content (a model naming ``/etc/passwd`` learns nothing of it).
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Callable, TypeVar

from .errors import Issue, ModelError
from .gearbox import GearboxModel

T = TypeVar("T")


def model_folder(model: GearboxModel) -> Path:
    """The folder referenced files are relative to: the model file's, or the working folder for a model built
    in code."""
    return (Path(model.path).parent if model.path else Path.cwd()).resolve()


def allowed_roots(model: GearboxModel) -> list[Path]:
    """The model file's folder, then the folders allowed on the command line, resolved."""
    return [model_folder(model)] + [Path(p).expanduser().resolve() for p in model.allowed_paths]


def _error(model: GearboxModel, key: str, message: str) -> ModelError:
    return ModelError(model.path or "<model>", [Issue(key, message)])


def referenced_path(model: GearboxModel, key: str, name: str) -> Path:
    """The existing file that key ``key`` names as ``name``, resolved and checked against the allowed folders.

    Parameters
    ----------
    model : GearboxModel
        Gives the model file's folder and ``allowed_paths``.
    key : str
        Key path for the error message, e.g. ``"bearings[0].stiffness_map"``.
    name : str
        The file name as written in the model, relative to the model file or absolute.

    Returns
    -------
    Path
        The resolved path of a regular file.

    Raises
    ------
    ModelError
        The file lies outside the allowed folders, does not exist or is not a regular file.

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> model = load("models/quickstart.toml")
    >>> referenced_path(model, "bearings[0].stiffness_map", "quickstart.toml").name
    'quickstart.toml'
    >>> referenced_path(model, "bearings[0].stiffness_map", "../../../etc/passwd")
    Traceback (most recent call last):
    ...
    mbs_gearbox.model.errors.ModelError: models/quickstart.toml: 1 error
      bearings[0].stiffness_map: file '../../../etc/passwd' lies outside the model's folder ...
    """
    base = model_folder(model)
    given = Path(name)
    real = (given if given.is_absolute() else base / given).resolve()
    roots = allowed_roots(model)
    if not any(real.is_relative_to(r) for r in roots):
        allowed = ", ".join(str(r) for r in roots[1:])
        raise _error(
            model,
            key,
            f"file {name!r} lies outside the model's folder {base}"
            + (f" and the allowed folders {allowed}" if allowed else "")
            + "; move it there or allow its folder with --allow-path DIR",
        )
    if not real.exists():
        raise _error(model, key, f"file {name!r} does not exist (looked for {real})")
    if not real.is_file():
        raise _error(model, key, f"{name!r} is not a regular file ({real})")
    return real


def read_referenced(model: GearboxModel, key: str, name: str, read: Callable[[Path], T], expected: str) -> T:
    """``read(path)`` of the file key ``key`` names, with every failure turned into a :class:`ModelError`.

    Parameters
    ----------
    model, key, name
        As for :func:`referenced_path`.
    read : callable
        The format's reader (``Path -> value``). Its ``ValueError`` messages must not quote the file's
        content (the readers of this package name the file, the line or column and what was expected).
    expected : str
        What the file should be, for the message (e.g. ``"a stiffness map (CSV or NPZ)"``).

    Raises
    ------
    ModelError
        The path rule of :func:`referenced_path` fails, or the file cannot be read as ``expected``.
    """
    path = referenced_path(model, key, name)
    try:
        return read(path)
    except ModelError:
        raise
    except UnicodeDecodeError as exc:
        reason = f"not UTF-8 text (byte {exc.start})"
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
    except (zipfile.BadZipFile, EOFError):
        reason = "not a readable NPZ archive"
    except (ValueError, KeyError, IndexError) as exc:
        # the package's readers say "<path>: what is wrong"; keep only the part after the path
        text = str(exc)
        reason = text.split(f"{path}: ", 1)[1] if f"{path}: " in text else type(exc).__name__
    raise _error(model, key, f"{path.name} cannot be read as {expected}: {reason}")
