"""Reading inputs safely and writing outputs so that no file is ever half-written.

Outputs
    :func:`atomic_file` writes one file to a temporary file in the target's own
    folder, then renames it over the target: a reader (or an interrupted run)
    sees the complete old file or the complete new one. :func:`atomic_directory`
    does the same for a set of files: they are written to a staging folder inside
    the target folder and moved in, all together, with SIGINT, SIGTERM and SIGHUP
    deferred for the few renames, so an interrupt leaves the old set or the new
    set, never a mixture (SIGKILL or a power cut during the renames can). Files of the target folder that the set does not name
    are left alone. :func:`check_output_file` and :func:`check_output_dir`
    validate a path before any work starts, by creating (and removing) a probe
    where the output will go.

Inputs
    :func:`read_text` reads regular files only (never a FIFO, device or socket,
    so it cannot block), up to :data:`MAX_INPUT_BYTES`, as strict UTF-8;
    :func:`read_toml` parses such a file as TOML.

One writer
    :func:`exclusive_lock` holds a lock file in an output folder for a whole
    run (created with ``O_CREAT | O_EXCL``, like git's ``index.lock``).

JSON
    :func:`json_text` is strict JSON: a non-finite number is an error naming
    where it sits, never ``NaN`` or ``Infinity`` in the output.

Every failure is a :class:`~fullcar.errors.FileError` (an ``OSError``) naming
the path, or an :class:`~fullcar.errors.InputError` for a malformed path or TOML text.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import socket
import stat
import sys
import tempfile
import threading
import time
import tomllib
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from fullcar.errors import ArgumentTypeError, FileError, InputError, NumericalError

__all__ = [
    "MAX_INPUT_BYTES",
    "MAX_NESTING",
    "read_bytes",
    "read_text",
    "read_toml",
    "parse_toml",
    "parse_json",
    "check_output_file",
    "check_output_dir",
    "atomic_file",
    "write_text",
    "atomic_directory",
    "remove_stale_staging",
    "json_text",
    "exclusive_lock",
]

#: Largest text input read (model specs, parameter files, transcriptions), bytes.
MAX_INPUT_BYTES = 16 * 2**20
#: Deepest nesting of tables, arrays and objects a TOML or JSON input may have (fullcar's formats use 4).
MAX_NESTING = 32

_HELD_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


def _path_text(path: object, flag: str) -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"{flag}: expected a path (str or os.PathLike), got {type(path).__name__} {path!r}")
    text = os.fspath(path)
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if not text:
        raise InputError(f"{flag}: the path is empty")
    if "\0" in text:
        raise InputError(f"{flag}: the path {text!r} contains a NUL character")
    return text


def _os_error(path: str, doing: str, exc: OSError) -> FileError:
    return FileError(path, f"cannot {doing}: {exc.strerror or exc}", exc.errno)


def read_bytes(path: str | os.PathLike, *, what: str = "input file", limit: int = MAX_INPUT_BYTES) -> bytes:
    """The content of a regular file, at most ``limit`` bytes.

    Parameters
    ----------
    path : str or path-like
        The file to read.
    what : str
        What the file is, for messages ("parameter file").
    limit : int
        Largest size read, bytes.

    Returns
    -------
    bytes
        The whole content.

    Raises
    ------
    FileError
        Missing, a folder, not a regular file (FIFO, device, socket: never
        opened, so never blocks), larger than ``limit``, or unreadable.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.files import read_bytes
    >>> _ = Path("data.bin").write_bytes(bytes(range(4)))
    >>> read_bytes("data.bin")
    b'\\x00\\x01\\x02\\x03'
    >>> read_bytes("data.bin", limit=3)
    Traceback (most recent call last):
    ...
    fullcar.errors.FileError: data.bin: is 4 bytes; a input file may be at most 3 bytes
    >>> read_bytes(".", what="parameter file")
    Traceback (most recent call last):
    ...
    fullcar.errors.FileError: .: is a folder, not a parameter file
    """
    text = _path_text(path, what)
    try:
        info = os.stat(text)
    except FileNotFoundError:
        raise FileError(text, f"no such {what}", 2) from None
    except OSError as exc:
        raise _os_error(text, "read it", exc) from None
    if stat.S_ISDIR(info.st_mode):
        raise FileError(text, f"is a folder, not a {what}")
    if not stat.S_ISREG(info.st_mode):
        raise FileError(text, f"is not a regular file (a pipe, device or socket); give a {what} stored on disk")
    if info.st_size > limit:
        raise FileError(text, f"is {info.st_size} bytes; a {what} may be at most {limit} bytes")
    try:
        # O_NONBLOCK: should the path have become a FIFO since the stat, open must not wait for a writer.
        fd = os.open(text, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise _os_error(text, "read it", exc) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise FileError(text, f"is not a regular file (a pipe, device or socket); give a {what} stored on disk")
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        if isinstance(exc, FileError):
            raise
        raise _os_error(text, "read it", exc) from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > limit:
        raise FileError(text, f"is larger than {limit} bytes, the most a {what} may hold")
    return data


def read_text(path: str | os.PathLike, *, what: str = "input file", limit: int = MAX_INPUT_BYTES) -> str:
    """The text of a regular file, as strict UTF-8 (a leading BOM dropped); see :func:`read_bytes`.

    Parameters
    ----------
    path, what, limit
        As in :func:`read_bytes`; the file must hold UTF-8 text.

    Returns
    -------
    str
        The decoded text, without a leading byte-order mark.

    Raises
    ------
    FileError
        As :func:`read_bytes`, or the content is not UTF-8 (the message names the byte and offset).

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.files import read_text
    >>> _ = Path("spec.toml").write_bytes("\\ufeffm = 1.5  # kg\\n".encode("utf-8"))
    >>> read_text("spec.toml")
    'm = 1.5  # kg\\n'
    >>> _ = Path("latin1.txt").write_bytes("m = 1,5 kg \\u00b5".encode("latin-1"))
    >>> read_text("latin1.txt")
    Traceback (most recent call last):
    ...
    fullcar.errors.FileError: latin1.txt: is not UTF-8 text (byte 0xb5 at offset 11)
    """
    data = read_bytes(path, what=what, limit=limit)
    try:
        content = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError(os.fspath(path), f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
    return content.removeprefix("\ufeff")


def read_toml(path: str | os.PathLike, heading: str, text: str | None = None) -> dict:
    """The TOML table in file ``path`` (or in ``text``).

    A file that cannot be read (missing, a folder, a FIFO or device, too large,
    not UTF-8) raises :class:`~fullcar.errors.FileError` (:func:`read_text`);
    bad TOML syntax raises an :class:`~fullcar.errors.InputError` that lists
    the one problem under ``heading`` and names the file.

    Parameters
    ----------
    path : str or path-like
        The file, or the name to show for ``text``.
    heading : str
        What a problem is about, e.g. "problem(s) in the control scheme"
        (:meth:`~fullcar.errors.FullcarError.from_problems`).
    text : str, optional
        TOML text to parse instead of reading ``path``.

    Returns
    -------
    dict
        The parsed table.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.files import read_toml
    >>> _ = Path("mine.toml").write_text('[actuator]\\ntime_constant = 0.005  # s\\n')
    >>> read_toml("mine.toml", "problem(s) in the control scheme")
    {'actuator': {'time_constant': 0.005}}
    >>> read_toml("bad.toml", "problem(s) in the control scheme", text="[actuator\\n")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: bad.toml: 1 problem(s) in the control scheme:...not valid TOML: ...
    """
    source = str(path) if path is not None else "<text>"
    if text is None:
        text = read_text(path, what="TOML file")
    return parse_toml(text, source, heading)


def _deeper_than(value: object, limit: int) -> bool:
    """Whether dicts and lists nest in ``value`` more than ``limit`` deep (no recursion: any depth is safe)."""
    stack = [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (dict, list)):
            if depth >= limit:
                return True
            stack.extend((child, depth + 1) for child in (item.values() if isinstance(item, dict) else item))
    return False


def _parsed(load, syntax_error, text: str, invalid, deep: Exception):
    """``load(text)``, nested at most :data:`MAX_NESTING` deep; ``invalid(exc)`` or ``deep`` raised otherwise."""
    if not isinstance(text, str):
        raise ArgumentTypeError(f"text: expected the document as a str, got {type(text).__name__}")
    try:
        data = load(text)
    except syntax_error as exc:
        raise invalid(exc) from None
    except RecursionError:  # the parser's own stack, far past the limit
        raise deep from None
    if _deeper_than(data, MAX_NESTING):
        raise deep
    return data


def parse_toml(text: str, source: str, heading: str) -> dict:
    """TOML text as a table, or one :class:`~fullcar.errors.InputError` (invalid, or nested too deep).

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Where it came from, for the message (a path).
    heading : str
        What the problems are about ("problem(s) in the control scheme").

    Returns
    -------
    dict
        The parsed table, nested at most :data:`MAX_NESTING` deep.

    Examples
    --------
    >>> from fullcar.files import parse_toml
    >>> parse_toml("a = [[1]]", "mine.toml", "problem(s)")
    {'a': [[1]]}
    >>> parse_toml("a = " + "[" * 3000 + "]" * 3000, "deep.toml", "problem(s)")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: deep.toml: 1 problem(s):...nested more than 32 tables or arrays deep...
    """
    deep = f"nested more than {MAX_NESTING} tables or arrays deep (fullcar's formats need 4)"
    return _parsed(tomllib.loads, tomllib.TOMLDecodeError, text,
                   lambda exc: InputError.from_problems(source, [f"not valid TOML: {exc}"], heading),
                   InputError.from_problems(source, [deep], heading))


def parse_json(text: str, source: str, what: str) -> object:
    """JSON text as Python data, refused as :func:`parse_toml` refuses TOML; ``what`` the file should be.

    Parameters
    ----------
    text, source
        As in :func:`parse_toml`.
    what : str
        The kind of file, for the message ("controller file").

    Returns
    -------
    object
        The parsed value.

    Examples
    --------
    >>> from fullcar.files import parse_json
    >>> parse_json("[" * 5000 + "]" * 5000, "deep.json", "controller file")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: deep.json: not a controller file: nested more than 32 objects or arrays deep
    """
    return _parsed(json.loads, json.JSONDecodeError, text,
                   lambda exc: InputError(f"{source}: not a {what} (JSON: {exc})"),
                   InputError(f"{source}: not a {what}: nested more than {MAX_NESTING} objects or arrays deep"))


def _probe_file(folder: Path, shown: str, name: str) -> None:
    """Create and remove a file in ``folder``: the one test of writability that
    also catches read-only file systems, quotas and ACLs."""
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=f".{name[:40]}.", suffix=".probe")
    except OSError as exc:
        raise FileError(shown, f"cannot write in the folder {folder}: {exc.strerror or exc}", exc.errno) from None
    os.close(fd)
    os.unlink(probe)


def check_output_file(path: str | os.PathLike, *, flag: str = "-o", suffixes: Sequence[str] | None = None) -> Path:
    """Validate an output file before any work; returns the path to write (symlinks resolved).

    The file may exist (a regular, writable file: it will be replaced) or not;
    its folder must exist and be writable.

    Parameters
    ----------
    path : str or path-like
        The output file.
    flag : str
        The command-line flag or argument that named it, for messages.
    suffixes : sequence of str, optional
        Allowed file types by name, lower case (e.g. ``(".png", ".pdf")``);
        default any.

    Returns
    -------
    pathlib.Path
        The absolute path to write, symlinks resolved.

    Raises
    ------
    FileError
        The path is a folder, a device, pipe or socket, read-only, or its
        folder is missing or not writable.
    InputError
        The file type is not among ``suffixes``, or the path is empty.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.files import check_output_file
    >>> check_output_file("fig.png", suffixes=(".png", ".pdf")) == Path("fig.png").resolve()
    True
    >>> check_output_file("fig.svg", suffixes=(".png", ".pdf"))
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: -o fig.svg: the file type '.svg' is not supported; use one of .png, .pdf
    >>> check_output_file("missing/fig.png")
    Traceback (most recent call last):
    ...
    fullcar.errors.FileError: missing/fig.png: the folder .../missing does not exist; create it first
    """
    text, target = _output_target(path, flag, suffixes)
    _probe_file(target.parent, text, target.name)
    return target


def _output_target(path, flag: str, suffixes) -> tuple[str, Path]:
    """(the path as given, the resolved path) of an output file that passes :func:`check_output_file`'s checks,
    all but the writability probe."""
    text = _path_text(path, flag)
    target = Path(os.path.realpath(text))
    if suffixes is not None and target.suffix.lower() not in suffixes:
        raise InputError(f"{flag} {text}: the file type {target.suffix or '(none)'!r} is not supported; "
                         f"use one of {', '.join(suffixes)}")
    try:
        info = os.stat(target)
    except FileNotFoundError:
        info = None
    except OSError as exc:
        raise _os_error(text, "write it", exc) from None
    if info is not None:
        if stat.S_ISDIR(info.st_mode):
            raise FileError(text, f"is a folder; {flag} needs a file name, e.g. {os.path.join(text, 'out' + (target.suffix or '.txt'))}")
        if not stat.S_ISREG(info.st_mode):
            raise FileError(text, f"is not a regular file (a device, pipe or socket); omit {flag} to write to standard output")
        if not os.access(target, os.W_OK):
            raise FileError(text, "is read-only; give another file or make it writable", 13)
    folder = target.parent
    if not folder.exists():
        raise FileError(text, f"the folder {folder} does not exist; create it first", 2)
    if not folder.is_dir():
        raise FileError(text, f"{folder} is not a folder", 20)
    return text, target


def check_output_dir(path: str | os.PathLike, *, flag: str = "-o") -> Path:
    """Validate an output folder before any work; returns its resolved path.

    The folder may exist (it must be a writable folder) or not (the nearest
    existing parent must be a writable folder; the folder is created when the
    results are written).

    Parameters
    ----------
    path : str or path-like
        The output folder.
    flag : str
        As in :func:`check_output_file`.

    Returns
    -------
    pathlib.Path
        The absolute folder path, symlinks resolved; it is not created here.

    Raises
    ------
    FileError
        The path is a file, or the folder (or its nearest existing parent) is
        not writable.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.files import check_output_dir
    >>> folder = check_output_dir("results/run1")
    >>> folder == Path("results/run1").resolve(), folder.exists()
    (True, False)
    >>> _ = Path("notes.txt").write_text("x")
    >>> check_output_dir("notes.txt")
    Traceback (most recent call last):
    ...
    fullcar.errors.FileError: notes.txt: is a file, not a folder; -o needs a folder
    """
    text = _path_text(path, flag)
    target = Path(os.path.realpath(text))
    if target.exists():
        if not target.is_dir():
            raise FileError(text, f"is a file, not a folder; {flag} needs a folder", 17)
        _probe_file(target, text, "fullcar")
        return target
    ancestor = target.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise FileError(text, f"{ancestor} is a file, so the folder cannot be created", 20)
    _probe_file(ancestor, text, "fullcar")
    return target


def _new_file_mode(target: Path) -> int:
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        umask = os.umask(0o022)
        os.umask(umask)
        return 0o666 & ~umask


@contextmanager
def atomic_file(path: str | os.PathLike, mode: str = "w", *, flag: str = "-o", encoding: str = "utf-8",
                newline: str | None = None, suffixes: Sequence[str] | None = None) -> Iterator:
    """Open a temporary file beside ``path`` for writing; on success it replaces ``path``.

    On any exception (including KeyboardInterrupt) the temporary file is
    removed and ``path`` is untouched. A replaced file keeps its permissions.

    Parameters
    ----------
    path : str or path-like
        The file to write (checked first by :func:`check_output_file`).
    mode : {"w", "wb"}
        Text or binary.
    flag : str
        The command-line flag or argument that named the path, for messages.
    encoding : str
        Text encoding (mode ``"w"``).
    newline : str, optional
        As for :func:`open` (mode ``"w"``); ``""`` for CSV writers.
    suffixes : sequence of str, optional
        Allowed file types by name (see :func:`check_output_file`).

    Yields
    ------
    file object
        The open temporary file; write the whole content to it.

    Examples
    --------
    A block that fails leaves the old content, and no temporary file:

    >>> import os
    >>> from pathlib import Path
    >>> from fullcar.files import atomic_file
    >>> with atomic_file("table.csv", newline="") as handle:
    ...     _ = handle.write("f [Hz],psd [m^2/s^4/Hz]\\n1.0,0.25\\n")
    >>> try:
    ...     with atomic_file("table.csv") as handle:
    ...         _ = handle.write("f [Hz]\\n")
    ...         raise KeyboardInterrupt
    ... except KeyboardInterrupt:
    ...     pass
    >>> Path("table.csv").read_text().splitlines()[1], [n for n in os.listdir(".") if "table" in n]
    ('1.0,0.25', ['table.csv'])
    """
    if mode not in ("w", "wb"):
        raise InputError(f"mode: must be 'w' or 'wb', got {mode!r}")
    # The temporary file is the writability probe of check_output_file, made once.
    shown, target = _output_target(path, flag, suffixes)
    try:
        fd, temp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name[:40]}.", suffix=".tmp")
    except OSError as exc:
        raise FileError(shown, f"cannot write in the folder {target.parent}: {exc.strerror or exc}", exc.errno) from None
    try:
        kwargs = {} if mode == "wb" else {"encoding": encoding, "newline": newline}
        with os.fdopen(fd, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temp, _new_file_mode(target))
        os.replace(temp, target)
    except OSError as exc:
        _remove(temp)
        if isinstance(exc, FileError):
            raise
        raise _os_error(shown, f"write it in the folder {target.parent}", exc) from None
    except BaseException:
        _remove(temp)
        raise


def _remove(path: str | Path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def write_text(path: str | os.PathLike, text: str, *, flag: str = "-o", suffixes: Sequence[str] | None = None) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path written.

    Parameters
    ----------
    path : str or path-like
        The file to write (see :func:`atomic_file`).
    text : str
        The whole content.
    flag : str
        The command-line flag or argument that named the path, for messages.
    suffixes : sequence of str, optional
        Allowed file types by name (see :func:`check_output_file`).

    Returns
    -------
    pathlib.Path
        ``path``, as given.

    Examples
    --------
    >>> from fullcar.files import write_text
    >>> path = write_text("report.md", "# Report\\n")
    >>> path.name, path.read_text(encoding="utf-8")
    ('report.md', '# Report\\n')
    """
    with atomic_file(path, "w", flag=flag, suffixes=suffixes) as handle:
        handle.write(text)
    return Path(path)


