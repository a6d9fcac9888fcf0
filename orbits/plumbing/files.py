"""Generated files: the output layer (checked paths, safe writes) and ``#`` provenance headers.

Every table and plot the package writes goes through :func:`atomic_write_group` (or
:func:`atomic_write_bytes`, :func:`atomic_write_text` for one file).  Each path is examined
first (:func:`inspect_output`) and written by the rule that keeps the user's data:

* a new path, or an existing regular file with one name: **atomically**, a temporary file
  (``.tmp-*``) in the same directory, flushed to disk and moved into place with
  ``os.replace``, so an interrupted run never leaves a half-written file at the target (an
  existing file stays as it was).  The new file keeps the permission bits of the file it
  replaces (and its owner and group where the user may set them); a new file gets
  ``0666 & ~umask``.  A symlink to a regular file stays a link: its final target is replaced.
* anything a rename would destroy: **in place** (opened for writing, no temporary file):
  a FIFO, a character device (``/dev/null``, a terminal), a file reached through a
  ``/proc/self/fd`` link, a file that is this process's stdout or stderr (written through
  that descriptor, after what was printed), and a regular file with several hard links
  (a rename would cut it from its other names; it is written from offset 0 and truncated,
  with the space beyond its old end reserved first and Ctrl-C and SIGTERM deferred during the
  write, so only SIGKILL or a failing disk can leave it partial).

Refused: two paths of one group that are the same file (however spelt: ``./a``, a symlink, a
hard link), an existing file that is write-protected (no write bit for anyone, which refuses
root too, or not writable by this user), a block device, a socket and a directory.  Every
error is an :class:`OutputError` naming the path as the caller gave it.

Files that belong together are written as a group: every temporary file first, then the
in-place writes, then the renames with Ctrl-C, SIGTERM and SIGHUP deferred until the last is
done.  A signal that raises (Ctrl-C; SIGTERM and SIGHUP under the command-line entry, which
makes them raise) removes every temporary file; a signal left at its default action (SIGTERM
in a library caller that installed no handler, SIGKILL) cannot clean up and may leave
``.tmp-*`` files, never a partial target.
"""

from dataclasses import dataclass
import errno
import importlib.metadata
import os
import signal
import stat
import secrets
import sys

from .errors import InputError


def package_version():
    """Installed version of ``l4orbits`` ('unknown' when running from an uninstalled tree)."""
    try:
        return importlib.metadata.version("l4orbits")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


class OutputError(OSError):
    """An output that could not be written: ``filename`` is the path as the caller gave it,
    ``strerror`` the reason (the operating system's, or the layer's own refusal)."""

    def __str__(self):
        return f"cannot write {self.filename!r}: {self.strerror}"


def _output_error(path, exc):
    """``exc`` (an OSError from any step of a write) as an :class:`OutputError` on ``path``."""
    if isinstance(exc, OutputError):
        return exc
    return OutputError(exc.errno, exc.strerror or str(exc) or type(exc).__name__, path)


