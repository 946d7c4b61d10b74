"""Social-compliance selection: candidates drawn on the camera image, then a selector
(a VLM, or a built-in one) picks the socially right path.

Importing this package registers the selectors "vlm", "shortest", "social" and "oracle"
in ``SELECTORS``. See docs/vlm.md for serving a model.
"""

from navcore.selection import builtin, oracle, social, vlm  # noqa: F401  (registration)
from navcore.selection.base import SELECTORS, Selector, make_selection, shortest_index
from navcore.selection.builtin import ShortestSelector
from navcore.selection.client import VLMClient, VLMClientOptions
from navcore.selection.drawing import (
    CandidateOverlay,
    DrawOptions,
    depth_overlay,
    draw_candidates,
    layout_candidates,
)
from navcore.selection.encoding import (
    decode_data_url,
    decode_jpeg,
    encode_jpeg,
    image_data_url,
    jpeg_data_url,
)
from navcore.selection.fallback import (
    FallbackSelector,
    needs_selection,
    people_in_view,
    skip_selection,
)
from navcore.selection.oracle import OracleOptions, OracleSelector
from navcore.selection.parser import ParsedAnswer, parse_answer
from navcore.selection.projection import project_path, project_paths
from navcore.selection.prompts import ANSWER_KEYS, answer_schema, load_prompt, render_prompt
from navcore.selection.situations import InferredZone, SituationOptions, infer_zones
from navcore.selection.social import SocialOptions, SocialScores, SocialSelector
from navcore.selection.vlm import VLMSelector, VLMSelectorOptions

__all__ = [
    "ANSWER_KEYS",
    "SELECTORS",
    "CandidateOverlay",
    "DrawOptions",
    "FallbackSelector",
    "InferredZone",
    "OracleOptions",
    "OracleSelector",
    "ParsedAnswer",
    "Selector",
    "ShortestSelector",
    "SituationOptions",
    "SocialOptions",
    "SocialScores",
    "SocialSelector",
    "VLMClient",
    "VLMClientOptions",
    "VLMSelector",
    "VLMSelectorOptions",
    "answer_schema",
    "decode_data_url",
    "decode_jpeg",
    "depth_overlay",
    "draw_candidates",
    "encode_jpeg",
    "image_data_url",
    "infer_zones",
    "jpeg_data_url",
    "layout_candidates",
    "load_prompt",
    "make_selection",
    "needs_selection",
    "parse_answer",
    "people_in_view",
    "project_path",
    "project_paths",
    "render_prompt",
    "shortest_index",
    "skip_selection",
]
