"""First contact with the config (issue 26): a mistyped key or station name is one line with a hint."""

from pathlib import Path

from ecomotion.jobs.config import config_problem, read_config, station_problem

ROOT = Path(__file__).resolve().parents[2]


def test_a_mistyped_key_is_one_line_with_the_nearest_key():
    msg = config_problem({"stations": ["tiny"], "scenario": {"base": {}}})
    assert msg == "scenario: unknown key 'scenario' (did you mean 'scenarios'?)"
    msg = config_problem({"stations": ["tiny"], "scenarios": {"base": {"clearence_m": 0.01}}})
    assert msg == "scenarios.base.clearence_m: unknown key 'clearence_m' (did you mean 'clearance_m'?)"
    msg = config_problem({"stations": ["tiny"], "scenarios": {"base": {"drives": {"friction": "yes"}}}})
    assert msg.startswith("scenarios.base.drives.friction: ") and "\n" not in msg and len(msg) < 200
    assert config_problem({"stations": ["tiny"], "scenarios": {"base": {}}}) is None


def test_a_mistyped_station_is_named_with_the_nearest_one():
    msg = station_problem({"stations_dir": str(ROOT / "stations"), "stations": ["tiny", "stud_weldng"]})
    assert msg.startswith("stations[1]: no station 'stud_weldng' in ") and msg.endswith("(did you mean 'stud_welding'?)")
    assert station_problem({"stations_dir": str(ROOT / "stations"), "stations": ["tiny", "two_dof"]}) is None


def test_a_comparison_names_a_known_station_and_has_both_scenarios():
    cfg = {"stations_dir": str(ROOT / "stations"), "stations": ["tiny"],
           "compare": [{"station": "tiny", "a": "base", "b": "paper"}, {"station": "tiny_cel.left", "a": "x", "b": "y"}]}
    assert station_problem(cfg) == (f"compare[1].station: no station 'tiny_cel.left' in {ROOT / 'stations'}/ "
                                    "(did you mean 'tiny_cell'?)")
    assert config_problem({"stations": ["tiny"], "compare": [{"station": "tiny", "a": "base"}]}) == \
        "compare[0].b: required key is missing"
    assert config_problem({"stations": ["tiny"], "compare": [{"station": "tiny", "a": "base", "b": "paper"}]}) is None


def test_read_config_fills_the_defaults_and_refuses_a_bad_key(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("stations: [tiny]\n")
    cfg = read_config(f)
    assert cfg["scenarios"] == {"base": {}} and cfg["run_scenarios"] == ["base"]
    f.write_text("stations: [tiny]\nrun_scenario: [base]\n")
    try:
        read_config(f)
    except ValueError as e:
        assert str(e) == f"{f}: run_scenario: unknown key 'run_scenario' (did you mean 'run_scenarios'?)"
    else:
        raise AssertionError("a bad key was read")
