"""The one output-path policy of every command that writes, and atomic output folders.

Rules (:func:`check_output_path`), checked before any work starts:

- ``out`` is never equal to, inside, or an ancestor of an input, after resolving symlinks;
- an existing ``out`` is replaced only with ``overwrite``, and only when it is an earlier
  output of the toolkit (it holds the :data:`MARKER` file) or an empty folder;
- its parent must be a writable folder.

Outputs are written to a temporary sibling ``.<out>.tmp-<host>-<pid>`` and renamed into
place when complete (:func:`atomic_output_dir`; one file: :func:`atomic_output_file`, the
toolkit's one atomic file writer). A sibling left by a killed run on this machine (its
process is gone) is removed by the next run; one written from another host on shared
storage is never touched. The marker's content is fixed (no time, no pid), so
outputs stay byte-identical; lerobot ignores files at a dataset's root.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import socket
from collections.abc import Iterable, Iterator
from pathlib import Path

from rrs.core import interrupts
from rrs.core.errors import ConfigError, Interrupted

#: File at the root of every output folder the toolkit writes.
MARKER = ".rain-output"
MARKER_TEXT = (
    "This folder was written by the RAIN data engine (rrs). `--overwrite` replaces a folder\n"
    "only while this file is in it.\n"
)
#: Tags of temporary siblings: being written, replaced output, staging copy, annotate-first,
#: a dataset being rewritten with its id maps.
TEMP_TAGS = ("tmp", "old", "stage", "annotate", "maps", "idmaps")
_TEMP = re.compile(
    r"^\..*\.(?P<tag>" + "|".join(TEMP_TAGS) + r")-(?P<host>.+)-(?P<pid>\d+)(?:-[a-z]+)?$"
)  # an optional suffix: the staging copies writers make beside their temp (``-stage``)


def host_tag() -> str:
    """This machine's host name, reduced to characters safe in a file name."""
    return re.sub(r"[^A-Za-z0-9_.]", "_", socket.gethostname()) or "host"


def temp_sibling(out: Path, tag: str = "tmp") -> Path:
    """``.<name>.<tag>-<host>-<pid>`` beside ``out``."""
    return out.with_name(f".{out.name}.{tag}-{host_tag()}-{os.getpid()}")


def _resolved(path: str | Path) -> Path:
    return Path(os.path.realpath(os.path.expanduser(str(path))))


def is_our_output(path: Path) -> bool:
    """Whether ``path`` is a folder the toolkit wrote (it holds :data:`MARKER`)."""
    return (path / MARKER).is_file()


def write_marker(root: Path) -> None:
    """Mark ``root`` as an output of the toolkit (deterministic content)."""
    (root / MARKER).write_text(MARKER_TEXT)


def check_no_overlap(out: str | Path, inputs: Iterable[str | Path]) -> Path:
    """Refuse an ``out`` equal to, inside, or an ancestor of an input (symlinks resolved).

    Returns:
        ``out`` as an absolute path (symlinks kept, as the user wrote it).

    Raises:
        ConfigError: naming ``out`` and the input.
    """
    out_abs = Path(os.path.abspath(os.path.expanduser(str(out))))
    real = _resolved(out_abs)
    for inp in inputs:
        src = _resolved(inp)
        if real == src:
            raise ConfigError(f"output {out_abs} is the input {inp}; choose another output")
        if src in real.parents:
            raise ConfigError(f"output {out_abs} is inside the input {inp}; choose a folder "
                              "outside it (inputs are never modified)")  # fmt: skip
        if real in src.parents:
            raise ConfigError(f"output {out_abs} contains the input {inp}; replacing it would "
                              "delete the input; choose another output")  # fmt: skip
    return out_abs


def check_output_path(out: str | Path, *, overwrite: bool, inputs: Iterable[str | Path] = (),
                      file: bool = False) -> Path:  # fmt: skip
    """Validate a destination before any work starts; returns its absolute path.

    Args:
        out: The destination folder (or file, for single-file outputs).
        overwrite: The user asked to replace an existing ``out``.
        inputs: Every file or folder the command reads.
        file: ``out`` is a single file (e.g. a ``.rrd`` recording): an existing regular file
            is replaced with ``overwrite``, a folder never.

    Raises:
        ConfigError: ``out`` overlaps an input, exists without ``overwrite``, exists but is
            not an earlier output of ours, or its parent is not a writable folder. The
            message names both paths where two are involved.
    """
    out_abs = check_no_overlap(out, inputs)
    real = _resolved(out_abs)
    if out_abs.exists() or out_abs.is_symlink():
        if not overwrite:
            raise ConfigError(f"{out_abs} already exists; pass --overwrite to replace it")
        if file:
            if real.is_dir():
                raise ConfigError(f"cannot replace {out_abs}: it is a folder, not a file")
            return _check_parent(out_abs)
        if not real.is_dir():
            raise ConfigError(f"cannot replace {out_abs}: it is a file, not an output folder")
        if not is_our_output(real) and any(real.iterdir()):
            raise ConfigError(
                f"refusing to replace {out_abs}: it is not an output of rrs (no {MARKER} "
                "file in it); delete it yourself or choose another --out"
            )
    return _check_parent(out_abs)