@dataclass(frozen=True)
class Output:
    """What :func:`inspect_output` found at one output path.

    Attributes
    ----------
    path : str
        The path as given (the one every message names).
    target : str
        Where the bytes go: the path, or the final target of its symlinks.
    how : str
        ``'atomic'`` (temporary file and rename), ``'in-place'`` (opened for writing),
        ``'descriptor'`` (the file is this process's stdout or stderr: written through it)
        or ``'refused'`` (a directory).
    existing : os.stat_result or None
        The file found there (symlinks followed), None for a new path.
    identity : tuple
        ``(st_dev, st_ino)`` of an existing file, ``('new', realpath)`` of a new one: two
        outputs with the same identity are the same file.
    descriptor : int or None
        1 or 2 when ``how == 'descriptor'``.
    """

    path: str
    target: str
    how: str
    existing: object
    identity: tuple
    descriptor: object = None

    @property
    def kind(self):
        """'new', 'file', 'fifo', 'character device', 'block device', 'socket' or
        'directory'."""
        if self.existing is None:
            return "new"
        mode = self.existing.st_mode
        for test, name in ((stat.S_ISREG, "file"), (stat.S_ISFIFO, "fifo"),
                           (stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"),
                           (stat.S_ISSOCK, "socket"), (stat.S_ISDIR, "directory")):
            if test(mode):
                return name
        return "special file"


def _standard_stream(st):
    """1 or 2 when ``st`` is the file open as this process's stdout or stderr, else None."""
    for fd in (1, 2):
        try:
            other = os.fstat(fd)
        except OSError:
            continue
        if (other.st_dev, other.st_ino) == (st.st_dev, st.st_ino):
            return fd
    return None


def inspect_output(path):
    """Examine an output path (nothing is created or written): see :class:`Output`.

    Raises
    ------
    OutputError
        A path that cannot be examined (a symlink loop, a directory on the way that cannot
        be searched), naming ``path``.
    """
    path = os.fspath(path)
    try:
        st = os.stat(path)  # symlinks (and /proc/self/fd links) followed
    except (FileNotFoundError, NotADirectoryError):
        st = None  # a new path, a dangling symlink, or a parent that is not a directory
    except OSError as exc:
        raise _output_error(path, exc) from None
    real = os.path.realpath(path)
    if st is None:
        # a dangling symlink gets its target created, as the shell's '>' does
        return Output(path, real, "atomic", None, ("new", real))
    identity = (st.st_dev, st.st_ino)
    if stat.S_ISDIR(st.st_mode):
        return Output(path, real, "refused", st, identity)
    fd = _standard_stream(st)
    if fd is not None:
        return Output(path, path, "descriptor", st, identity, fd)
    if not stat.S_ISREG(st.st_mode):
        return Output(path, path, "in-place", st, identity)
    try:
        named = os.stat(real)
    except OSError:
        named = None
    if st.st_nlink > 1 or named is None or (named.st_dev, named.st_ino) != identity:
        # hard-linked, or reachable only through a /proc link (no directory entry to rename)
        return Output(path, path, "in-place", st, identity)
    return Output(path, real, "atomic", st, identity)


def refusal(output):
    """Why ``output`` (an :class:`Output`) must not be written, or None.

    A directory, a block device, a socket or an unknown kind of file; an existing file with
    no write bit for anyone (which root could write: the protection is meant for root too)
    or that this user may not write.
    """
    kind = output.kind
    if kind in ("directory", "block device", "socket", "special file"):
        return f"it is a {kind}, not a file to write"
    if output.existing is None or output.how == "descriptor":
        return None
    if not output.existing.st_mode & 0o222 or not os.access(output.path, os.W_OK):
        return "the file is write-protected"
    return None


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Signals deferred where an interruption would leave a temporary file unrecorded or a
#: group half renamed (raised once unblocked, by whatever handler the process has).
DEFERRED = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGHUP})


def _block_signals():
    """Defer :data:`DEFERRED` (restored by :func:`_restore`)."""
    if hasattr(signal, "pthread_sigmask"):
        return signal.pthread_sigmask(signal.SIG_BLOCK, DEFERRED)
    return None


def _restore(mask):
    if mask is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a deferred signal is raised here


def _write_all(fd, data):
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _keep_owner_and_mode(fd, existing):
    """Give the temporary file the permission bits of the file it replaces (set-id and
    sticky bits dropped) and, where this user may, its owner and group."""
    if existing is None:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes the file private (0600)
        return
    mine = os.fstat(fd)
    if (mine.st_uid, mine.st_gid) != (existing.st_uid, existing.st_gid):
        for uid in (existing.st_uid, -1):  # root keeps the owner; others at least the group
            try:
                os.fchown(fd, uid, existing.st_gid)
                break
            except OSError:
                continue
    os.fchmod(fd, stat.S_IMODE(existing.st_mode) & 0o777)


def _write_temporary(output, data, pending):
    """Write ``data`` to a new ``.tmp-*`` file beside ``output.target`` (same directory, so
    that the rename stays on one file system), flushed to disk, its name appended with the
    output to ``pending`` as soon as it exists, so that whoever catches an interruption can
    remove it."""
    folder, suffix = os.path.dirname(output.target), os.path.splitext(output.target)[1]
    mask = _block_signals()
    try:
        # the name is recorded before the file exists: a Python-level handler of a signal that
        # arrived before the block can still run between any two bytecodes (inside mkstemp,
        # after its open), and the file must not outlive it
        while True:
            tmp = os.path.join(folder, f".tmp-{secrets.token_hex(6)}{suffix}")
            pending.append((tmp, output))
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
                break
            except FileExistsError:
                pending.pop()
    finally:
        _restore(mask)  # a Ctrl-C that came meanwhile is raised here, the name recorded
    try:
        _write_all(fd, data)
        _keep_owner_and_mode(fd, output.existing)
        os.fsync(fd)
    finally:
        os.close(fd)


def _reserve(fd, old_size, size):
    """Reserve the blocks beyond the old end of a file rewritten in place, so that a full
    disk is found before the old content is overwritten (the file is cut back to its old
    size if not)."""
    if size <= old_size or not hasattr(os, "posix_fallocate"):
        return
    try:
        os.posix_fallocate(fd, old_size, size - old_size)
    except OSError as exc:
        os.ftruncate(fd, old_size)
        if exc.errno not in (errno.EOPNOTSUPP, errno.EINVAL, errno.ENOSYS):
            raise


