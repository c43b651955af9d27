"""Run folders: ``runs/<timestamp>-<scenario>/`` holding the resolved scenario, the params
files, each node's log, ``trajectory.csv``, ``mission.json`` and ``summary.json``."""
from __future__ import annotations

import re
import time
from pathlib import Path

__all__ = ['make_run_dir']


def make_run_dir(scenario_name: str, run_dir: Path | None, *, root: Path = Path('runs'),
                 force: bool = False) -> Path:
    """Create the run folder; an explicit ``run_dir`` that exists and is not empty needs ``force``."""
    if run_dir is None:
        stamp = time.strftime('%Y%m%d-%H%M%S')
        safe = re.sub(r'[^A-Za-z0-9_.-]+', '_', scenario_name) or 'run'
        run_dir = root / f'{stamp}-{safe}'
        k = 1
        while run_dir.exists():
            k += 1
            run_dir = root / f'{stamp}-{safe}-{k}'
    elif run_dir.exists() and any(run_dir.iterdir()) and not force:
        raise FileExistsError(f'{run_dir} exists and is not empty (use --force to reuse it)')
    run_dir.mkdir(parents=True, exist_ok=True)
    for stale in ('mission.json', 'progress.json', 'trajectory.csv', 'summary.json'):
        (run_dir / stale).unlink(missing_ok=True)
    return run_dir
