"""Input partitioning: fixed boxes, a direct SOM, or indexed 1-D SOMs (§4.1.1, §4.2)."""

from somrl.partition.kernels import (
    DIRECT,
    FIXED,
    INDEXED,
    classify,
    fixed_centres,
    fixed_region,
    init_input_weights,
    learn_partition,
    som_width,
)

__all__ = ["FIXED", "DIRECT", "INDEXED", "classify", "fixed_centres", "fixed_region", "init_input_weights",
           "learn_partition", "som_width"]