def _write_in_place(output, data):
    """Write ``data`` into the existing file: through this process's descriptor, or opened
    for writing without creating or renaming anything."""
    if output.how == "descriptor":
        for stream in (sys.stdout, sys.stderr):  # what was printed comes first
            try:
                stream.flush()
            except (AttributeError, OSError, ValueError):
                pass
        _write_all(output.descriptor, data)
        return
    fd = os.open(output.target, os.O_WRONLY | os.O_CLOEXEC | getattr(os, "O_NOCTTY", 0))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):  # a FIFO or a device: may wait for a reader
            _write_all(fd, data)
            return
        mask = _block_signals()  # a regular file: a short write, never cut half-way
        try:
            _reserve(fd, st.st_size, len(data))
            _write_all(fd, data)
            os.ftruncate(fd, len(data))
            os.fsync(fd)
        finally:
            _restore(mask)
    finally:
        os.close(fd)


def _remove(tmp):
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def _sync_directory(folder):
    """Flush a directory's entries (the renames) to disk; best effort."""
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def inspect_group(paths):
    """:func:`inspect_output` of each path, refusing (:func:`refusal`) what must not be
    written and two paths that are the same file.

    Raises
    ------
    OutputError
        The first path refused, named as given.
    InputError
        Two paths naming one file (both named).
    """
    outputs, seen = [], {}
    for path in paths:
        output = inspect_output(path)
        why = refusal(output)
        if why:
            raise OutputError(errno.EACCES if "protected" in why else errno.EINVAL, why,
                              output.path)
        if output.identity in seen:
            raise InputError(f"{seen[output.identity]!r} and {output.path!r} are the same "
                             "file: each output needs its own")
        seen[output.identity] = output.path
        outputs.append(output)
    return outputs


def atomic_write_bytes(path, data):
    """Write ``data`` (bytes) to ``path`` by the rules of this module and return the path
    as a str; see :func:`atomic_write_group`."""
    return atomic_write_group({path: data})[0]


def atomic_write_group(texts):
    """Write several files as a group: all temporary files first, then the in-place writes,
    then the renames.

    A failure or interruption (Ctrl-C, or SIGTERM under the command line) while any content
    is written leaves every file that is replaced by a rename as it was and removes the
    temporary files: signals are deferred from the creation of each temporary file to the
    record of its name, and over all the renames, so that the renamed files change together.
    The in-place writes (special files, hard-linked files, the standard streams) cannot be
    undone: they come after every temporary file is written, so that a failure there leaves
    the renamed files old.

    Parameters
    ----------
    texts : dict
        ``{path: content}``, written in this order within each kind; a content is text
        (written as UTF-8) or bytes (a figure, say).

    Returns
    -------
    tuple of str
        The paths written, as given, in the order given.

    Raises
    ------
    OutputError
        Naming the path as given: refused (see :func:`refusal`) or failed.
    InputError
        Two paths of the group that are the same file.
    """
    # backslashreplace: a non-UTF-8 file name echoed in a provenance line stays readable
    items = [(os.fspath(path), text if isinstance(text, bytes)
              else text.encode("utf-8", "backslashreplace"))
             for path, text in texts.items()]
    outputs = inspect_group(path for path, _ in items)
    pending = []  # (temporary, output) not yet renamed
    current = None
    try:
        for output, (_, data) in zip(outputs, items):
            if output.how == "atomic":
                current = output
                _write_temporary(output, data, pending)
        for output, (_, data) in zip(outputs, items):
            if output.how != "atomic":
                current = output
                _write_in_place(output, data)
        mask = _block_signals()
        try:
            while pending:
                tmp, current = pending[0]
                os.replace(tmp, current.target)
                pending.pop(0)
        finally:
            _restore(mask)
        for folder in {os.path.dirname(o.target) for o in outputs if o.how == "atomic"}:
            _sync_directory(folder)
    except BaseException as exc:
        for tmp, _ in pending:
            _remove(tmp)
        if isinstance(exc, OSError) and current is not None:
            raise _output_error(current.path, exc) from exc
        raise
    return tuple(path for path, _ in items)


def atomic_write_text(path, text):
    """Write ``text`` (UTF-8, newlines as given) to ``path``; see :func:`atomic_write_group`."""
    return atomic_write_bytes(path, text.encode("utf-8", "backslashreplace"))


def provenance_header(title, command, parameters, extra=()):
    """``#`` comment lines: package version and title, command, parameters, extra lines.

    Parameters
    ----------
    title : str
        What the file holds (and which module wrote it).
    command : str
        The command line or function call that produced it.
    parameters : dict
        Written as ``key=value`` pairs.
    extra : iterable of str
        Further lines (frame, units, column meanings, ...).

    Returns
    -------
    list of str
        Lines without trailing newlines, each starting with ``#``.
    """
    params = ", ".join(f"{k}={v}" for k, v in parameters.items())
    lines = [f"l4orbits {package_version()} {title}", f"command: {command}",
             f"parameters: {params}", *extra]
    return ["# " + line.replace("\n", " ") for line in lines]
