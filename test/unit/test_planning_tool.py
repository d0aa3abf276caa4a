"""plan_mission (quad_control.planning.plan_tool): the mission's plan summary, exit 2 on a bad file or parameter."""
from quad_control.planning.plan_tool import main


def test_mission_summary(capsys):
    assert main(['--repeat', '1']) == 0
    out = capsys.readouterr().out
    assert 'plan: reached after escaping a local minimum: 3 segment(s), 21967 points, 75.18 s' in out
    assert 'max speed: 0.300 m/s' in out and 'escape in segment 1' in out
    assert 'max commanded jerk: 10.000 m/s^3' in out


def test_bad_planner_file_is_exit_2(tmp_path, capsys):
    bad = tmp_path / 'planner.yaml'
    bad.write_text('maxVel_p: 0.3\nclearanceMargn: 0.1\n')  # a typo must not keep the default
    assert main(['--planner', str(bad)]) == 2
    assert 'clearanceMargn' in capsys.readouterr().err


def test_failed_plan_is_exit_1(tmp_path, capsys):
    mission = tmp_path / 'mission.yaml'
    # NED (-5, 0.55): 0.25 m from the pillar at ENU (0, -5), under the 0.37 m clearance bound.
    mission.write_text('x0: -9.0\ny0: 0.0\nz0: -1.0\nx1: -5.0\ny1: 0.55\nz1: -1.0\n')
    assert main(['--mission', str(mission), '--repeat', '1']) == 1
    assert '0.250 m from an obstacle' in capsys.readouterr().out
