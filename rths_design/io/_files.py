"""Shared low-level file handling: reading text safely, writing atomically."""

from __future__ import annotations

import errno
import json
import os
import re
import secrets
import stat
import sys
import tomllib
from pathlib import Path

from ..exceptions import FileFormatError
from ._validate import check_digits

__all__ = ["read_bytes", "decode", "read_document", "atomic_write", "check_writable", "check_outputs",
           "set_stdout", "json_dumps", "write_json",
           "MAX_FILE_BYTES", "TEMP_PATTERN"]

#: Largest system or controller file accepted (bytes); larger ones are not plant files.
MAX_FILE_BYTES = 64 * 1024 * 1024


def read_bytes(path) -> bytes:
    """Read a whole file, turning OS errors into a :class:`FileFormatError`.

    Parameters
    ----------
    path : str or Path
        The file; at most :data:`MAX_FILE_BYTES` (64 MiB).

    Returns
    -------
    bytes
        Its content.

    Raises
    ------
    FileFormatError
        The path is a directory, the file is too large, or it cannot be read
        (the message names the file and the OS reason).

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> p = os.path.join(d, "r.csv")
    >>> _ = open(p, "w").write("t,x_c,x_m\\n")
    >>> read_bytes(p)
    b't,x_c,x_m\\n'
    >>> read_bytes(d)
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: ...: is a directory, not a file
    """
    p = Path(path)
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise FileFormatError(str(path), None, "is a directory, not a file")
        if size > MAX_FILE_BYTES:
            raise FileFormatError(str(path), None, f"is larger than {MAX_FILE_BYTES} bytes")
        return p.read_bytes()
    except FileFormatError:
        raise
    except OSError as exc:
        raise FileFormatError(str(path), None, f"cannot be read: {exc.strerror or exc}") from None


