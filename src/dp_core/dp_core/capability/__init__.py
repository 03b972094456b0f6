"""DP capability analysis: Level 1 (static) and Level 3 (time domain), DNV-ST-0111 style.

* :mod:`dp_core.capability.spec`: the spec YAML and the Beaufort environment table;
* :mod:`dp_core.capability.static`: Level 1, static balance of mean loads and thrust;
* :mod:`dp_core.capability.dynamic`: Level 3, batch simulations per direction and seed;
* :mod:`dp_core.capability.cli`: ``dp-capability SPEC.yaml`` (plots, capability.json, report.md).
"""

from dp_core.capability.spec import CASES, CapabilitySpec, load_spec
from dp_core.capability.static import Level1Result, StaticCapability, level1

__all__ = ["CASES", "CapabilitySpec", "Level1Result", "StaticCapability", "level1", "load_spec"]
