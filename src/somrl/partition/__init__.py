"""Input partitioning: fixed boxes, a direct SOM, or indexed 1-D SOMs (§4.1.1, §4.2).

:mod:`somrl.partition.boxes`: the fixed uniform regions (§4.1.1) and the peers' boxes;
:mod:`somrl.partition.search`: the certified winner search of a direct map (§4.2.1);
:mod:`somrl.partition.som`: the SOM's weights, winners (eq 4.1-4.2) and learning (eq 4.5-4.8).
"""

from somrl.partition.boxes import fixed_centres, fixed_region
from somrl.partition.som import (
    KINDS,
    classify,
    classify_point,
    init_input_weights,
    kind_of,
    learn_partition,
    learn_partition_now,
    som_width,
)
from somrl.thesis import DIRECT, FIXED, INDEXED

__all__ = ["FIXED", "DIRECT", "INDEXED", "KINDS", "kind_of", "classify", "classify_point", "fixed_centres",
           "fixed_region", "init_input_weights", "learn_partition", "learn_partition_now", "som_width"]
