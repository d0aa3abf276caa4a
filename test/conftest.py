"""The suite fails on any skipped test (unit and integration alike): a test that does not run guards nothing,
and a missing tool or package must show as a failure naming it, not as a quieter "passed"."""
import pytest

_skipped = []


def _note(report):
    if report.skipped and not hasattr(report, 'wasxfail'):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        _skipped.append(f'{report.nodeid}: {reason}')


def pytest_runtest_logreport(report):
    _note(report)


def pytest_collectreport(report):
    _note(report)


def pytest_terminal_summary(terminalreporter):
    if _skipped:
        terminalreporter.section('skipped tests fail the suite', sep='=', red=True, bold=True)
        for line in _skipped:
            terminalreporter.write_line(line)


@pytest.hookimpl(trylast=True)
def pytest_sessionfinish(session, exitstatus):
    if _skipped and session.exitstatus == pytest.ExitCode.OK:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
