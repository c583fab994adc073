"""The one progress bar of the long runs: shown on request on stderr, silent otherwise."""

from polywear_ros.programs.progress import progress_bar


def test_enabled_bar_writes_its_count_and_unit_to_stderr(capsys):
    with progress_bar(4, enabled=True, desc="probe run", unit="rev") as bar:
        bar.update(4)
        bar.refresh()
        captured = capsys.readouterr()
    assert captured.out == ""
    assert "probe run" in captured.err
    assert "4/4 rev" in captured.err


def test_disabled_bar_writes_nothing(capsys):
    with progress_bar(4, enabled=False, desc="probe run", unit="rev") as bar:
        bar.update(4)
    captured = capsys.readouterr()
    assert captured.err == ""
    assert captured.out == ""


def test_default_follows_the_terminal(capsys):
    # Under pytest stderr is captured, not a terminal: the default shows nothing.
    with progress_bar(2, enabled=None, desc="probe run", unit="task") as bar:
        bar.update(2)
    assert capsys.readouterr().err == ""
