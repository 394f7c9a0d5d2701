"""Paths: the registered suffix chooses the reader; folders are read entry by entry.

    read(path)              features of one file (by suffix) or of a folder's readable entries
    read_features(inputs)   features of many files and folders, numbered over all (batches);
                            layer= keeps one drawing layer of each
    read_text(path)         a text file's content, every failure a FormatError / ParseError

A folder holds the entries with a registered suffix, sorted by name; one that cannot be read
becomes one Feature carrying the error (id = its stem), so nothing is lost silently.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..errors import FormatError, InputError, OptionError, ParseError
from . import registry
from .feature import Feature

__all__ = ["read", "read_features", "read_text", "resolved"]


def read(path, where: str | None = None) -> list[Feature]:
    """Every feature of the file or folder ``path`` (str or os.PathLike)."""
    path = Path(path)
    if path.suffix.lower() not in registry.suffixes() and path.is_dir():
        return _read_folder(path)
    return registry.reader_for_suffix(path)(path, where or str(path))


def read_features(inputs, layer: str | None = None) -> list[Feature]:
    """Every feature of ``inputs`` (paths of files or folders), numbered in order.

    layer  keep only the features on this drawing layer (DXF); a file without it gives one
           Feature with the error naming its layers
    Raises InputError for an input that does not exist; a file that exists but cannot be read
    gives one Feature with ``error`` set.
    """
    features: list[Feature] = []
    for item in inputs:
        path = Path(item)
        if not path.exists():
            raise InputError(f"input: expected a file or folder, got {str(path)!r}, which does not exist")
        features += _read_or_error(path, len(features), layer)
    return features


def _read_folder(path: Path, layer: str | None = None) -> list[Feature]:
    try:
        entries = sorted(p for p in path.iterdir() if p.suffix.lower() in registry.suffixes())
    except OSError as exc:
        raise FormatError(f"{path}: cannot be read ({exc.strerror})") from None
    features: list[Feature] = []
    for entry in entries:
        features += _read_or_error(entry, len(features), layer)
    return features


def _read_or_error(path: Path, start: int, layer: str | None = None) -> list[Feature]:
    """The features of ``path`` (on ``layer`` if given) numbered from ``start``, or one Feature
    carrying its read error."""
    try:
        if path.suffix.lower() not in registry.suffixes() and path.is_dir():
            features = _read_folder(path, layer)
        else:
            features = read(path)
            if layer is not None:
                features = registry.select_layer(features, layer, str(path))
    except (ParseError, FormatError, OptionError) as exc:
        features = [Feature(0, path.stem, str(path), None, {}, exc)]
    return [replace(f, index=start + k) for k, f in enumerate(features)]


def read_text(path: Path) -> str:
    """The UTF-8 text of ``path``: FormatError if it is missing or unreadable, ParseError if not UTF-8."""
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FormatError(f"file not found: {str(path)!r} (looked for {resolved(path)})") from None
    except UnicodeDecodeError as exc:
        raise ParseError(f"{path}: expected UTF-8 text, got an undecodable byte at offset {exc.start}") from None
    except OSError as exc:
        raise FormatError(f"{path}: cannot be read ({exc.strerror})") from None
    except ValueError as exc:  # an embedded null byte
        raise FormatError(f"{str(path)!r}: expected a file path, got one the system refuses ({exc})") from None


def resolved(path: Path) -> str:
    """The absolute form of ``path`` for messages, or the path as given where the system refuses it."""
    try:
        return str(path.resolve())
    except (OSError, ValueError):
        return str(path)
