"""Output paths of a command, checked together before any work: each resolved and identified by
its file, refused (naming the flag) when it could not be written afterwards or would lose data.
The writes themselves are :mod:`orbits.plumbing.files`."""

import os

from .errors import InputError


def check_outputs(**paths):
    """Refuse, before any computation, output paths that could not be written afterwards or
    that would lose data.

    All the outputs of a command are checked together: each path is resolved (symlinks
    followed) and identified by its file (device and inode, so that ``a.png``, ``./a.png``,
    a symlink to it and a hard link of it are one file), and two options naming one file
    are refused.  The write itself follows :mod:`orbits.plumbing.files` (regular files
    atomically with their mode kept, special files and hard-linked files in place).

    Parameters
    ----------
    **paths : str or None
        ``option=path`` pairs, e.g. ``csv=args.csv, plot=args.plot``; the option ``plot`` (or
        any ending in ``plot``) must also have a figure suffix matplotlib writes.

    Returns
    -------
    dict
        ``{option: Output}`` of the paths given (see :func:`orbits.plumbing.files.inspect_output`).

    Raises
    ------
    InputError
        Naming the flag: an empty path, a directory, a directory that does not exist or cannot
        be written, a write-protected file, a block device or socket, two options naming one
        file, a figure format that cannot be drawn.
    """
    from .figures import check_figure_path

    found, seen = {}, {}
    for key, path in paths.items():
        if path is None:
            continue
        option = "--" + key.replace("_", "-")
        output = _check_output(path, option)
        if output.identity in seen:
            other, other_path = seen[output.identity]
            same = (f"{other_path!r}" if other_path == output.path
                    else f"{other_path!r} and {output.path!r} are one file")
            raise InputError(f"{other} and {option} name the same file ({same}): each output "
                             "needs its own path")
        seen[output.identity] = (option, output.path)
        if key.endswith("plot"):
            check_figure_path(output.path, option)
        found[option] = output
    return found


def _check_output(path, option, name=None):
    """One output path examined (:func:`orbits.plumbing.files.inspect_output`) and refused,
    naming ``option`` (and ``name``, a file of an ``--out`` directory), when it cannot or
    must not be written.  Returns the :class:`~orbits.plumbing.files.Output`."""
    from . import files

    path = _path_text(path, option, "a file path")
    where = option if name is None else f"{option} {os.path.dirname(path)!r}"
    shown = repr(path if name is None else name)
    if os.path.isdir(path):
        if name is not None:
            raise InputError(f"{where}: there is a directory where the file {shown} is to be "
                             "written")
        raise InputError(f"{option} must be a file path, not the directory {path!r}")
    if path.endswith(tuple(sep for sep in (os.sep, os.altsep) if sep)):
        raise InputError(f"{option} must be a file path, not a directory name ending in "
                         f"{path[-1]!r}, got {path!r}")
    try:
        output = files.inspect_output(path)
    except OSError as exc:
        raise InputError(f"{where}: cannot write {shown}: {exc.strerror}") from None
    why = files.refusal(output)
    if why:
        raise InputError(f"{where}: cannot write {shown}: {why}")
    if output.how == "atomic":  # a new file appears in the target's directory
        folder = os.path.dirname(output.target)
        if os.path.islink(path):
            shown += f" (a link to {output.target!r})"
        if not os.path.isdir(folder):
            raise InputError(f"{where}: the directory of {shown} does not exist")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InputError(f"{where}: the directory of {shown} is not writable")
    return output


def _path_text(path, option, what):
    """``path`` as a str, refused (naming ``option``) when empty or holding a NUL byte (which
    no file system takes; os functions would raise a bare ValueError)."""
    path = os.fspath(path)
    if not path.strip() or "\0" in path:
        raise InputError(f"{option} must be {what}, got {path!r}")
    return path


def check_out_dir(path, option="--out", create=True):
    """An output directory: created when missing (``create``), else refused; refused when it
    is a file or not writable.  Returns the path."""
    path = _path_text(path, option, "a directory")
    if os.path.exists(path) and not os.path.isdir(path):
        raise InputError(f"{option} must be a directory, got the file {path!r}")
    if not os.path.isdir(path):
        if not create:
            raise InputError(f"{option} must be an existing directory, got {path!r}")
        try:
            os.makedirs(path, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{option}: cannot create {path!r}: {exc.strerror or exc}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"{option}: the directory {path!r} is not writable")
    return path


def check_out_files(folder, names, option="--out"):
    """The paths of the files ``names`` in the output directory ``folder`` (checked with
    :func:`check_out_dir`), each checked as :func:`check_outputs` checks one (a directory in
    the way, a write-protected file, two names that are one file refused), before the work."""
    paths = [os.path.join(folder, name) for name in names]
    seen = {}
    for name, path in zip(names, paths):
        output = _check_output(path, option, name)
        if output.identity in seen:
            raise InputError(f"{option} {folder!r}: {seen[output.identity]!r} and {name!r} are "
                             "one file (hard links): each product needs its own")
        seen[output.identity] = name
    return paths