@contextmanager
def atomic_directory(path: str | os.PathLike, *, flag: str = "-o") -> Iterator[Path]:
    """A staging folder whose files replace their namesakes in ``path`` as a set.

    Write the outputs into the folder yielded; when the block ends without an
    exception they are moved into ``path`` (created if missing) together, with
    interrupts held back for the renames. On an exception the staging folder
    is removed and ``path`` keeps its old files. Should a target name be taken
    by a folder or a non-regular file, nothing is moved: the new files are kept
    in a folder beside the old ones and the :class:`FileError` names it.

    Parameters
    ----------
    path : str or path-like
        The output folder (checked first by :func:`check_output_dir`).
    flag : str
        The command-line flag or argument that named it, for messages.

    Yields
    ------
    pathlib.Path
        The staging folder (inside ``path``) to write the new files into.

    Examples
    --------
    >>> import os
    >>> from fullcar.files import atomic_directory
    >>> with atomic_directory("out") as staging:
    ...     _ = (staging / "a.csv").write_text("1\\n")
    ...     _ = (staging / "b.csv").write_text("2\\n")
    >>> sorted(os.listdir("out"))
    ['a.csv', 'b.csv']
    >>> try:
    ...     with atomic_directory("out") as staging:
    ...         _ = (staging / "a.csv").write_text("new\\n")
    ...         raise RuntimeError("the run failed half-way")
    ... except RuntimeError:
    ...     pass
    >>> sorted(os.listdir("out")), open("out/a.csv").read()
    (['a.csv', 'b.csv'], '1\\n')
    """
    target = check_output_dir(path, flag=flag)
    shown = os.fspath(path)
    created = not target.exists()
    try:
        target.mkdir(parents=True, exist_ok=True)
        remove_stale_staging(target)
        staging = Path(tempfile.mkdtemp(prefix=_staging_prefix(), dir=target))
    except OSError as exc:
        raise _os_error(shown, "create the folder", exc) from None
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        if created:
            try:
                target.rmdir()
            except OSError:
                pass
        raise
    _commit(staging, target, shown)


