"""``python -m dp_core.campaign`` = ``dp-campaign``."""

import sys

from dp_core.campaign.cli import main

sys.exit(main())