def _check_parent(out_abs: Path) -> Path:
    parent = out_abs.parent
    if not parent.is_dir():
        raise ConfigError(f"cannot write {out_abs}: {parent} is not a directory")
    if not os.access(parent, os.W_OK):
        raise ConfigError(f"cannot write {out_abs}: {parent} is not writable")
    probe = temp_sibling(out_abs)  # os.access says yes to root even on read-only places
    if not probe.exists():
        try:
            probe.mkdir()
            probe.rmdir()
        except OSError as exc:
            raise ConfigError(f"cannot write {out_abs}: {exc.strerror or exc}") from exc
    return out_abs


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's live process
    return True


def remove_stale_siblings(out: Path) -> list[Path]:
    """Remove temporary siblings of ``out`` left by dead processes of this host.

    A stale ``.old-`` copy whose new output never arrived is renamed back to ``out``.

    Returns:
        The paths removed or restored.
    """
    parent = out.parent
    done: list[Path] = []
    if not parent.is_dir():
        return done
    me = host_tag()
    for p in sorted(parent.iterdir()):
        m = _TEMP.match(p.name)
        if not m or out.name not in p.name or m["host"] != me or _alive(int(m["pid"])):
            continue
        if m["tag"] == "old" and p.name.startswith(f".{out.name}.old-") and not out.exists():
            os.replace(p, out)
        elif p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        done.append(p)
    return done


def prepare_temp(out: Path, *, create: bool) -> Path:
    """Clear stale siblings and return a fresh temporary sibling of ``out``.

    Raises:
        ConfigError: the temporary folder cannot be created (permissions, read-only disk).
    """
    remove_stale_siblings(out)
    tmp = temp_sibling(out)
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        tmp.mkdir()
        if not create:
            tmp.rmdir()
    except OSError as exc:
        raise ConfigError(f"cannot write {out}: {exc.strerror or exc} ({tmp})") from exc
    return tmp


@contextlib.contextmanager
def atomic_output_dir(out: str | Path, *, overwrite: bool = False, create: bool = True,
                      inputs: Iterable[str | Path] = ()) -> Iterator[Path]:  # fmt: skip
    """Yield a temporary sibling of ``out`` to write into; rename it to ``out`` on success.

    With ``create=False`` the temporary path does not exist yet (for writers such as
    lerobot's, which refuse an existing root). The output gets the :data:`MARKER` file.

    On an exception, Ctrl-C or SIGTERM the temporary directory is removed and ``out`` is
    left as it was. An existing ``out`` is replaced only with ``overwrite`` and only once
    the new one is complete.

    Raises:
        ConfigError: see :func:`check_output_path`.
    """
    out = check_output_path(out, overwrite=overwrite, inputs=inputs)
    tmp = prepare_temp(out, create=create)
    try:
        yield tmp
        if not tmp.is_dir():
            tmp.mkdir()
        write_marker(tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    replace_dir(tmp, out)


@contextlib.contextmanager
def atomic_output_file(out: str | Path) -> Iterator[Path]:
    """Yield a temporary sibling of the file ``out`` to write; rename it to ``out`` on success.

    A reader sees the old file or the new one, never a part of it; on an exception, Ctrl-C
    or SIGTERM the temporary file is removed and ``out`` is left as it was.
    """
    out = Path(out)
    tmp = temp_sibling(out)
    try:
        yield tmp
        interrupts.raise_pending()  # a signal whose exception a library swallowed
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(out: str | Path, text: str) -> Path:
    """Write ``text`` to the file ``out`` atomically (:func:`atomic_output_file`)."""
    with atomic_output_file(out) as tmp:
        tmp.write_text(text)
    return Path(out)


def relocate(path: str, tmp: Path, out: str | Path) -> str:
    """A path written under the temporary ``tmp``, as it reads once renamed to ``out``."""
    p = Path(path)
    return str(Path(out) / p.relative_to(tmp)) if p.is_relative_to(tmp) else path


def replace_dir(src: Path, dst: Path) -> None:
    """Rename ``src`` to ``dst``, replacing an existing ``dst`` only once ``src`` is complete.

    Raises:
        Interrupted: A signal arrived whose exception a library swallowed
            (:mod:`rrs.core.interrupts`); ``src`` is removed and ``dst`` left as it was.
    """
    try:
        interrupts.raise_pending()
    except Interrupted:
        shutil.rmtree(src, ignore_errors=True)
        raise
    if dst.exists():
        old = temp_sibling(dst, "old")
        os.replace(dst, old)
        os.replace(src, dst)
        shutil.rmtree(old)
    else:
        os.replace(src, dst)
