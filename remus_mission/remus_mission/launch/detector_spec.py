"""The image path of a ``remus-sim run --sonar-image``: the detector process and the sonar's switch.

The sonar publishes each ping as a polar image only (``contract.SONAR_IMAGE``, its
``image.publish`` on and ``image.contacts`` off: :data:`SONAR_IMAGE_ARGS`), and
remus-sonar-detector turns the image into the contract's contacts, so the autopilot steers on
what a real FLS driver's image would give it (docs/sonar-image.md). The detector reads the
scenario's sonar block for the image's grid; it is no lockstep participant: the autopilot
already waits for the contacts it makes.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from remus_msgs_py.paramfile import params_file
from remus_msgs_py.params import to_mapping
from remus_sonar.image import ImageGeometry

from ..scenario import Scenario
from .orchestrate import console_command
from .procs import ProcessSpec

__all__ = ['CLUSTERING', 'SONAR_IMAGE_ARGS', 'detector_process']

CLUSTERING = ('blobs', 'returns')
"""``--sonar-image MODE``: one contact per blob (a real driver's image), or every return back
(the scenario's own contacts exactly: :mod:`remus_sonar.detector`)."""
SONAR_IMAGE_ARGS = ('-p', 'image.publish:=true', '-p', 'image.contacts:=false')
"""The sonar's extra ``--ros-args`` in an image run: the image, and no contacts of its own."""


def detector_process(scenario: Scenario, run_dir: Path, *, clustering: str,
                     skip_unsubscribed: bool) -> ProcessSpec:
    """Write ``<run_dir>/detector.params.yaml`` and return the detector's process spec.
    ValueError naming what is wrong when the scenario cannot have an image (a 3-D run, or a
    sonar without beams and bins). ``skip_unsubscribed`` as the sonar's (false with a recorder,
    which must get every LaserScan)."""
    if scenario.vertical:
        raise ValueError('the sonar image is planar: a vertical scenario cannot use it')
    ImageGeometry.from_params(scenario.sonar)  # refused here, not in a node's log
    doc = params_file('/**', {'use_sim_time': True, 'sonar': to_mapping(scenario.sonar),
                              'detector': {'clustering': clustering},
                              'skip_unsubscribed': skip_unsubscribed})
    path = run_dir / 'detector.params.yaml'
    path.write_text(yaml.safe_dump(doc, sort_keys=True), encoding='utf-8')
    return ProcessSpec('detector', (console_command('remus-sonar-detector'), '--ros-args',
                                    '--params-file', str(path)))