def decode(path, data: bytes) -> str:
    """UTF-8 text of ``data`` read from ``path``, a leading byte-order mark dropped.

    Parameters
    ----------
    path : str or Path
        The file the bytes came from (named in the error).
    data : bytes
        The content, e.g. from :func:`read_bytes`.

    Returns
    -------
    str
        The text, without a UTF-8 byte-order mark (spreadsheets write one).

    Raises
    ------
    FileFormatError
        The bytes are not UTF-8 (the message gives the first bad byte and its offset).

    Examples
    --------
    >>> decode("r.csv", b"\\xef\\xbb\\xbft,x_c")
    't,x_c'
    >>> decode("r.csv", b"t,\\xb5m")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: r.csv: is not UTF-8 text (byte 0xb5 at offset 2)
    """
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileFormatError(str(path), None,
                              f"is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
    return text[1:] if text.startswith("\ufeff") else text


def _no_duplicates(path):
    def hook(pairs):
        out = {}
        for k, v in pairs:
            if k in out:
                raise FileFormatError(str(path), k, "is given twice")
            out[k] = v
        return out
    return hook


def _reject_constant(path):
    def hook(name):
        raise FileFormatError(str(path), None, f"contains the non-finite number {name}")
    return hook


def read_document(path, suffix: str | None = None) -> dict:
    """Parse a TOML or JSON file into a dict (JSON: duplicates and NaN/Infinity rejected).

    Parameters
    ----------
    path : str or Path
        The file.
    suffix : {".toml", ".json"}, optional
        The format; default the file's own suffix (any case).

    Returns
    -------
    dict
        The parsed document, not yet validated (the readers of ``rths_design.io`` do that).

    Raises
    ------
    FileFormatError
        The file cannot be read, is not UTF-8, not valid TOML/JSON, nested too deeply, has a
        duplicate JSON key or a non-finite JSON number, is not a JSON object at the top level,
        or has another suffix.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> p = os.path.join(d, "k.json")
    >>> _ = open(p, "w").write('{"fs": 1024, "kind": "none"}')
    >>> read_document(p)
    {'fs': 1024, 'kind': 'none'}
    >>> _ = open(p, "w").write('{"fs": 1024, "fs": 512}')
    >>> read_document(p)
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: ...k.json: [fs] is given twice
    """
    suffix = (suffix or Path(path).suffix).lower()
    text = decode(path, read_bytes(path))
    check_digits(path, text)
    if suffix == ".toml":
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise FileFormatError(str(path), None, f"is not valid TOML: {exc}") from None
        except RecursionError:
            raise FileFormatError(str(path), None, "is nested too deeply") from None
    elif suffix == ".json":
        try:
            doc = json.loads(text, object_pairs_hook=_no_duplicates(path),
                             parse_constant=_reject_constant(path))
        except json.JSONDecodeError as exc:
            raise FileFormatError(str(path), None, f"is not valid JSON: {exc}") from None
        except RecursionError:
            raise FileFormatError(str(path), None, "is nested too deeply") from None
        if not isinstance(doc, dict):
            raise FileFormatError(str(path), None, "must hold a JSON object at the top level")
    else:
        raise FileFormatError(str(path), None, f"has an unsupported type {repr(suffix) if suffix else '(none)'}")
    return doc


#: Temporary files of :func:`atomic_write`: ``.<name>.rths-<pid>-<random>.tmp`` beside the target.
TEMP_PATTERN = re.compile(r"^\.(?P<name>.+)\.rths-(?P<pid>[0-9]{1,10})-[A-Za-z0-9_]+\.tmp$")


def _output_target(path):
    """``(target, stat or None)`` of an output path (a symlink's target), refused if it is a
    directory or a special file."""
    p = Path(path)
    try:
        target = Path(os.path.realpath(p)) if p.is_symlink() else p
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise FileFormatError(str(path), None, f"cannot be written: {exc.strerror or exc}") from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise FileFormatError(str(path), None, "is a directory, not a file")
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise FileFormatError(str(path), None, "is a device, FIFO or socket, not a regular file "
                                               "(name - to write to standard output)")
    return target, st


def check_writable(path) -> None:
    """Refuse, before any work, an output that :func:`atomic_write` could not write: a directory,
    a special file, a directory that does not exist or cannot be written to. ``"-"`` (standard
    output) passes.

    **Decision**: permissions are not guessed. The check creates and removes a temporary file of
    :data:`TEMP_PATTERN` in the target's directory, the first step of the write itself, so
    whatever refuses the write (a read-only or virtual file system such as ``/proc``, a name too
    long once the temporary suffix is added, an ACL, a full inode table) refuses it here. Left
    untested: the rename over an existing file in a sticky directory owned by another user, and
    space for the data (a full disk fails the write, which then leaves the earlier file).

    Parameters
    ----------
    path : str or Path
        The output a command was given.

    Returns
    -------
    None

    Raises
    ------
    FileFormatError
        Naming the file and the reason.

    Examples
    --------
    >>> check_writable("-")
    >>> check_writable("/no/such/dir/out.json")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: /no/such/dir/out.json: cannot be written: no directory /no/such/dir
    >>> check_writable("/proc/out.json")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: /proc/out.json: cannot be written: ...
    """
    if str(path) == "-":
        return
    target, _ = _output_target(path)
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise FileFormatError(str(path), None, f"cannot be written: no directory {directory}")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise FileFormatError(str(path), None, f"cannot be written: the directory {directory} is not writable")
    try:                                    # what the write does first (a killed probe is a stale temporary)
        fd, tmp = _create_temporary(directory, target.name)
    except OSError as exc:
        raise FileFormatError(str(path), None, f"cannot be written: no file can be created in {directory} "
                                               f"({exc.strerror or exc})") from None
    os.close(fd)
    try:
        os.unlink(tmp)
    except OSError:
        pass


def _identity(path) -> tuple:
    """What names a file for :func:`check_outputs`: the directory entry after symbolic links
    (the directory's device and inode, the name), and the file's own device and inode when it
    exists (a hard link, a bind mount, a case-insensitive file system)."""
    real = Path(os.path.realpath(path))
    try:
        st = os.stat(real.parent)
        entry = (st.st_dev, st.st_ino, real.name)
    except OSError:
        entry = (None, None, str(real))
    try:
        st = os.stat(real)
        inode = (st.st_dev, st.st_ino)
    except OSError:
        inode = None
    return entry, inode


def _same(a: tuple, b: tuple) -> bool:
    return a[0] == b[0] or (a[1] is not None and a[1] == b[1])


def check_outputs(outputs, inputs=()) -> None:
    """Refuse, before any work, a set of outputs that cannot all be written as asked: each as
    :func:`check_writable`, two that name the same file, and one that names an input file.

    **Decisions**: two paths name the same file when they reach the same directory entry after
    symbolic links (``a.json``, ``./a.json``, ``d/../a.json``, a link to it), or both reach one
    existing file (a hard link, a bind mount, another case on a case-insensitive file system).
    ``"-"`` (standard output) is no file. An input that does not exist is not compared (its
    reader names it).

    Parameters
    ----------
    outputs : iterable of (str, path)
        ``(label, path)`` of each output, the label as the user gave it (``"--json"``).
    inputs : iterable of (str, path)
        ``(label, path)`` of each input file (``"PLANT"``, ``"--target"``).

    Returns
    -------
    None

    Raises
    ------
    FileFormatError
        Naming the file, both labels and the reason.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> plant = os.path.join(d, "p.toml")
    >>> _ = open(plant, "w").write('[plant]\\nexpr = "1/(s+1)"\\n')
    >>> check_outputs([("--out", os.path.join(d, "k.json")), ("--json", os.path.join(d, "s.json"))],
    ...               [("PLANT", plant)])
    >>> check_outputs([("--out", os.path.join(d, "k.json")), ("--json", os.path.join(d, ".", "k.json"))])
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: ...k.json: is named by both --out and --json (one would overwrite the other)
    >>> check_outputs([("--out", plant)], [("PLANT", plant)])
    Traceback (most recent call last):
    ...
    rths_design.exceptions.FileFormatError: ...p.toml: is both the input PLANT and the output --out (writing it ...
    """
    outputs = [(label, p) for label, p in outputs if p is not None and str(p) != "-"]
    seen = []
    for label, p in outputs:
        ident = _identity(p)
        for other, q, other_ident in seen:
            if _same(ident, other_ident):
                raise FileFormatError(str(p), None, f"is named by both {other} and {label} (one would overwrite "
                                                    "the other)")
        seen.append((label, p, ident))
    for label, p in inputs:
        if p is None or str(p) == "-" or not os.path.exists(p):
            continue
        ident = _identity(p)
        for out, q, out_ident in seen:
            if _same(ident, out_ident):
                raise FileFormatError(str(q), None, f"is both the input {label} and the output {out} (writing it "
                                                    "would replace the input)")
    for _, p in outputs:                # last: the probe creates a file, the comparisons nothing
        check_writable(p)


def atomic_write(path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file, fsync and a rename.

    A reader never sees a half-written file, and an error (or Ctrl-C) leaves any
    earlier file in place. **Decisions**: a new file gets the permissions the
    umask allows (``0666 & ~umask``), an existing one keeps its own; a symbolic
    link is written through to its target (the link stays); a device, FIFO or
    socket is refused (``-`` writes to standard output instead); the data and
    then the directory are fsynced before the call returns; temporary files of
    this pattern (:data:`TEMP_PATTERN`) that a killed run left beside the target
    (their process is gone) are removed.

    Parameters
    ----------
    path : str or Path
        Destination, or ``"-"`` for standard output.
    data : bytes or str
        The content (text is written as UTF-8).

    Returns
    -------
    None

    Raises
    ------
    FileFormatError
        If the file cannot be written (naming it and the reason), or the path is a
        directory or a special file.

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "note.txt")
    >>> atomic_write(p, "x_m in inches\\n")
    >>> open(p).read()
    'x_m in inches\\n'
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if str(path) == "-":
        out = _STDOUT[0] or sys.stdout
        out.flush()
        if hasattr(out, "buffer"):
            out.buffer.write(data)
        else:                                   # a text stream without bytes (a test's capture)
            out.write(data.decode("utf-8"))
        out.flush()
        return
    target, st = _output_target(path)
    directory = target.parent if str(target.parent) else Path(".")
    _remove_stale(directory, target.name)
    try:
        fd, tmp = _create_temporary(directory, target.name)
    except OSError as exc:
        raise FileFormatError(str(path), None, f"cannot be written: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            if st is not None:                 # an existing file keeps its mode; a new one the umask's
                os.fchmod(fh.fileno(), st.st_mode & 0o7777)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise FileFormatError(str(path), None, f"cannot be written: {exc.strerror or exc}") from None
        raise
    _fsync_directory(directory)


_STDOUT = [None]


def set_stdout(stream) -> None:
    """Where an output named ``-`` goes (None: ``sys.stdout``); the CLI sets it when it sends its
    summary to standard error instead.

    Parameters
    ----------
    stream : text stream or None

    Returns
    -------
    None

    Examples
    --------
    >>> set_stdout(None)
    """
    _STDOUT[0] = stream


def _create_temporary(directory: Path, name: str) -> tuple[int, str]:
    """A new temporary file of :data:`TEMP_PATTERN` beside ``name``, created ``0666`` so that the
    kernel applies the umask (``mkstemp`` would make it ``0600``)."""
    for _ in range(100):
        tmp = str(directory / f".{name}.rths-{os.getpid()}-{secrets.token_hex(6)}.tmp")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name")


def _remove_stale(directory: Path, name: str) -> None:
    """Remove ``.name.rths-<pid>-*.tmp`` files whose process is gone (a killed earlier write)."""
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return
    for e in entries:
        m = TEMP_PATTERN.match(e.name)
        if not m or m.group("name") != name or not e.is_file(follow_symlinks=False):
            continue
        pid = int(m.group("pid"))
        if pid == os.getpid():
            continue
        try:
            os.kill(pid, 0)
            continue                       # still running: its write is in progress
        except ProcessLookupError:
            pass
        except (PermissionError, OSError):
            continue                       # someone else's live process
        try:
            os.unlink(e.path)
        except OSError:
            pass


def _fsync_directory(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def json_dumps(doc: dict) -> str:
    """JSON text with finite numbers only, two-space indented, newline-terminated.

    Parameters
    ----------
    doc : dict
        JSON-serializable.

    Returns
    -------
    str
        The text that :func:`write_json` writes.

    Raises
    ------
    ValueError
        ``doc`` holds NaN or an infinity.

    Examples
    --------
    >>> print(json_dumps({"fs": 1024.0, "kind": "none"}), end="")
    {
      "fs": 1024.0,
      "kind": "none"
    }
    >>> json_dumps({"gamma": float("nan")})
    Traceback (most recent call last):
    ...
    ValueError: Out of range float values are not JSON compliant...
    """
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def write_json(path, doc: dict) -> None:
    """Write ``doc`` as JSON (finite numbers only), atomically.

    Parameters
    ----------
    path : str or Path
        Destination.
    doc : dict
        JSON-serializable; NaN and infinity are refused.

    Returns
    -------
    None

    Examples
    --------
    >>> import json, os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "out.json")
    >>> write_json(p, {"limit_hz": 16.4})
    >>> json.load(open(p))
    {'limit_hz': 16.4}
    """
    atomic_write(path, json_dumps(doc))

