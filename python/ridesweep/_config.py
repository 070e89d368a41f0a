"""Configs: a TOML file, TOML text, or a dict overlaying a base, each checked by the CLI's
own loader (the same schema, units and errors as ``ridesweep run CONFIG``)."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal, Union

from . import _native
from ._native import RidesweepError

CheckKind = Literal["model", "sweep", "optimize"]


def _json_default(x: Any) -> Any:
    """NumPy scalars and arrays (and tuples, sets) as JSON values."""
    if hasattr(x, "tolist"):
        return x.tolist()
    if isinstance(x, (tuple, set, frozenset)):
        return list(x)
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    raise RidesweepError(f"config: {x!r} ({type(x).__name__}) has no TOML form")


class Config:
    """A ridesweep configuration (the TOML schema of ``configs/*.toml``; units as there:
    SI throughout, m, s, kg, N, m/s, m³ for the road's C).

    Make one with :meth:`from_file`, :meth:`from_toml` or :meth:`from_dict` (or pass a
    path, TOML text or a dict wherever a config is taken). Each is checked on creation
    as ``ridesweep modes`` checks a file: a bad value raises :class:`RidesweepError`
    whose message names the file, the dotted key and the line, and whose ``key``,
    ``line`` and ``file`` attributes hold them.
    """

    __slots__ = ("text", "path", "origin")

    text: str
    """The TOML text."""
    path: Path
    """The file it was read from, or the virtual ``<dir>/<string>`` or ``<dir>/<dict>``
    that names text and dicts in errors (a relative ``base`` is found in ``<dir>``)."""
    origin: Literal["file", "toml", "dict"]
    """How it was made."""

    def __init__(self, text: str, path: str | os.PathLike[str], origin: Literal["file", "toml", "dict"]) -> None:
        self.text = text
        self.path = Path(path)
        self.origin = origin
        self.check("model")

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> Config:
        """The config file at ``path`` (TOML; ``base = "paper.toml"`` is read beside it)."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as e:
            err = RidesweepError(f"{p}: cannot read the config: {e.strerror or e}")
            err.key, err.line, err.file = None, None, str(p)
            raise err from None
        return cls(text, p, "file")

    @classmethod
    def from_toml(cls, text: str, base_dir: str | os.PathLike[str] | None = None) -> Config:
        """TOML text; a relative ``base = "…"`` in it is taken in ``base_dir`` (default:
        the working folder). Errors name the file ``<string>``."""
        d = Path(base_dir) if base_dir is not None else Path.cwd()
        return cls(text, d / "<string>", "toml")

    @classmethod
    def from_dict(
        cls,
        values: Mapping[str, Any],
        base: ConfigLike | None = None,
        base_dir: str | os.PathLike[str] | None = None,
    ) -> Config:
        """A dict of TOML tables (``{"sweep": {"instances": 16}}``) over ``base`` (a
        config, a path or TOML text): tables merge key by key, other values replace the
        base's, as a file with ``base = "…"`` does. Without ``base`` the dict is the whole
        config (it may name its own ``"base"``, taken in ``base_dir``, default the working
        folder). Values: bool, int, float, str, lists and dicts of them (NumPy scalars
        and arrays too)."""
        over = json.dumps(dict(values), default=_json_default)
        if base is None:
            d = Path(base_dir) if base_dir is not None else Path.cwd()
            return cls(_native.json_to_toml(over), d / "<dict>", "dict")
        b = as_config(base)
        if b.origin == "file":
            if "base" in values:
                raise _arg_error("base", "give the base either as base= or as a \"base\" key, not both")
            layered = dict(values)
            layered["base"] = os.fspath(b.path.resolve())
            text = _native.json_to_toml(json.dumps(layered, default=_json_default))
            return cls(text, b.path.parent / "<dict>", "dict")
        text = _native.json_to_toml(over, b.text, os.fspath(b.path))
        return cls(text, b.path.parent / "<dict>", "dict")

    def with_values(self, values: Mapping[str, Any]) -> Config:
        """This config with ``values`` (a dict of tables) over it: :meth:`from_dict`."""
        return Config.from_dict(values, base=self)

    def check(self, kind: CheckKind = "model") -> Config:
        """Checks the config as a command would load it: ``"model"`` (modes, simulate),
        ``"sweep"`` (run: the ``[sweep]`` table too) or ``"optimize"`` (the
        ``[optimize]`` table too). Returns ``self``; raises :class:`RidesweepError`."""
        with errors_of(self):
            _native.check_config(self.text, os.fspath(self.path), kind)
        return self

    def to_toml(self) -> str:
        """The TOML text (a relative ``base`` made absolute, so it can be written anywhere)."""
        return _native.absolute_base(self.text, os.fspath(self.path))

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Writes :meth:`to_toml` to ``path`` (refusing an existing file) for the CLI."""
        p = Path(path)
        with open(p, "x", encoding="utf-8") as f:
            f.write(self.to_toml())
        return p

    def __repr__(self) -> str:
        return f"Config({self.origin}: {self.path})"


ConfigLike = Union[Config, str, "os.PathLike[str]", Mapping[str, Any]]
"""A config, a path of a TOML file (a ``str`` holding a newline is TOML text), or a dict
of TOML tables."""


def as_config(x: ConfigLike) -> Config:
    """``x`` as a :class:`Config`: a path or TOML text (a ``str`` with a newline), a dict
    (:meth:`Config.from_dict`), or a Config as it is."""
    if isinstance(x, Config):
        return x
    if isinstance(x, str) and "\n" in x:
        return Config.from_toml(x)
    if isinstance(x, (str, os.PathLike)):
        return Config.from_file(x)
    if isinstance(x, Mapping):
        return Config.from_dict(x)
    raise _arg_error("config", f"{type(x).__name__} is not a config (a Config, a path, TOML text or a dict)")


def load_config(source: ConfigLike, **values: Any) -> Config:
    """A config from ``source`` (path, TOML text, dict or Config), with ``values`` (tables
    by keyword: ``load_config("configs/paper.toml", simulation={"duration_s": 2.0})``)
    over it."""
    c = as_config(source)
    return c.with_values(values) if values else c


@contextmanager
def errors_of(config: Config) -> Iterator[None]:
    """Errors about ``config`` as they are raised, except that a line of a dict's config is
    dropped: it is a line of the TOML written from the dict, which its user never saw."""
    try:
        yield
    except RidesweepError as e:
        if config.origin == "dict" and getattr(e, "file", None) == os.fspath(config.path) and e.line:
            err = RidesweepError(str(e).replace(f"line {e.line}: ", "", 1))
            err.key, err.line, err.file = e.key, None, e.file
            raise err from None
        raise


def _arg_error(key: str, message: str) -> RidesweepError:
    """A :class:`RidesweepError` about the argument ``key``."""
    err = RidesweepError(f"invalid parameter `{key}`: {message}")
    err.key, err.line, err.file = key, None, None
    return err
