"""Plot smoke tests: Agg writes non-empty PNGs; a missing matplotlib is one clear error."""
import builtins

import pytest

from remus_mission.analysis.runs import run_from_log
from remus_mission.cli import main as cli

PNG = b'\x89PNG\r\n\x1a\n'


def test_plot_writes_a_png_of_a_csv_run(tmp_path):
    pytest.importorskip('matplotlib')
    out = tmp_path / 'run.csv'
    cli(['local', 'single_point_on_path', '--out', str(out)])
    assert cli(['plot', str(out)]) == 0
    png = out.with_suffix('.png').read_bytes()
    assert png.startswith(PNG) and len(png) > 20_000
    assert cli(['plot', str(out)]) == 2  # exists: needs --force
    assert cli(['plot', str(out), '--kind', 'time', '-o', str(tmp_path / 't.png')]) == 0


def test_compare_overlays_two_runs_and_prints_the_table(tmp_path, capsys):
    pytest.importorskip('matplotlib')
    a, b = tmp_path / 'a.csv', tmp_path / 'b.csv'
    cli(['local', 'appendix_a', '--out', str(a)])
    cli(['local', 'alternate_range_weighting', '--out', str(b)])
    capsys.readouterr()
    assert cli(['compare', str(a), str(b)]) == 0
    text = capsys.readouterr().out
    assert 'first reaction range [m]' in text and 'largest avoidance offset [m]' in text
    assert (tmp_path / 'a_vs_b.png').read_bytes().startswith(PNG)


def test_a_missing_matplotlib_is_a_one_line_error(monkeypatch, scenario_run, capsys, tmp_path):
    from remus_mission.analysis import plots
    real = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name.startswith('matplotlib'):
            raise ImportError(name)
        return real(name, *args, **kwargs)
    monkeypatch.setattr(builtins, '__import__', no_matplotlib)
    with pytest.raises(plots.PlotError, match='pip install matplotlib'):
        plots.run_figure(run_from_log(*scenario_run('single_point_on_path')))
    out = tmp_path / 'run.csv'
    cli(['local', 'single_point_on_path', '--out', str(out)])
    assert cli(['plot', str(out)]) == 2
    assert 'pip install matplotlib' in capsys.readouterr().err
