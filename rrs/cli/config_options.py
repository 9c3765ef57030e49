"""Command-line options built from a config dataclass: one default, one help text, one place.

A command lists the config classes it exposes as :class:`ConfigOptions`; each field becomes
``--field-name`` with the field's type, its default and, as help, the field's entry in the
class docstring's ``Attributes:`` section. :class:`Flag` spells a field differently where the
command line needs it (a positional argument, ``--split`` for ``splits``, choices, a
metavar). A field the command sets from other options (``progress`` from ``--quiet``, a
robot from ``--robot``) is listed in ``exclude`` with who sets it, so every field is either
an option or accounted for (``tests/cli/test_config_options.py`` checks each command).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rrs.core.errors import ConfigError

#: Annotations the command line can spell, and the argparse ``type`` of each.
_SCALARS: dict[str, type] = {"int": int, "float": float, "str": str, "Path": Path}
_TUPLE = re.compile(r"^tuple\[(\w+), \.\.\.\]$")


@dataclass(frozen=True)
class Flag:
    """How one field is spelled where ``--field-name`` with the docstring's help does not fit.

    Attributes:
        name: The option (``"--split"``), or a positional argument's name (no dashes).
        metavar: Shown in ``--help`` for the value.
        choices: The valid values (the config's own constant, not a copy).
        help: Replaces the docstring's text.
        nargs: ``"*"`` for a positional tuple that may be empty (default ``"+"``).
        aliases: Older spellings of the option that still work (``--output-dir``).
    """

    name: str | None = None
    metavar: str | None = None
    choices: tuple[str, ...] | None = None
    help: str | None = None
    nargs: str | None = None
    aliases: tuple[str, ...] = ()


def attribute_docs(cls: type) -> dict[str, str]:
    """The ``Attributes:`` entries of ``cls``'s docstring, one line of text per field."""
    doc, out = (cls.__doc__ or "").expandtabs(), dict[str, str]()
    lines = doc.split("\n")
    start = next((i for i, ln in enumerate(lines) if ln.strip() == "Attributes:"), None)
    if start is None:
        return out
    names: list[str] = []
    base = None
    for ln in lines[start + 1 :]:
        if not ln.strip():
            continue
        indent = len(ln) - len(ln.lstrip())
        base = indent if base is None else base
        if indent < base:
            break
        m = re.match(r"^([\w, ]+):\s*(.*)$", ln.strip()) if indent == base else None
        if m:
            names = [n.strip() for n in m.group(1).split(",")]
            for n in names:
                out[n] = m.group(2)
        else:
            for n in names:
                out[n] = f"{out[n]} {ln.strip()}".strip()
    return out


def plain(text: str) -> str:
    """Docstring markup as a terminal shows it: ``x`` and :role:`a.b.x` become x."""
    text = re.sub(r":\w+:`~?([^`]+)`", lambda m: m.group(1).rsplit(".", 1)[-1], text)
    return text.replace("``", "").rstrip(".")


def _default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


@dataclass(frozen=True)
class ConfigOptions:
    """The options of one config dataclass on one command.

    Attributes:
        config: The dataclass.
        exclude: Fields that are not options of their own, each with who sets it.
        flags: Spellings of fields (see :class:`Flag`).
    """

    config: type
    exclude: Mapping[str, str] = field(default_factory=dict)
    flags: Mapping[str, Flag] = field(default_factory=dict)

    def fields(self) -> list[dataclasses.Field[Any]]:
        """The fields that are options, in the class's order."""
        unknown = sorted((set(self.exclude) | set(self.flags)) - self._names())
        if unknown:
            raise ConfigError(f"{self.config.__name__} has no fields {unknown}")
        return [f for f in dataclasses.fields(self.config) if f.name not in self.exclude]

    def _names(self) -> set[str]:
        return {f.name for f in dataclasses.fields(self.config)}

    def add(self, parser: argparse.ArgumentParser | Any) -> None:
        """Add one option (or positional argument) per field to ``parser``."""
        docs = attribute_docs(self.config)
        for f in self.fields():
            flag = self.flags.get(f.name, Flag())
            name = flag.name or "--" + f.name.replace("_", "-")
            default = _default(f)
            text = flag.help or plain(docs.get(f.name, ""))
            if not text:
                raise ConfigError(f"{self.config.__name__}.{f.name} has no docstring entry")
            kwargs = self._kwargs(f, default, flag, text, positional=not name.startswith("-"))
            if name.startswith("-"):
                parser.add_argument(name, *flag.aliases, dest=f.name, **kwargs)
            else:
                parser.add_argument(f.name, metavar=flag.metavar or name.upper(), **kwargs)

    def _kwargs(self, f: dataclasses.Field[Any], default: Any, flag: Flag, text: str, *,
                positional: bool) -> dict[str, Any]:  # fmt: skip
        t = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        ann = t.replace(" | None", "").replace("None | ", "").strip()
        required = default is dataclasses.MISSING
        kw: dict[str, Any] = {"help": text}
        if not required:
            kw["default"] = default
        if ann == "bool":
            if default is False:
                kw["action"] = "store_true"
            else:
                kw["action"] = argparse.BooleanOptionalAction
            return kw
        if (m := _TUPLE.match(ann)) and m.group(1) in _SCALARS:
            kw.update(type=_SCALARS[m.group(1)], nargs=flag.nargs or "+")
        elif ann in _SCALARS:
            kw["type"] = _SCALARS[ann]
        else:
            raise ConfigError(f"{self.config.__name__}.{f.name}: type {f.type} has no "
                              "command-line spelling; exclude it (say who sets it)")  # fmt: skip
        if flag.choices is not None:
            kw["choices"] = flag.choices
        if flag.metavar is not None and not positional:
            kw["metavar"] = flag.metavar
        if required and not positional:
            kw["required"] = True
        if positional and not required and "nargs" not in kw:
            kw["nargs"] = "?"
        said = re.search(r"\(default|default:", text, re.IGNORECASE)
        if not required and default not in (None, (), "") and not said:
            shown = " ".join(map(str, default)) if isinstance(default, tuple) else default
            kw["help"] = f"{text} (default: {shown})"
        return kw

    def values(self, args: argparse.Namespace) -> dict[str, Any]:
        """The parsed value of every option field, as the config's type (tuples for lists)."""
        out = {}
        for f in self.fields():
            v = getattr(args, f.name)
            out[f.name] = tuple(v) if isinstance(v, list) else v
        return out

    def build(self, args: argparse.Namespace, **others: Any) -> Any:
        """The config from the parsed options plus ``others`` (the excluded fields' values)."""
        return self.config(**self.values(args), **others)