#: A staging folder's name: the process and host that write it, then mkdtemp's random part.
_STAGING = re.compile(r"^\.fullcar-new-(?:(?P<pid>\d+)@(?P<host>[A-Za-z0-9._]+)-)?[A-Za-z0-9_]+$")
#: Staging folders named without a process (written by earlier versions) are stale after this long, s.
_UNNAMED_STAGING_AGE = 3600.0


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9.]", "_", socket.gethostname())[:40] or "host"


def _staging_prefix() -> str:
    return f".fullcar-new-{os.getpid()}@{_host()}-"


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it runs, as another user
        return True
    return True


def remove_stale_staging(folder: str | os.PathLike) -> list[Path]:
    """Remove the staging folders that killed runs left in ``folder``; returns those removed.

    :func:`atomic_directory` names its staging folder after the process and
    host that write it (``.fullcar-new-<pid>@<host>-<random>``). A run killed
    by SIGKILL or a power cut leaves it behind; the next run into the same
    folder removes every one whose process no longer runs on this host. A
    folder of another host, or of a live process, is left alone; one without
    a process in its name (from an earlier version) is removed once it is
    an hour old. Links are never followed.

    Parameters
    ----------
    folder : str or path-like
        An output folder.

    Returns
    -------
    list of pathlib.Path
        The staging folders removed.

    Examples
    --------
    A folder left by process 999999999 of this host (no such process runs):

    >>> import os
    >>> from pathlib import Path
    >>> from fullcar import files
    >>> from fullcar.files import remove_stale_staging
    >>> ours = files._staging_prefix()  # .fullcar-new-<this pid>@<this host>-
    >>> leftover = Path("out") / (ours.replace(f"-{os.getpid()}@", "-999999999@") + "abc123")
    >>> leftover.mkdir(parents=True)
    >>> [p.name.startswith(".fullcar-new-999999999@") for p in remove_stale_staging("out")], leftover.exists()
    ([True], False)
    """
    removed = []
    host = _host()
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        match = _STAGING.match(entry.name)
        if not match or not entry.is_dir(follow_symlinks=False):
            continue
        if match["pid"] is not None:
            stale = match["host"] == host and not _running(int(match["pid"]))
        else:
            try:
                stale = time.time() - entry.stat(follow_symlinks=False).st_mtime > _UNNAMED_STAGING_AGE
            except OSError:
                stale = False
        if stale:
            shutil.rmtree(entry.path, ignore_errors=True)
            removed.append(Path(entry.path))
    return removed


