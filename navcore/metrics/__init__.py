"""Episode logs and the social-navigation metrics computed from them."""

from navcore.metrics.episode import EpisodeHeader, EpisodeLog, EpisodeSample
from navcore.metrics.running import RunningMetrics
from navcore.metrics.social import EpisodeMetrics, compute_metrics

__all__ = [
    "EpisodeHeader",
    "EpisodeLog",
    "EpisodeMetrics",
    "EpisodeSample",
    "RunningMetrics",
    "compute_metrics",
]
