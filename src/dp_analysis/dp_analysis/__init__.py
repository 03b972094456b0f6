"""Bag analysis: read a rosbag2 MCAP bag, compute metrics, draw figures, write a report.

Pure Python (rosbags, numpy, matplotlib on the Agg canvas); no rclpy.
``dp-analyze`` is :func:`main`.

>>> data = load_bag("runs/20250101T120000Z/bag")          # doctest: +SKIP
>>> metrics = compute_metrics(data, warmup_s=60.0)        # doctest: +SKIP
>>> figures = make_figures(data, "out")                    # doctest: +SKIP
>>> write_report(metrics, figures, "out")                  # doctest: +SKIP
"""

from dp_analysis.bag import STANDARD_TOPICS, BagData, BagError, Series, TopicInfo, load_bag
from dp_analysis.cli import main
from dp_analysis.figures import make_figures
from dp_analysis.metrics import compute_metrics
from dp_analysis.report import write_report

__all__ = [
    "STANDARD_TOPICS",
    "BagData",
    "BagError",
    "Series",
    "TopicInfo",
    "compute_metrics",
    "load_bag",
    "main",
    "make_figures",
    "write_report",
]
