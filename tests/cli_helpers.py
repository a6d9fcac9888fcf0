"""What the command-line tests share: the exit status of an ``orbits`` command run in this
process, and the check of a refused one."""

from orbits.cli import main


def exit_code(argv):
    """Exit status of the CLI, whether it returns it or exits through argparse."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def assert_refused(capsys, argv, match, output):
    """``argv`` exits 2 with one line on stderr holding ``match``, no traceback, and writes
    nothing to ``output`` (a path)."""
    assert exit_code(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert match in err
    assert not output.exists()
