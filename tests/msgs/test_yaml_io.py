"""The suite's YAML reader and writer (remus_msgs_py.params): libyaml where there is one, with
results equal to pyyaml's own safe_load / safe_dump on what the suite reads and writes."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from remus_mission.scenario import load_scenario, resolved_mapping
from remus_msgs_py.params import ConfigError, dump_yaml, load_yaml, parse_yaml

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted(ROOT.glob('remus_*/remus_*/data/*.yaml')) + sorted(
    ROOT.glob('remus_mission/remus_mission/scenarios/*.yaml'))


def test_there_are_files_to_compare():
    assert len(FILES) >= 10


@pytest.mark.parametrize('path', FILES, ids=lambda p: p.name)
def test_parse_and_dump_equal_pyyamls_own(path):
    text = path.read_text(encoding='utf-8')
    data = parse_yaml(text)
    assert data == yaml.safe_load(text)
    for sort_keys in (True, False):
        assert dump_yaml(data, sort_keys=sort_keys) == yaml.safe_dump(data, sort_keys=sort_keys)


def test_a_resolved_scenario_is_written_as_pyyaml_writes_it():
    scenario = FILES[-1]
    mapping = resolved_mapping(load_scenario(str(scenario)))
    assert dump_yaml(mapping, sort_keys=False) == yaml.safe_dump(mapping, sort_keys=False)


def test_bad_yaml_names_the_file_and_line(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('a: 1\nb: [2, 3\nc: 4\n', encoding='utf-8')
    with pytest.raises(ConfigError, match=r'bad\.yaml: not valid YAML at line \d'):
        load_yaml(bad)