def _commit(staging: Path, target: Path, shown: str) -> None:
    files = sorted(p.relative_to(staging) for p in staging.rglob("*") if not p.is_dir())
    blocked = []
    for rel in files:
        dest = target / rel
        if dest.is_symlink() or (dest.exists() and not dest.is_file()) or any(
                (target / parent).exists() and not (target / parent).is_dir() for parent in rel.parents if parent.parts):
            blocked.append(str(rel))
    if blocked:
        kept = target / time.strftime("fullcar-new-%Y%m%d-%H%M%S")
        try:
            staging.rename(kept)
        except OSError:
            kept = staging
        raise FileError(shown, f"cannot replace {', '.join(blocked)}: not a regular file; nothing was replaced, "
                               f"the new files are in {kept}")
    held = _hold_signals()
    try:
        for rel in files:
            (target / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(staging / rel, target / rel)
        shutil.rmtree(staging, ignore_errors=True)
    except OSError as exc:
        raise FileError(shown, f"cannot move the new files in: {exc.strerror or exc}; the files not yet moved "
                               f"are in {staging}", exc.errno) from None
    finally:
        _release_signals(held)


def _hold_signals():
    """Defer SIGINT, SIGTERM and SIGHUP: record them instead of acting on them.

    Python runs signal handlers in the main thread whichever thread the kernel
    delivered the signal to (NumPy's BLAS threads included), so replacing the
    handlers defers them reliably where a thread's signal mask would not.
    Outside the main thread handlers cannot be set, and nothing is deferred.
    """
    if threading.current_thread() is not threading.main_thread():
        return None
    pending: list[int] = []
    previous = {}
    for signum in _HELD_SIGNALS:
        try:
            previous[signum] = signal.signal(signum, lambda number, frame: pending.append(number))
        except (ValueError, OSError):
            continue
    return previous, pending


def _release_signals(held) -> None:
    """Restore the handlers, then act on each deferred signal as it would have been acted on."""
    if held is None:
        return
    previous, pending = held
    for signum, handler in previous.items():
        signal.signal(signum, handler)
    for signum in dict.fromkeys(pending):
        handler = previous.get(signum)
        if callable(handler):
            handler(signum, None)
        elif handler != signal.SIG_IGN:
            os.kill(os.getpid(), signum)  # the default action, now that the set is in place


def _first_non_finite(value: object, where: str = "") -> tuple[str, float] | None:
    if isinstance(value, float):
        return None if math.isfinite(value) else (where or "value", value)
    if isinstance(value, dict):
        for key, item in value.items():
            found = _first_non_finite(item, f"{where}.{key}" if where else str(key))
            if found:
                return found
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            found = _first_non_finite(item, f"{where}[{index}]")
            if found:
                return found
    return None


def json_text(payload: object, *, what: str = "JSON output", indent: int | None = 2) -> str:
    """``payload`` as strict JSON text (ending in a newline).

    Parameters
    ----------
    payload : object
        JSON-serialisable data (dicts, lists, str, int, finite float, bool, None).
    what : str
        What the document is, for messages ("controller file").
    indent : int, optional
        As for :func:`json.dumps`; None for one line.

    Returns
    -------
    str
        The JSON text, with a final newline.

    Raises
    ------
    NumericalError
        A float in ``payload`` is NaN or infinite; the message names where.

    Examples
    --------
    >>> from fullcar.files import json_text
    >>> json_text({"speed_m_per_s": 20.0}, indent=None)
    '{"speed_m_per_s": 20.0}\\n'
    >>> json_text({"margins": {"gain": [0.5, float("inf")]}})
    Traceback (most recent call last):
    ...
    fullcar.errors.NumericalError: JSON output: margins.gain[1] = inf is not finite, ...
    """
    found = _first_non_finite(payload)
    if found:
        raise NumericalError(f"{what}: {found[0]} = {found[1]} is not finite, and strict JSON has no NaN or "
                             "Infinity; the inputs give a result that double precision cannot hold")
    return json.dumps(payload, indent=indent, allow_nan=False) + "\n"


#: The lock file :func:`exclusive_lock` holds in a folder (a dot name: Parquet readers skip it).
LOCK_NAME = ".fullcar.lock"
#: A lock file still empty this long after it was made is a crash's leftover: a holder writes it at once.
_EMPTY_LOCK_SECONDS = 10.0


def _lock_holder(lock: Path) -> tuple[dict, bool]:
    """(what the lock file says, whether its holder is gone): a process of this host that no longer runs."""
    # The holder creates the file, then writes into it: an empty file a few ms old is still being written.
    for _ in range(20):
        try:
            fd = os.open(lock, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
            try:
                text = os.read(fd, 4096).decode("utf-8", errors="replace")
                age = time.time() - os.fstat(fd).st_mtime
            finally:
                os.close(fd)
        except FileNotFoundError:
            return {}, True  # released meanwhile
        if text or age > 0.1:
            break
        time.sleep(0.005)
    try:
        holder = json.loads(text)
        pid = holder["pid"]
        if not isinstance(holder, dict) or isinstance(pid, bool) or not isinstance(pid, int) or pid <= 0:
            raise ValueError
    except (ValueError, KeyError, TypeError):
        return {"text": text[:80]}, age > _EMPTY_LOCK_SECONDS
    if holder.get("host") != socket.gethostname():
        return holder, False  # another machine's process: its state cannot be seen from here
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return holder, True
    except OSError:
        pass  # it exists (another user's)
    return holder, False


def _describe(holder: dict) -> str:
    if "pid" not in holder:
        return f"an unknown process (the lock reads {holder.get('text', '')!r})"
    return (f"process {holder['pid']} on {holder.get('host', '?')}, started {holder.get('started', '?')}"
            + (f" ({holder['command']})" if holder.get("command") else ""))


def _clear_stale(lock: Path, seen: os.stat_result, notify) -> None:
    """Remove a dead holder's lock, unless another run cleared and retook it first (a breaker lock orders them)."""
    breaker = lock.with_name(lock.name + ".break")
    try:
        fd = os.open(breaker, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        try:
            if time.time() - breaker.stat().st_mtime > _EMPTY_LOCK_SECONDS:
                breaker.unlink()  # a breaker is held for microseconds: this one's holder died
        except OSError:
            pass
        return
    try:
        now = os.lstat(lock)
        if (now.st_ino, now.st_dev, now.st_mtime_ns) == (seen.st_ino, seen.st_dev, seen.st_mtime_ns):
            holder, gone = _lock_holder(lock)
            if gone:
                lock.unlink()
                if notify:
                    notify(f"{lock}: removed the stale lock of {_describe(holder)}, which no longer runs")
    except FileNotFoundError:
        pass
    finally:
        os.close(fd)
        _remove(breaker)


@contextmanager
def exclusive_lock(folder: str | os.PathLike, *, flag: str = "-o", notify=None) -> Iterator[Path]:
    """Be the one writer of ``folder`` for the block: hold ``folder/.fullcar.lock``.

    The lock file is created with ``O_CREAT | O_EXCL`` (it exists, or this
    call made it: two runs never both succeed), holds the holder's pid, host,
    start time and command line, and is removed when the block ends, by
    success, an exception, SIGINT or SIGTERM (which the command line turns
    into exceptions). A lock left by a killed run (SIGKILL, a power cut) is
    recognised as stale when its process no longer runs on this host, and
    removed, with a note to ``notify``. ``folder`` is created if missing, and
    removed again at the end if it is still empty.

    Parameters
    ----------
    folder : str or path-like
        The output folder (checked first by :func:`check_output_dir`).
    flag : str
        The command-line flag or argument that named it, for messages.
    notify : callable, optional
        Called with one line when a stale lock is removed (e.g. ``print``).

    Yields
    ------
    pathlib.Path
        The lock file.

    Raises
    ------
    FileError
        Another run holds the lock: the message names its process, host,
        start time and command, and the file to remove if that process is gone.

    Examples
    --------
    >>> from fullcar.files import exclusive_lock
    >>> with exclusive_lock("results") as lock:
    ...     try:
    ...         with exclusive_lock("results"):
    ...             pass
    ...     except FileError as exc:
    ...         print(str(exc).split(":")[1].strip())
    is in use by another fullcar run
    >>> lock.exists()
    False
    """
    target = check_output_dir(folder, flag=flag)
    shown = os.fspath(folder)
    created = not target.exists()
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _os_error(shown, "create the folder", exc) from None
    lock = target / LOCK_NAME
    for attempt in range(3):
        try:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o644)
            break
        except FileExistsError:
            try:
                seen = os.lstat(lock)
            except FileNotFoundError:
                continue
            if not stat.S_ISREG(seen.st_mode):
                raise FileError(shown, f"{lock} is not a regular file (a link, folder or device), so it is not "
                                       "fullcar's lock file; remove it") from None
            holder, gone = _lock_holder(lock)
            if gone and attempt < 2:
                _clear_stale(lock, seen, notify)
                continue
            raise FileError(shown, f"is in use by another fullcar run: {_describe(holder)}; wait for it to end, "
                                   f"or, if that process is gone, remove {lock}") from None
        except OSError as exc:
            raise _os_error(shown, "create its lock file", exc) from None
    else:
        raise FileError(shown, f"its lock file {lock} keeps changing hands; try again")
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    info = {"pid": os.getpid(), "host": socket.gethostname(), "started": started,
            "command": " ".join(sys.argv)[:200]}
    try:
        os.write(fd, json.dumps(info).encode())
        mine = os.fstat(fd)
    finally:
        os.close(fd)
    try:
        yield lock
    finally:
        try:
            now = os.lstat(lock)
            if (now.st_ino, now.st_dev) == (mine.st_ino, mine.st_dev):
                os.unlink(lock)
        except OSError:
            pass
        if created:
            try:
                target.rmdir()
            except OSError:
                pass  # it holds the outputs
