"""``python -m remus_mission.cli`` is ``remus-sim``."""
import sys

from . import main

sys.exit(main())
